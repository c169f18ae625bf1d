// Reading files without trusting them: every reader opens its file through InputFile, which
// refuses anything but a regular file (a directory named a.npz, /dev/zero, a FIFO), takes the size
// from the file system (fstat), never from how far a stream can be read, and reads only inside
// that size. Every error is a std::runtime_error that starts with the path. Writing is
// storage/atomic_file.h.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace up::storage {

class InputFile {
 public:
  explicit InputFile(const std::filesystem::path& path);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  uint64_t size() const { return size_; }
  const std::filesystem::path& path() const { return path_; }
  int descriptor() const { return fd_; }
  // Exactly `bytes` bytes from `offset`, which must lie inside size().
  void read_at(uint64_t offset, void* out, size_t bytes) const;

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

std::vector<uint8_t> read_file_bytes(const std::filesystem::path& path);
std::string read_file_text(const std::filesystem::path& path);

}  // namespace up::storage
