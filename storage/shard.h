// Packed shards: fixed-shape float32 records for training at speed, memory-mapped for reading.
//
//   offset 0   ShardHeader (64 bytes, little-endian): magic "UPSHARD1", format version, schema
//              kind, floats per record, record count, records per checksum block, offsets
//   64         schema text (e.g. "pair history:20x5 future:80x3 source:1"), NUL-padded to 64 bytes
//   data       record_count × floats_per_record float32, row-major, 64-byte aligned
//   checksums  one CRC-32 (zlib's, computed by ISA-L: storage/crc32.h) per block of records_per_block records
//
// The reader checks the header (magic, version, schema, sizes against the file size) on open and
// each block's CRC the first time a record of it is read; every error names the file, the
// record or block, and the reason.
#pragma once

#include "core/data/pair_batch.h"
#include "core/data/scene.h"
#include "storage/atomic_file.h"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace up::storage {

enum class ShardKind : uint32_t { kScene = 1, kPair = 2 };

inline constexpr uint32_t kShardFormatVersion = 1;

// The record layout of a kind: scene = the seven tensors of core/data/scene.h in scene_tensor_fields()
// order (25,757 floats); pair = history (100), future (240), source code (1).
int64_t shard_record_floats(ShardKind kind);
std::string shard_schema_text(ShardKind kind);

void scene_to_record(const Scene& scene, std::span<float> record);
void record_to_scene_batch(std::span<const float> record, int64_t b, SceneBatch& batch);
void pair_to_record(const TrajectoryPair& pair, std::span<float> record);
TrajectoryPair record_to_pair(std::span<const float> record);  // record must have passed validate_record

class ShardWriter {
 public:
  ShardWriter(const std::filesystem::path& path, ShardKind kind, uint32_t records_per_block = 256);
  void append(std::span<const float> record);
  void append(const Scene& scene);
  void append(const TrajectoryPair& pair);
  void finish();  // writes checksums and the header, then commits the file (storage/atomic_file.h)

 private:
  void close_block();
  std::filesystem::path path_;
  AtomicFileWriter out_;  // abandoned without finish(): no partial file is left behind
  ShardKind kind_;
  uint32_t records_per_block_;
  uint64_t count_ = 0;
  uint32_t block_crc_ = 0;
  std::vector<uint32_t> checksums_;
  std::vector<float> scratch_;
  bool finished_ = false;
};

class ShardReader {
 public:
  explicit ShardReader(const std::filesystem::path& path);  // maps the file
  // For fuzzing and tests: the same checks on bytes in memory (which must outlive the reader).
  ShardReader(std::span<const uint8_t> bytes, std::string name);
  ~ShardReader();
  ShardReader(const ShardReader&) = delete;
  ShardReader& operator=(const ShardReader&) = delete;

  ShardKind kind() const { return kind_; }
  int64_t size() const { return static_cast<int64_t>(count_); }
  int64_t record_floats() const { return static_cast<int64_t>(floats_); }
  const std::string& name() const { return name_; }

  // The record's floats; throws "<file>: record i (block b): checksum mismatch" on corruption.
  std::span<const float> record(int64_t index) const;
  // Throws "<file>: record i: <key> non-finite at element k" for NaN/Inf, and for a pair whose
  // source is not a PairSource code; also verifies the block checksum.
  void validate_record(int64_t index) const;
  // For a caller that knows every block of this file has passed its check already (other
  // processes reading the same file checked their shares, and all succeeded): record() then no
  // longer computes checksums.
  void mark_all_blocks_verified() const;
  // For a reader about to touch most of the file: maps every page now, in one madvise
  // (MADV_POPULATE_READ), instead of one page fault per 4 KB page as records are read (a fault
  // costs ~2 us in a VM). A hint: does nothing where the kernel does not support it.
  void populate() const;

 private:
  void parse();
  void verify_block(uint64_t block) const;
  [[noreturn]] void fail_non_finite(int64_t index, std::span<const float> record) const;
  std::string name_;
  const uint8_t* bytes_ = nullptr;
  size_t size_ = 0;
  void* mapping_ = nullptr;
  ShardKind kind_ = ShardKind::kPair;
  uint64_t floats_ = 0, count_ = 0, data_offset_ = 0, checksum_offset_ = 0;
  uint32_t records_per_block_ = 1;
  mutable std::unique_ptr<std::atomic<uint8_t>[]> verified_;
};

}  // namespace up::storage
