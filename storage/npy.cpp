#include "storage/npy.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace up::storage {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;

[[noreturn]] void fail(std::string_view where, const std::string& reason) {
  throw std::runtime_error(std::string(where) + ": " + reason);
}

// ------------------------------------------------------------------------------------------------
// Header dictionary: "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }" (Python repr).
// ------------------------------------------------------------------------------------------------
class HeaderCursor {
 public:
  HeaderCursor(std::string_view text, std::string_view where) : text_(text), where_(where) {}

  // Position just after "'key':" (or "\"key\":"), whitespace skipped.
  void seek_value_of(std::string_view key) {
    for (char quote : {'\'', '"'}) {
      std::string needle(1, quote);  // built by appends: GCC 12 warns falsely on operator+ here
      needle.append(key).push_back(quote);
      size_t at = text_.find(needle);
      if (at == std::string_view::npos) continue;
      pos_ = at + needle.size();
      skip_space();
      if (pos_ >= text_.size() || text_[pos_] != ':')
        fail(where_, "npy header: no ':' after '" + std::string(key) + "'");
      ++pos_;
      skip_space();
      return;
    }
    fail(where_, "npy header has no '" + std::string(key) + "' key");
  }
  std::string quoted_string() {
    if (pos_ >= text_.size() || (text_[pos_] != '\'' && text_[pos_] != '"'))
      fail(where_, "npy header: descr is not a string (structured dtypes are not supported)");
    const char quote = text_[pos_++];
    const size_t end = text_.find(quote, pos_);
    if (end == std::string_view::npos) fail(where_, "npy header: unterminated string");
    std::string out(text_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return out;
  }
  bool boolean() {
    if (text_.substr(pos_, 4) == "True") return true;
    if (text_.substr(pos_, 5) == "False") return false;
    fail(where_, "npy header: fortran_order is neither True nor False");
  }
  Shape int_tuple() {
    if (pos_ >= text_.size() || text_[pos_] != '(') fail(where_, "npy header: shape is not a tuple");
    ++pos_;
    Shape shape;
    while (true) {
      skip_space();
      if (pos_ >= text_.size()) fail(where_, "npy header: unterminated shape tuple");
      if (text_[pos_] == ')') return shape;
      if (text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      int64_t value = 0;
      size_t digits = 0;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') {
        if (value > (std::numeric_limits<int64_t>::max() - 9) / 10) fail(where_, "npy header: shape extent overflows");
        value = value * 10 + (text_[pos_++] - '0');
        ++digits;
      }
      if (pos_ < text_.size() && text_[pos_] == 'L') ++pos_;  // Python 2 long suffix
      if (digits == 0) fail(where_, "npy header: shape holds a non-integer");
      shape.push_back(value);
      if (shape.size() > 32) fail(where_, "npy header: more than 32 dimensions");
    }
  }

 private:
  void skip_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
  }
  std::string_view text_;
  std::string_view where_;
  size_t pos_ = 0;
};

NpyDtype parse_descr(const std::string& descr, std::string_view where) {
  if (descr.size() < 3) fail(where, "unsupported dtype '" + descr + "'");
  const char order = descr[0];
  const char code = descr[1];
  int count = 0;
  for (size_t i = 2; i < descr.size(); ++i) {
    if (descr[i] < '0' || descr[i] > '9' || count > 1'000'000) fail(where, "unsupported dtype '" + descr + "'");
    count = count * 10 + (descr[i] - '0');
  }
  if (order == '>') fail(where, "big-endian dtype '" + descr + "' is not supported (little-endian only)");
  if (order != '<' && order != '|' && order != '=') fail(where, "unsupported dtype '" + descr + "'");
  NpyDtype dtype;
  switch (code) {
    case 'f': dtype.kind = NpyKind::kFloat; break;
    case 'i': dtype.kind = NpyKind::kSignedInt; break;
    case 'u': dtype.kind = NpyKind::kUnsignedInt; break;
    case 'b': dtype.kind = NpyKind::kBool; break;
    case 'U': dtype.kind = NpyKind::kUnicode; break;
    case 'S': dtype.kind = NpyKind::kBytes; break;
    case 'O': fail(where, "object (pickled) arrays are not supported");
    default: fail(where, "unsupported dtype '" + descr + "'");
  }
  dtype.item_size = dtype.kind == NpyKind::kUnicode ? 4 * count : count;
  const bool numeric_size_ok = dtype.kind == NpyKind::kFloat  ? (count == 4 || count == 8)
                               : dtype.kind == NpyKind::kBool ? count == 1
                               : (dtype.kind == NpyKind::kSignedInt || dtype.kind == NpyKind::kUnsignedInt)
                                   ? (count == 1 || count == 2 || count == 4 || count == 8)
                                   : true;
  if (!numeric_size_ok) fail(where, "unsupported dtype '" + descr + "'");
  return dtype;
}

