#include "storage/record_log.h"

#include "storage/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>
#include <string>
#include <system_error>

namespace up::storage {
namespace {

[[noreturn]] void fail(int error, const std::filesystem::path& path, const std::string& call) {
  throw std::system_error(error, std::generic_category(), path.string() + ": " + call);
}

// Whether the file is empty or its last byte is a newline (it does not end in a torn record).
bool ends_cleanly(int fd, const std::filesystem::path& path, off_t size) {
  if (size == 0) return true;
  char last = 0;
  if (::pread(fd, &last, 1, size - 1) != 1) fail(errno, path, "read the last byte");
  return last == '\n';
}

struct Descriptor {
  int fd;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

void append_record(const std::filesystem::path& path, std::string_view record) {
  if (record.find('\n') != std::string_view::npos)
    throw std::invalid_argument(path.string() + ": a record may not contain a newline");
  const bool existed = std::filesystem::exists(path);
  const Descriptor file{::open(path.c_str(), O_RDWR | O_APPEND | O_CREAT | O_CLOEXEC, 0644)};
  if (file.fd < 0) fail(errno, path, "open for appending");
  struct stat info {};
  if (::fstat(file.fd, &info) != 0) fail(errno, path, "fstat");
  std::string line = ends_cleanly(file.fd, path, info.st_size) ? "" : "\n";  // closes off a torn record
  line.append(record).push_back('\n');
  ssize_t written;
  do written = ::write(file.fd, line.data(), line.size());
  while (written < 0 && errno == EINTR);
  if (written != static_cast<ssize_t>(line.size())) fail(written < 0 ? errno : ENOSPC, path, "append a record");
  if (::fsync(file.fd) != 0) fail(errno, path, "fsync");
  if (!existed) fsync_directory(path.parent_path().empty() ? "." : path.parent_path());
}

}  // namespace up::storage
