#include "storage/atomic_file.h"

#include "storage/file_bytes.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

namespace up::storage {
namespace {

constexpr size_t kBufferBytes = size_t{1} << 20;  // writes smaller than this are gathered first

[[noreturn]] void throw_errno(int error, const std::filesystem::path& path, const std::string& call) {
  throw std::system_error(error, std::generic_category(), path.string() + ": " + call);
}

// "<dir>/<name>.<pid>-<n>.tmp": unique within this process by the counter, across processes by the pid.
std::filesystem::path temporary_name(const std::filesystem::path& path) {
  static std::atomic<uint64_t> counter{0};
  std::filesystem::path temporary = path;
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict, GCC bug 105329) on "." + to_string(...).
  std::string suffix = std::to_string(::getpid());
  suffix.append("-").append(std::to_string(counter.fetch_add(1))).append(".tmp");
  temporary += ".";
  temporary += suffix;
  return temporary;
}

int create_temporary(const std::filesystem::path& path, std::filesystem::path& temporary) {
  for (;;) {  // O_EXCL: a name that exists (a stale file of a reused pid) is never shared
    temporary = temporary_name(path);
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) return fd;
    if (errno != EEXIST) throw_errno(errno, temporary, "open for writing (the temporary of " + path.string() + ")");
  }
}

// Writes every byte (at `offset` with pwrite when offset >= 0); returns 0 or the failing call's errno.
int write_all(int fd, const std::byte* data, size_t bytes, off_t offset) {
  while (bytes > 0) {
    const ssize_t n = offset >= 0 ? ::pwrite(fd, data, bytes, offset) : ::write(fd, data, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    if (n == 0) return EIO;
    data += n;
    bytes -= static_cast<size_t>(n);
    if (offset >= 0) offset += n;
  }
  return 0;
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path, std::span<const std::byte> bytes) {
  AtomicFileWriter writer(path);
  writer.write(bytes);
  writer.commit();
}

void copy_file_atomically(const std::filesystem::path& from, const std::filesystem::path& to) {
  const InputFile in(from);
  AtomicFileWriter out(to);
  std::vector<std::byte> piece(std::min<uint64_t>(in.size(), kBufferBytes));
  for (uint64_t at = 0; at < in.size(); at += piece.size()) {
    const size_t bytes = static_cast<size_t>(std::min<uint64_t>(piece.size(), in.size() - at));
    in.read_at(at, piece.data(), bytes);
    out.write(std::span(piece.data(), bytes));
  }
  out.commit();
}

AtomicFileWriter::AtomicFileWriter(std::filesystem::path path) : path_(std::move(path)) {
  fd_ = create_temporary(path_, temporary_);
}

AtomicFileWriter::~AtomicFileWriter() { abandon(); }

void AtomicFileWriter::abandon() noexcept {
  if (fd_ < 0) return;
  ::close(fd_);
  fd_ = -1;
  ::unlink(temporary_.c_str());
}

void AtomicFileWriter::fail(const char* call, int error) {
  abandon();
  throw_errno(error, path_, std::string(call) + " (temporary " + temporary_.filename().string() + ")");
}

void AtomicFileWriter::write(std::span<const std::byte> bytes) {
  if (fd_ < 0) throw std::logic_error(path_.string() + ": write after commit or failure");
  size_ += bytes.size();
  if (buffer_.size() + bytes.size() <= kBufferBytes) {
    buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
    return;
  }
  flush();
  if (const int error = write_all(fd_, bytes.data(), bytes.size(), -1)) fail("write", error);
}

void AtomicFileWriter::flush() {
  if (buffer_.empty()) return;
  if (const int error = write_all(fd_, buffer_.data(), buffer_.size(), -1)) fail("write", error);
  buffer_.clear();
}

void AtomicFileWriter::write_at(uint64_t offset, const void* data, size_t bytes) {
  if (fd_ < 0) throw std::logic_error(path_.string() + ": write after commit or failure");
  if (offset > size_ || bytes > size_ - offset)
    throw std::logic_error(path_.string() + ": write_at past the bytes written so far");
  flush();
  if (const int error = write_all(fd_, static_cast<const std::byte*>(data), bytes, static_cast<off_t>(offset)))
    fail("write", error);
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) throw std::logic_error(path_.string() + ": commit after commit or failure");
  flush();
  if (::fsync(fd_) != 0) fail("fsync", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temporary_.c_str());
    throw_errno(error, path_, "close (temporary " + temporary_.filename().string() + ")");
  }
  if (::rename(temporary_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary_.c_str());
    throw_errno(error, path_, "rename from " + temporary_.filename().string());
  }
  const std::filesystem::path parent = path_.parent_path();
  fsync_directory(parent.empty() ? std::filesystem::path(".") : parent);
}

void fsync_directory(const std::filesystem::path& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw_errno(errno, directory, "open directory");
  const int result = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (result != 0) throw_errno(error, directory, "fsync directory");
}

int remove_stale_temporaries(const std::filesystem::path& directory) {
  int removed = 0;
  if (!std::filesystem::is_directory(directory)) return 0;
  for (const auto& entry : std::filesystem::directory_iterator(directory))
    if (entry.is_regular_file() && entry.path().extension() == ".tmp") removed += std::filesystem::remove(entry.path());
  return removed;
}

}  // namespace up::storage