uint32_t read_le(const uint8_t* p, int bytes) {
  uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

// One numeric element as double (for float conversion) — item sizes were validated on parse.
double element_as_double(const NpyArray& a, int64_t i) {
  const uint8_t* p = a.bytes.data() + i * a.dtype.item_size;
  switch (a.dtype.kind) {
    case NpyKind::kFloat:
      if (a.dtype.item_size == 4) {
        float f;
        std::memcpy(&f, p, 4);
        return f;
      } else {
        double d;
        std::memcpy(&d, p, 8);
        return d;
      }
    case NpyKind::kBool: return p[0] != 0;
    case NpyKind::kSignedInt: {
      switch (a.dtype.item_size) {
        case 1: {
          int8_t v;
          std::memcpy(&v, p, 1);
          return v;
        }
        case 2: {
          int16_t v;
          std::memcpy(&v, p, 2);
          return v;
        }
        case 4: {
          int32_t v;
          std::memcpy(&v, p, 4);
          return v;
        }
        default: {
          int64_t v;
          std::memcpy(&v, p, 8);
          return static_cast<double>(v);
        }
      }
    }
    case NpyKind::kUnsignedInt: {
      uint64_t v = 0;
      std::memcpy(&v, p, static_cast<size_t>(a.dtype.item_size));
      return static_cast<double>(v);
    }
    default: return 0.0;
  }
}

void append_utf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) out += static_cast<char>(cp);
  else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

std::vector<uint32_t> utf8_code_points(std::string_view text) {
  std::vector<uint32_t> out;
  for (size_t i = 0; i < text.size();) {
    const auto c = static_cast<uint8_t>(text[i]);
    const int extra = c < 0x80 ? 0 : c < 0xE0 ? 1 : c < 0xF0 ? 2 : 3;
    uint32_t cp = extra == 0 ? c : extra == 1 ? (c & 0x1F) : extra == 2 ? (c & 0x0F) : (c & 0x07);
    for (int k = 1; k <= extra && i + k < text.size(); ++k) cp = (cp << 6) | (static_cast<uint8_t>(text[i + k]) & 0x3F);
    out.push_back(cp);
    i += static_cast<size_t>(extra) + 1;
  }
  return out;
}

}  // namespace

std::string NpyDtype::descr() const {
  switch (kind) {
    case NpyKind::kFloat: return "<f" + std::to_string(item_size);
    case NpyKind::kSignedInt: return (item_size == 1 ? "|i" : "<i") + std::to_string(item_size);
    case NpyKind::kUnsignedInt: return (item_size == 1 ? "|u" : "<u") + std::to_string(item_size);
    case NpyKind::kBool: return "|b1";
    case NpyKind::kUnicode: return "<U" + std::to_string(item_size / 4);
    case NpyKind::kBytes: return "|S" + std::to_string(item_size);
  }
  return "?";
}

