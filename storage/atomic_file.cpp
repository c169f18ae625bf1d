#include "storage/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace up::storage {
namespace {

[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw std::runtime_error(path + ": " + what + " failed: " + std::strerror(errno));
}

void fsync_directory(const std::string& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) fail("open directory", directory);
  const int result = ::fsync(fd);
  ::close(fd);
  if (result != 0) fail("fsync directory", directory);
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view bytes) {
  const std::string temporary = path + ".tmp";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("open", temporary);
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      fail("write", temporary);
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    fail("fsync", temporary);
  }
  if (::close(fd) != 0) fail("close", temporary);
  if (::rename(temporary.c_str(), path.c_str()) != 0) fail("rename to " + path, temporary);
  const std::filesystem::path parent = std::filesystem::absolute(path).parent_path();
  fsync_directory(parent.string());
}

int remove_stale_temporaries(const std::string& directory) {
  int removed = 0;
  if (!std::filesystem::is_directory(directory)) return 0;
  for (const auto& entry : std::filesystem::directory_iterator(directory))
    if (entry.is_regular_file() && entry.path().extension() == ".tmp") removed += std::filesystem::remove(entry.path());
  return removed;
}

}  // namespace up::storage
