#include "storage/zip_archive.h"

#include <zlib.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace up::storage {
namespace {

constexpr uint32_t kLocalHeaderSig = 0x04034b50;
constexpr uint32_t kCentralHeaderSig = 0x02014b50;
constexpr uint32_t kEndOfCentralDirSig = 0x06054b50;
constexpr uint32_t kZip64EndSig = 0x06064b50;
constexpr uint32_t kZip64LocatorSig = 0x07064b50;
constexpr size_t kEndOfCentralDirSize = 22;
constexpr size_t kCentralHeaderSize = 46;
constexpr size_t kLocalHeaderSize = 30;
constexpr uint32_t kUnset32 = 0xFFFFFFFFu;
constexpr uint16_t kMethodStored = 0;
constexpr uint16_t kMethodDeflated = 8;
constexpr uint64_t kMaxDeflateRatio = 1032;  // deflate cannot expand data by more than this

[[noreturn]] void fail(std::string_view where, const std::string& reason) {
  throw std::runtime_error(std::string(where) + ": " + reason);
}

// Bounds-checked little-endian reads from the archive.
class ByteReader {
 public:
  ByteReader(std::span<const uint8_t> bytes, std::string_view where) : bytes_(bytes), where_(where) {}
  uint64_t le(uint64_t offset, int width, std::string_view what) const {
    if (offset > bytes_.size() || bytes_.size() - offset < static_cast<uint64_t>(width))
      fail(where_, "truncated zip (" + std::string(what) + " at byte " + std::to_string(offset) + " is past the end)");
    uint64_t v = 0;
    for (int i = width - 1; i >= 0; --i) v = (v << 8) | bytes_[offset + static_cast<uint64_t>(i)];
    return v;
  }
  std::span<const uint8_t> slice(uint64_t offset, uint64_t size, std::string_view what) const {
    if (offset > bytes_.size() || bytes_.size() - offset < size)
      fail(where_, "truncated zip (" + std::string(what) + " runs past the end)");
    return bytes_.subspan(offset, size);
  }
  size_t size() const { return bytes_.size(); }
  const uint8_t* data() const { return bytes_.data(); }