namespace {

// The array described by the header of `bytes`, without its data, and where the data starts.
std::pair<NpyArray, size_t> parse_npy_header(std::span<const uint8_t> bytes, std::string_view where) {
  if (bytes.size() < kMagicSize + 4 || std::memcmp(bytes.data(), kMagic, kMagicSize) != 0)
    fail(where, "not an .npy array (wrong magic)");
  const uint8_t major = bytes[6];
  if (major < 1 || major > 3)
    fail(where, "unsupported .npy format version " + std::to_string(major) + "." + std::to_string(bytes[7]));
  const size_t length_bytes = major == 1 ? 2 : 4;
  if (bytes.size() < 8 + length_bytes) fail(where, "truncated .npy header");
  const size_t header_size = read_le(bytes.data() + 8, static_cast<int>(length_bytes));
  const size_t data_offset = 8 + length_bytes + header_size;
  if (data_offset > bytes.size()) fail(where, "truncated .npy header");
  const std::string_view header(reinterpret_cast<const char*>(bytes.data() + 8 + length_bytes), header_size);

  HeaderCursor cursor(header, where);
  cursor.seek_value_of("descr");
  NpyArray array;
  array.dtype = parse_descr(cursor.quoted_string(), where);
  cursor.seek_value_of("fortran_order");
  if (cursor.boolean()) fail(where, "Fortran-order arrays are not supported (C order only)");
  cursor.seek_value_of("shape");
  array.shape = cursor.int_tuple();

  const size_t payload = bytes.size() - data_offset;
  size_t expected = static_cast<size_t>(array.dtype.item_size);
  for (int64_t extent : array.shape) {
    if (extent != 0 && expected > payload / static_cast<size_t>(extent)) {
      expected = std::numeric_limits<size_t>::max();
      break;
    }
    expected *= static_cast<size_t>(extent);
  }
  if (expected != payload)
    fail(where, "data size mismatch: shape " + shape_string(array.shape) + " of " + array.dtype.descr() + " needs " +
                    (expected == std::numeric_limits<size_t>::max() ? std::string("more") : std::to_string(expected)) +
                    " bytes, the array holds " + std::to_string(payload));
  return {std::move(array), data_offset};
}

}  // namespace

NpyArray parse_npy(std::span<const uint8_t> bytes, std::string_view where) {
  auto [array, data_offset] = parse_npy_header(bytes, where);
  array.bytes.assign(bytes.begin() + static_cast<std::ptrdiff_t>(data_offset), bytes.end());
  return array;
}

NpyArray parse_npy(std::vector<uint8_t>&& bytes, std::string_view where) {
  auto [array, data_offset] = parse_npy_header(bytes, where);
  bytes.erase(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(data_offset));
  array.bytes = std::move(bytes);
  return array;
}

std::vector<uint8_t> serialize_npy(const NpyArray& array) {
  std::string header = "{'descr': '" + array.dtype.descr() + "', 'fortran_order': False, 'shape': (";
  for (size_t i = 0; i < array.shape.size(); ++i) header += std::to_string(array.shape[i]) + ", ";
  if (array.shape.size() > 1) header.resize(header.size() - 2);  // (3,) keeps its comma, (2, 3) not
  else if (array.shape.size() == 1) header.resize(header.size() - 1);
  header += "), }";
  // Pad with spaces so that magic + length + header + '\n' is a multiple of 64 (numpy >= 1.21).
  const bool version2 = header.size() + 1 + 10 > 65535;
  const size_t prefix = version2 ? 12 : 10;
  const size_t total = (prefix + header.size() + 1 + 63) / 64 * 64;
  header.append(total - prefix - header.size() - 1, ' ');
  header += '\n';

  std::vector<uint8_t> out(kMagic, kMagic + kMagicSize);
  out.push_back(version2 ? 2 : 1);
  out.push_back(0);
  const size_t n = header.size();
  for (size_t i = 0; i < prefix - 8; ++i) out.push_back(static_cast<uint8_t>((n >> (8 * i)) & 0xFF));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), array.bytes.begin(), array.bytes.end());
  return out;
}

