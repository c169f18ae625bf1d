// The framed file: one header in front of a payload, shared by checkpoints and dictionary files.
//
//   offset  size  field (integers little-endian)
//   0       8     magic (the format's, e.g. "UPLNCKPT", "UPDICT\r\n")
//   8       4     uint32 format version
//   12      4     uint32 reserved word, 0          only when FrameFormat::reserved_word
//   +0      8     uint64 payload size in bytes (= file size - header size)
//   +8      32    SHA-256 of the payload
//   +40     ...   payload
//
// So a checkpoint's header is 56 bytes and a dictionary file's 52, as they always were.
// Reading checks, in order: the header's length, magic, version, reserved word, the payload size
// against the bytes there are (and the format's limit), then the SHA-256; only then is the
// payload handed to the format's own decoder. Every failure is a FileFormatError that starts
// with the file's name.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace up::storage {

// Any file whose bytes are not what its format promises (truncated, corrupt, foreign, another
// version): the one error type of every reader's format checks. what() names the file.
class FileFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FrameFormat {
  std::string_view magic;  // exactly 8 bytes
  uint32_t version = 1;
  bool reserved_word = false;  // a uint32 0 after the version (checkpoints)
  std::string_view kind;       // for messages: "checkpoint", "dictionary"
  uint64_t max_payload_bytes = ~uint64_t{0};

  constexpr uint64_t header_bytes() const { return 8 + 4 + (reserved_word ? 4 : 0) + 8 + 32; }
};

std::string encode_framed(const FrameFormat& format, std::string_view payload);
// The payload inside `bytes` (a view into it); throws FileFormatError "<name>: <what is wrong>".
std::string_view decode_framed(std::string_view bytes, const FrameFormat& format, const std::string& name);

// Reads a framed file without trusting it: a regular file, the header checked against the file
// system's size before the payload is read, and never more than that size read.
std::string read_framed_file(const std::filesystem::path& path, const FrameFormat& format);

}  // namespace up::storage
