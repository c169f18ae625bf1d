#include "storage/importers/zarr_array.h"

#include "storage/file_bytes.h"
#include "storage/importers/blosc_chunk.h"

#include <nlohmann/json.hpp>

#include <stdexcept>

namespace up::storage {
namespace {

using nlohmann::json;

constexpr int64_t kMaxChunkBytes = int64_t{1} << 30;  // L5 chunks are ~2.3 MB; refuse absurd ones

std::string shape_text(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

// One positive extent: the 1-D "shape" or "chunks" key.
int64_t single_extent(const json& meta, const char* key, const std::string& where, bool allow_zero) {
  const json& v = meta.at(key);
  if (!v.is_array() || v.size() != 1 || !v[0].is_number_integer())
    throw std::runtime_error(where + ": " + key + ": expected a one-dimensional [N], got " + v.dump());
  const int64_t n = v[0].get<int64_t>();
  if (n < 0 || (n == 0 && !allow_zero)) throw std::runtime_error(where + ": " + key + ": bad extent " + v.dump());
  return n;
}

ZarrField field_of(const json& entry, const std::string& where) {
  if (!entry.is_array() || entry.size() < 2 || entry.size() > 3 || !entry[0].is_string() || !entry[1].is_string())
    throw std::runtime_error(where + ": expected [name, typestr, optional shape], got " + entry.dump());
  ZarrField f{entry[0].get<std::string>(), entry[1].get<std::string>(), {}};
  if (entry.size() == 3) {
    if (!entry[2].is_array()) throw std::runtime_error(where + ": shape is not a list: " + entry.dump());
    for (const json& d : entry[2]) {
      if (!d.is_number_integer()) throw std::runtime_error(where + ": shape is not integers: " + entry.dump());
      f.shape.push_back(d.get<int64_t>());
    }
  }
  return f;
}

void check_dtype(const json& dtype, std::span<const ZarrField> expected, const std::string& where) {
  if (!dtype.is_array())
    throw std::runtime_error(where + ": dtype: expected a structured dtype list, got " + dtype.dump());
  if (dtype.size() != expected.size())
    throw std::runtime_error(where + ": dtype: expected " + std::to_string(expected.size()) + " fields, got " +
                             std::to_string(dtype.size()));
  for (size_t i = 0; i < expected.size(); ++i) {
    const std::string at = where + ": dtype: field " + std::to_string(i) + " '" + expected[i].name + "'";
    const ZarrField got = field_of(dtype[i], at);
    if (got.name != expected[i].name) throw std::runtime_error(at + ": got the name '" + got.name + "'");
    if (got.typestr != expected[i].typestr)
      throw std::runtime_error(at + ": expected " + expected[i].typestr + ", got " + got.typestr);
    if (got.shape != expected[i].shape)
      throw std::runtime_error(at + ": expected shape " + shape_text(expected[i].shape) + ", got " +
                               shape_text(got.shape));
  }
}

}  // namespace

int64_t zarr_field_bytes(const ZarrField& field) {
  const std::string& t = field.typestr;
  int64_t each = 0;
  if (t == "<f8" || t == "<i8" || t == "<u8") each = 8;
  else if (t == "<f4" || t == "<i4" || t == "<u4") each = 4;
  else if (t.size() > 2 && t.rfind("<U", 0) == 0) each = 4 * std::stoll(t.substr(2));  // UTF-32 code units
  else throw std::invalid_argument("zarr field '" + field.name + "': unsupported typestr " + t);
  for (int64_t d : field.shape) each *= d;
  return each;
}

ZarrMetadata parse_zarr_metadata(std::string_view json_text, std::span<const ZarrField> expected_dtype,
                                 const std::string& where) {
  ZarrMetadata out;
  json meta;
  try {
    meta = json::parse(json_text);
  } catch (const json::exception& e) {
    throw std::runtime_error(where + ": not valid JSON: " + e.what());
  }
  try {
    if (!meta.is_object()) throw std::runtime_error(where + ": expected a JSON object");
    if (meta.at("zarr_format") != 2)
      throw std::runtime_error(where + ": zarr_format: expected 2, got " + meta.at("zarr_format").dump());
    if (meta.at("order") != "C")
      throw std::runtime_error(where + ": order: expected \"C\", got " + meta.at("order").dump());
    if (!meta.at("filters").is_null())
      throw std::runtime_error(where + ": filters: not supported: " + meta.at("filters").dump());
    const json& compressor = meta.at("compressor");
    if (compressor.is_object() && compressor.value("id", "") == "blosc") out.blosc = true;
    else if (!compressor.is_null())
      throw std::runtime_error(where + ": compressor: only blosc or null, got " + compressor.dump());
    out.size = single_extent(meta, "shape", where, true);
    out.chunk_records = single_extent(meta, "chunks", where, false);
    check_dtype(meta.at("dtype"), expected_dtype, where);
  } catch (const json::exception& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  for (const ZarrField& f : expected_dtype) out.record_bytes += zarr_field_bytes(f);
  if (out.chunk_records > kMaxChunkBytes / out.record_bytes)
    throw std::runtime_error(where + ": chunks: " + std::to_string(out.chunk_records) +
                             " records per chunk exceed 1 GiB");
  return out;
}

ZarrArray::ZarrArray(const std::filesystem::path& dir, std::span<const ZarrField> expected_dtype) : dir_(dir) {
  const std::filesystem::path meta_path = dir / ".zarray";
  if (!std::filesystem::exists(meta_path))
    throw std::runtime_error(meta_path.string() + ": missing (not a zarr array)");
  const std::vector<uint8_t> text = read_file_bytes(meta_path);
  meta_ = parse_zarr_metadata(std::string_view(reinterpret_cast<const char*>(text.data()), text.size()), expected_dtype,
                              meta_path.string());
}

const std::vector<uint8_t>& ZarrArray::chunk(int64_t k) {
  if (k == cached_chunk_) return cached_;
  const std::filesystem::path path = dir_ / std::to_string(k);
  if (!std::filesystem::exists(path)) throw std::runtime_error(path.string() + ": missing chunk file");
  std::vector<uint8_t> bytes = read_file_bytes(path);
  const size_t full = static_cast<size_t>(meta_.chunk_records * meta_.record_bytes);
  if (meta_.blosc) {
    cached_ = decompress_blosc_chunk(bytes, full, static_cast<size_t>(meta_.record_bytes), path.string());
  } else {
    if (bytes.size() != full)
      throw std::runtime_error(path.string() + ": raw chunk of " + std::to_string(bytes.size()) + " bytes (expected " +
                               std::to_string(full) + ")");
    cached_ = std::move(bytes);
  }
  cached_chunk_ = k;
  return cached_;
}

std::vector<uint8_t> ZarrArray::read(int64_t begin, int64_t end) {
  if (begin < 0 || end < begin || end > meta_.size)
    throw std::runtime_error(dir_.string() + ": records [" + std::to_string(begin) + ", " + std::to_string(end) +
                             ") out of range for " + std::to_string(meta_.size) + " records");
  std::vector<uint8_t> out(static_cast<size_t>((end - begin) * meta_.record_bytes));
  for (int64_t r = begin; r < end;) {
    const int64_t k = r / meta_.chunk_records, in_chunk = r - k * meta_.chunk_records;
    const int64_t n = std::min(end - r, meta_.chunk_records - in_chunk);
    const std::vector<uint8_t>& c = chunk(k);
    std::copy_n(c.begin() + in_chunk * meta_.record_bytes, n * meta_.record_bytes,
                out.begin() + (r - begin) * meta_.record_bytes);
    r += n;
  }
  return out;
}

}  // namespace up::storage