NpyArray npy_from_tensor(const Tensor& tensor) {
  NpyArray a{{NpyKind::kFloat, 4}, tensor.shape(), {}};
  a.bytes.resize(static_cast<size_t>(tensor.numel()) * 4);
  if (!a.bytes.empty()) std::memcpy(a.bytes.data(), tensor.data(), a.bytes.size());
  return a;
}

NpyArray npy_from_int32(const std::vector<int32_t>& values, Shape shape) {
  if (shape_numel(shape) != static_cast<int64_t>(values.size()))
    throw std::invalid_argument("npy_from_int32: " + std::to_string(values.size()) + " values for shape " +
                                shape_string(shape));
  NpyArray a{{NpyKind::kSignedInt, 4}, std::move(shape), {}};
  a.bytes.resize(values.size() * 4);
  if (!a.bytes.empty()) std::memcpy(a.bytes.data(), values.data(), a.bytes.size());
  return a;
}

NpyArray npy_from_string(std::string_view text) {
  const std::vector<uint32_t> cps = utf8_code_points(text);
  NpyArray a{{NpyKind::kUnicode, static_cast<int>(std::max<size_t>(cps.size(), 1) * 4)}, {}, {}};
  a.bytes.assign(static_cast<size_t>(a.dtype.item_size), 0);
  for (size_t i = 0; i < cps.size(); ++i)
    for (int b = 0; b < 4; ++b) a.bytes[i * 4 + b] = static_cast<uint8_t>((cps[i] >> (8 * b)) & 0xFF);
  return a;
}

Tensor npy_to_tensor(const NpyArray& array, std::string_view where) {
  if (array.dtype.kind == NpyKind::kUnicode || array.dtype.kind == NpyKind::kBytes)
    fail(where, "expected a numeric array, got dtype " + array.dtype.descr());
  Tensor t(array.shape);
  const int64_t n = array.numel();
  if (array.dtype.kind == NpyKind::kFloat && array.dtype.item_size == 4) {
    if (n > 0) std::memcpy(t.data(), array.bytes.data(), static_cast<size_t>(n) * 4);
  } else {
    for (int64_t i = 0; i < n; ++i) t[i] = static_cast<float>(element_as_double(array, i));
  }
  for (int64_t i = 0; i < n; ++i)
    if (!std::isfinite(t[i]))
      fail(where, "non-finite value (NaN/Inf or out of float32 range) at flat index " + std::to_string(i));
  return t;
}

std::vector<int64_t> npy_to_int64(const NpyArray& array, std::string_view where) {
  const NpyKind k = array.dtype.kind;
  if (k != NpyKind::kSignedInt && k != NpyKind::kUnsignedInt && k != NpyKind::kBool)
    fail(where, "expected an integer array, got dtype " + array.dtype.descr());
  std::vector<int64_t> out(static_cast<size_t>(array.numel()));
  for (int64_t i = 0; i < array.numel(); ++i) {
    const uint8_t* p = array.bytes.data() + i * array.dtype.item_size;
    if (k == NpyKind::kSignedInt && array.dtype.item_size == 8) std::memcpy(&out[static_cast<size_t>(i)], p, 8);
    else out[static_cast<size_t>(i)] = static_cast<int64_t>(element_as_double(array, i));
  }
  return out;
}

std::string npy_to_string(const NpyArray& array, std::string_view where) {
  if (array.dtype.kind != NpyKind::kUnicode && array.dtype.kind != NpyKind::kBytes)
    fail(where, "expected a string array, got dtype " + array.dtype.descr());
  if (array.numel() != 1) fail(where, "expected one string, got shape " + shape_string(array.shape));
  std::string out;
  if (array.dtype.kind == NpyKind::kBytes) {
    out.assign(array.bytes.begin(), array.bytes.end());
  } else {
    for (size_t i = 0; i + 4 <= array.bytes.size(); i += 4) append_utf8(out, read_le(array.bytes.data() + i, 4));
  }
  while (!out.empty() && out.back() == '\0') out.pop_back();
  return out;
}

}  // namespace up::storage