 private:
  std::span<const uint8_t> bytes_;
  std::string_view where_;
};

struct CentralEntry {
  std::string name;
  uint16_t flags = 0;
  uint16_t method = 0;
  uint32_t crc = 0;
  uint64_t compressed_size = 0;
  uint64_t size = 0;
  uint64_t local_offset = 0;
};

struct CentralDirectory {
  uint64_t entries = 0;
  uint64_t offset = 0;
};

CentralDirectory find_central_directory(const ByteReader& r, std::string_view where) {
  if (r.size() < kEndOfCentralDirSize) fail(where, "not a zip file (too short; truncated?)");
  const size_t lowest = r.size() > 65535 + kEndOfCentralDirSize ? r.size() - 65535 - kEndOfCentralDirSize : 0;
  for (size_t at = r.size() - kEndOfCentralDirSize + 1; at-- > lowest;) {
    if (r.le(at, 4, "end record") != kEndOfCentralDirSig) continue;
    CentralDirectory dir{r.le(at + 10, 2, "entry count"), r.le(at + 16, 4, "directory offset")};
    if (dir.entries == 0xFFFF || dir.offset == kUnset32) {  // zip64: follow the locator
      if (at < 20 || r.le(at - 20, 4, "zip64 locator") != kZip64LocatorSig) fail(where, "zip64 locator missing");
      const uint64_t end64 = r.le(at - 20 + 8, 8, "zip64 end offset");
      if (r.le(end64, 4, "zip64 end record") != kZip64EndSig) fail(where, "bad zip64 end record signature");
      dir = {r.le(end64 + 32, 8, "zip64 entry count"), r.le(end64 + 48, 8, "zip64 directory offset")};
    }
    return dir;
  }
  fail(where, "not a zip file (no end-of-central-directory record; truncated?)");
}

// The zip64 extended-information extra field replaces each 32-bit field that reads 0xFFFFFFFF.
void apply_zip64_extra(std::span<const uint8_t> extra, CentralEntry& e, std::string_view where) {
  ByteReader r(extra, where);
  for (uint64_t at = 0; at + 4 <= extra.size();) {
    const uint64_t id = r.le(at, 2, "extra id");
    const uint64_t len = r.le(at + 2, 2, "extra length");
    if (id == 0x0001) {
      uint64_t field = at + 4;
      for (uint64_t* value : {&e.size, &e.compressed_size, &e.local_offset}) {
        if (*value != kUnset32) continue;
        if (field + 8 > at + 4 + len) fail(where, e.name + ": zip64 extra field too short");
        *value = r.le(field, 8, "zip64 size");
        field += 8;
      }
      return;
    }
    at += 4 + len;
  }
}

std::vector<CentralEntry> read_central_directory(const ByteReader& r, std::string_view where) {
  const CentralDirectory dir = find_central_directory(r, where);
  if (dir.entries > r.size() / kCentralHeaderSize) fail(where, "corrupt zip: more entries than bytes");
  std::vector<CentralEntry> entries;
  uint64_t at = dir.offset;
  for (uint64_t i = 0; i < dir.entries; ++i) {
    if (r.le(at, 4, "central header") != kCentralHeaderSig)
      fail(where, "corrupt zip: bad central directory signature for entry " + std::to_string(i));
    CentralEntry e;
    e.flags = static_cast<uint16_t>(r.le(at + 8, 2, "flags"));
    e.method = static_cast<uint16_t>(r.le(at + 10, 2, "method"));
    e.crc = static_cast<uint32_t>(r.le(at + 16, 4, "crc"));
    e.compressed_size = r.le(at + 20, 4, "compressed size");
    e.size = r.le(at + 24, 4, "size");
    const uint64_t name_len = r.le(at + 28, 2, "name length");
    const uint64_t extra_len = r.le(at + 30, 2, "extra length");
    const uint64_t comment_len = r.le(at + 32, 2, "comment length");
    e.local_offset = r.le(at + 42, 4, "local offset");
    const auto name = r.slice(at + kCentralHeaderSize, name_len, "member name");
    e.name.assign(name.begin(), name.end());
    apply_zip64_extra(r.slice(at + kCentralHeaderSize + name_len, extra_len, "extra field"), e, where);
    entries.push_back(std::move(e));
    at += kCentralHeaderSize + name_len + extra_len + comment_len;
  }
  return entries;
}

// zlib counts bytes in 32-bit uInt: a member of 4 GiB or more is handed to it in pieces of this size.
constexpr uint64_t kZlibPiece = uint64_t{1} << 30;

// Refills z's input and output windows from the remaining bytes, at most kZlibPiece at a time.
void refill(z_stream& z, const uint8_t* in_end, uint8_t* out_end) {
  if (z.avail_in == 0)
    z.avail_in = static_cast<uInt>(std::min<uint64_t>(kZlibPiece, static_cast<uint64_t>(in_end - z.next_in)));
  if (z.avail_out == 0)
    z.avail_out = static_cast<uInt>(std::min<uint64_t>(kZlibPiece, static_cast<uint64_t>(out_end - z.next_out)));
}

// Inflates into exactly `size` bytes, the member's checked size, and never allocates more.
std::vector<uint8_t> inflate_raw(std::span<const uint8_t> in, uint64_t size, const std::string& where) {
  if (size > in.size() * kMaxDeflateRatio + 1024) fail(where, "corrupt zip: implausible uncompressed size");
  std::vector<uint8_t> out(static_cast<size_t>(size));
  uint8_t empty = 0;  // zlib refuses a null output pointer, even for no output
  uint8_t* const out_begin = out.empty() ? &empty : out.data();
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) fail(where, "zlib inflateInit2 failed");
  z.next_in = const_cast<Bytef*>(in.data());
  z.next_out = out_begin;
  int status = Z_OK;
  while (status == Z_OK) {
    refill(z, in.data() + in.size(), out_begin + out.size());
    status = inflate(&z, Z_NO_FLUSH);  // Z_BUF_ERROR: input used up or output full before the end
  }
  const uint64_t produced = static_cast<uint64_t>(z.next_out - out_begin);
  inflateEnd(&z);
  if (status != Z_STREAM_END || produced != size)
    fail(where, "corrupt deflate data (zlib status " + std::to_string(status) + ", " + std::to_string(produced) +
                    " of " + std::to_string(size) + " bytes)");
  return out;
}

