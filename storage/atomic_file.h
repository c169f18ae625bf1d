// The one way the program writes a file. Every file (checkpoints, dictionary files, shards,
// safetensors, .npz, caches, reports, config texts, fingerprints) is replaced crash-safely:
//
//   1. the bytes go to a temporary beside the target, "<path>.<pid>-<n>.tmp", created with
//      O_EXCL, so two writers (threads or processes) never share a temporary;
//   2. the temporary is fsynced and closed;
//   3. it is renamed over <path> (atomic within one file system);
//   4. the directory is fsynced, so the rename itself survives a power loss.
//
// After a crash at any point <path> holds either its old content or the whole new content, never
// a mix or an empty file. On any error the temporary is removed, <path> is untouched, and the
// exception (std::system_error) names the path, the failing call and errno's text.
//
// Append-only records (RUN_DIR/metrics/*.jsonl) are the one exception to "replace the whole
// file": storage/record_appender.h writes them under its own documented rule.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

namespace up::storage {

void write_file_atomically(const std::filesystem::path& path, std::span<const std::byte> bytes);
inline void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  write_file_atomically(path, std::as_bytes(std::span(bytes.data(), bytes.size())));
}
inline void write_file_atomically(const std::filesystem::path& path, std::span<const uint8_t> bytes) {
  write_file_atomically(path, std::as_bytes(bytes));
}

// Copies `from` (a regular file) to `to` under the same rule, in pieces.
void copy_file_atomically(const std::filesystem::path& from, const std::filesystem::path& to);

// A file written piece by piece (a shard's records, a safetensors file's tensors) under the same
// rule: the target appears, whole, only at commit(). Destroyed without commit() (an exception on
// the way), the writer removes its temporary and the old file stays as it was.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path path);  // creates the temporary
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(std::span<const std::byte> bytes);  // appends
  void write(const void* data, size_t bytes) { write({static_cast<const std::byte*>(data), bytes}); }
  void write(std::string_view text) { write(text.data(), text.size()); }
  // Overwrites bytes already written (a header that is known only at the end).
  void write_at(uint64_t offset, const void* data, size_t bytes);
  uint64_t size() const { return size_; }  // bytes written so far

  void commit();  // fsync, close, rename over the target, fsync the directory
  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& temporary() const { return temporary_; }

 private:
  void flush();
  void abandon() noexcept;
  [[noreturn]] void fail(const char* call, int error);  // removes the temporary, throws

  std::filesystem::path path_, temporary_;
  int fd_ = -1;
  uint64_t size_ = 0;
  std::vector<std::byte> buffer_;  // bytes not yet handed to write(2)
};

// fsyncs a directory, so that a file created or renamed in it survives a power loss.
void fsync_directory(const std::filesystem::path& directory);

// Removes stale "*.tmp" files left in `directory` by an interrupted write; returns how many.
int remove_stale_temporaries(const std::filesystem::path& directory);

}  // namespace up::storage
