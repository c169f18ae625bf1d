#include "storage/framed_file.h"

#include "storage/file_bytes.h"
#include "storage/little_endian.h"
#include "storage/sha256.h"

#include <algorithm>
#include <array>
#include <cstring>

namespace up::storage {
namespace {

constexpr size_t kMagicBytes = 8;
constexpr size_t kDigestBytes = 32;

[[noreturn]] void fail(const std::string& name, const std::string& what) { throw FileFormatError(name + ": " + what); }

struct FrameHeader {
  uint64_t payload_bytes = 0;
  std::string_view digest;  // 32 bytes, inside the header
};

// Checks `header` (the file's first header_bytes() bytes, or all of it when shorter) against a
// file of `file_bytes` bytes.
FrameHeader check_header(std::string_view header, uint64_t file_bytes, const FrameFormat& format,
                         const std::string& name) {
  const uint64_t header_bytes = format.header_bytes();
  if (file_bytes < header_bytes)
    fail(name, "truncated: " + std::to_string(file_bytes) + " bytes, shorter than the " + std::to_string(header_bytes) +
                   "-byte header");
  if (header.substr(0, kMagicBytes) != format.magic)
    fail(name, "not a uniplanner " + std::string(format.kind) + " (bad magic)");
  const uint64_t version = get_le(header.data() + 8, 4);
  if (version != format.version)
    fail(name, std::string(format.kind) + " format version " + std::to_string(version) + ", this build reads version " +
                   std::to_string(format.version));
  size_t at = 12;
  if (format.reserved_word) {
    if (get_le(header.data() + at, 4) != 0) fail(name, "corrupt header (reserved word is not 0)");
    at += 4;
  }
  FrameHeader frame{get_le(header.data() + at, 8), header.substr(at + 8, kDigestBytes)};
  if (frame.payload_bytes > format.max_payload_bytes)
    fail(name, "corrupt header: it announces " + std::to_string(frame.payload_bytes) +
                   " payload bytes, more than the " + std::to_string(format.max_payload_bytes) + " a " +
                   std::string(format.kind) + " may hold");
  if (frame.payload_bytes != file_bytes - header_bytes)
    fail(name, "truncated or padded: the header promises " + std::to_string(frame.payload_bytes) +
                   " payload bytes, the file holds " + std::to_string(file_bytes - header_bytes));
  return frame;
}

void check_digest(std::string_view payload, const FrameHeader& frame, const std::string& name) {
  const std::array<uint8_t, 32> digest = sha256_digest(payload);
  if (std::memcmp(digest.data(), frame.digest.data(), kDigestBytes) != 0)
    fail(name, "checksum mismatch: the payload's SHA-256 does not match the header (corrupt)");
}

}  // namespace

std::string encode_framed(const FrameFormat& format, std::string_view payload) {
  std::string bytes(format.magic);
  append_le(bytes, format.version, 4);
  if (format.reserved_word) append_le(bytes, 0, 4);
  append_le(bytes, payload.size(), 8);
  const std::array<uint8_t, 32> digest = sha256_digest(payload);
  bytes.append(reinterpret_cast<const char*>(digest.data()), digest.size());
  bytes.append(payload);
  return bytes;
}

std::string_view decode_framed(std::string_view bytes, const FrameFormat& format, const std::string& name) {
  const FrameHeader frame = check_header(bytes, bytes.size(), format, name);
  const std::string_view payload = bytes.substr(format.header_bytes());
  check_digest(payload, frame, name);
  return payload;
}

std::string read_framed_file(const std::filesystem::path& path, const FrameFormat& format) {
  const std::string name = path.string();
  const InputFile file(path);
  std::string header(std::min<uint64_t>(file.size(), format.header_bytes()), '\0');
  file.read_at(0, header.data(), header.size());
  const FrameHeader frame = check_header(header, file.size(), format, name);
  std::string payload(frame.payload_bytes, '\0');
  file.read_at(format.header_bytes(), payload.data(), payload.size());
  check_digest(payload, frame, name);
  return payload;
}

}  // namespace up::storage