std::vector<uint8_t> deflate_raw(const std::vector<uint8_t>& in) {
  z_stream z{};
  if (deflateInit2(&z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("zlib deflateInit2 failed");
  std::vector<uint8_t> out;
  std::vector<uint8_t> piece(size_t{1} << 20);
  const uint8_t* const in_end = in.data() + in.size();
  z.next_in = const_cast<Bytef*>(in.data());
  int status = Z_OK;
  while (status == Z_OK) {
    if (z.avail_in == 0) z.avail_in = static_cast<uInt>(std::min<uint64_t>(kZlibPiece, in_end - z.next_in));
    z.next_out = piece.data();
    z.avail_out = static_cast<uInt>(piece.size());
    status = deflate(&z, z.next_in + z.avail_in == in_end ? Z_FINISH : Z_NO_FLUSH);
    out.insert(out.end(), piece.data(), z.next_out);
  }
  deflateEnd(&z);
  if (status != Z_STREAM_END) throw std::runtime_error("zlib deflate failed (status " + std::to_string(status) + ")");
  return out;
}

uint32_t crc32_of(std::span<const uint8_t> data) {
  return static_cast<uint32_t>(crc32_z(crc32(0L, Z_NULL, 0), data.data(), data.size()));
}

void put_le(std::vector<uint8_t>& out, uint64_t value, int width) {
  for (int i = 0; i < width; ++i) out.push_back(static_cast<uint8_t>((value >> (8 * i)) & 0xFF));
}

}  // namespace

std::vector<ZipMember> parse_zip(std::span<const uint8_t> bytes, std::string_view where) {
  const ByteReader r(bytes, where);
  std::vector<ZipMember> members;
  for (const CentralEntry& e : read_central_directory(r, where)) {
    const std::string member_where = std::string(where) + ": " + e.name;
    if (e.flags & 0x1) fail(member_where, "encrypted zip members are not supported");
    if (r.le(e.local_offset, 4, "local header") != kLocalHeaderSig)
      fail(member_where, "corrupt zip: bad local header signature");
    const uint64_t data_at = e.local_offset + kLocalHeaderSize + r.le(e.local_offset + 26, 2, "name length") +
                             r.le(e.local_offset + 28, 2, "extra length");
    const auto compressed = r.slice(data_at, e.compressed_size, "member data");
    ZipMember m{e.name, {}};
    if (e.method == kMethodStored) {
      if (e.size != e.compressed_size) fail(member_where, "corrupt zip: stored member with two sizes");
      m.data.assign(compressed.begin(), compressed.end());
    } else if (e.method == kMethodDeflated) {
      m.data = inflate_raw(compressed, e.size, member_where);
    } else {
      fail(member_where,
           "unsupported zip compression method " + std::to_string(e.method) + " (stored or deflated only)");
    }
    if (crc32_of(m.data) != e.crc) fail(member_where, "CRC-32 mismatch (corrupt member)");
    members.push_back(std::move(m));
  }
  return members;
}

std::vector<uint8_t> serialize_zip(const std::vector<ZipMember>& members, ZipCompression compression) {
  if (members.size() >= 0xFFFF) throw std::invalid_argument("serialize_zip: too many members for a zip without zip64");
  const uint16_t method = compression == ZipCompression::kDeflated ? kMethodDeflated : kMethodStored;
  constexpr uint16_t kVersion = 20;    // 2.0: deflate
  constexpr uint16_t kDosDate = 0x21;  // 1980-01-01, so equal input gives equal bytes
  std::vector<uint8_t> out;
  std::vector<uint8_t> central;
  for (const ZipMember& m : members) {
    const std::vector<uint8_t> payload = method == kMethodDeflated ? deflate_raw(m.data) : m.data;
    if (m.data.size() >= kUnset32 || out.size() >= kUnset32)
      throw std::invalid_argument("serialize_zip: member '" + m.name + "' needs zip64 (4 GiB or more)");
    const uint32_t crc = crc32_of(m.data);
    auto common = [&](std::vector<uint8_t>& h) {
      put_le(h, kVersion, 2);
      put_le(h, 0, 2);
      put_le(h, method, 2);
      put_le(h, 0, 2);
      put_le(h, kDosDate, 2);
      put_le(h, crc, 4);
      put_le(h, payload.size(), 4);
      put_le(h, m.data.size(), 4);
      put_le(h, m.name.size(), 2);
      put_le(h, 0, 2);
    };
    put_le(central, kCentralHeaderSig, 4);
    put_le(central, kVersion, 2);
    common(central);
    put_le(central, 0, 2);
    put_le(central, 0, 2);
    put_le(central, 0, 2);
    put_le(central, 0, 4);
    put_le(central, out.size(), 4);
    central.insert(central.end(), m.name.begin(), m.name.end());

    put_le(out, kLocalHeaderSig, 4);
    common(out);
    out.insert(out.end(), m.name.begin(), m.name.end());
    out.insert(out.end(), payload.begin(), payload.end());
  }
  const uint64_t central_offset = out.size();
  out.insert(out.end(), central.begin(), central.end());
  put_le(out, kEndOfCentralDirSig, 4);
  put_le(out, 0, 2);
  put_le(out, 0, 2);
  put_le(out, members.size(), 2);
  put_le(out, members.size(), 2);
  put_le(out, central.size(), 4);
  put_le(out, central_offset, 4);
  put_le(out, 0, 2);
  return out;
}

}  // namespace up::storage
