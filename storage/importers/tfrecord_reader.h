// Reads TFRecord files record by record (ref/datasets.md §2.1; no file header, records concatenated):
//   offset 0       uint64 LE  length L
//   offset 8       uint32 LE  masked CRC-32C of the 8 length bytes
//   offset 12      L bytes    data
//   offset 12 + L  uint32 LE  masked CRC-32C of the data
// Both checksums are verified. Errors name the source, the record index and its byte offset:
//   "a.tfrecord: record 3 at offset 1234: data CRC mismatch (stored 0x..., computed 0x...)".
// Streams from the file (a real shard is hundreds of MB), holding one record at a time.
#pragma once

#include <cstdint>
#include <filesystem>
#include <istream>
#include <memory>
#include <string>
#include <vector>

namespace up::storage {

class TfRecordReader {
 public:
  explicit TfRecordReader(const std::filesystem::path& path);
  TfRecordReader(std::string bytes, std::string source_name);  // in memory (tests, fuzzing)

  // Fills `data` with the next record; false at a clean end of input. Throws std::runtime_error
  // on a truncated record, an oversized length or a checksum mismatch.
  bool next(std::vector<uint8_t>& data);

  int64_t record_index() const { return index_; }  // index of the record `next` returned last
  const std::string& source() const { return source_; }

 private:
  [[noreturn]] void fail(uint64_t record_offset, const std::string& reason) const;

  std::unique_ptr<std::istream> in_;
  std::string source_;
  uint64_t size_ = 0;    // bytes in the input
  uint64_t offset_ = 0;  // start of the next record
  int64_t index_ = -1;
};

}  // namespace up::storage
