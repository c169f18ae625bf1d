#include "storage/shard.h"

#include "storage/crc32.h"
#include "storage/file_bytes.h"

#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace up::storage {
namespace {

constexpr char kMagic[8] = {'U', 'P', 'S', 'H', 'A', 'R', 'D', '1'};
constexpr size_t kHeaderSize = 64;
constexpr size_t kAlignment = 64;

struct ShardHeader {  // exactly 64 bytes on disk, little-endian (x86/ARM hosts)
  char magic[8];
  uint32_t version;
  uint32_t kind;
  uint64_t record_floats;
  uint64_t record_count;
  uint32_t records_per_block;
  uint32_t schema_bytes;
  uint64_t data_offset;
  uint64_t checksum_offset;
  uint64_t reserved;
};
static_assert(sizeof(ShardHeader) == kHeaderSize);

uint64_t align_up(uint64_t v) { return (v + kAlignment - 1) / kAlignment * kAlignment; }

[[noreturn]] void fail(const std::string& where, const std::string& reason) {
  throw std::runtime_error(where + ": " + reason);
}

}  // namespace

int64_t shard_record_floats(ShardKind kind) {
  if (kind == ShardKind::kPair) return kHistorySteps * kHistoryFeatures + kFutureSteps * kFutureFeatures + 1;
  int64_t n = 0;
  for (const SceneTensorField& f : scene_tensor_fields()) n += shape_numel(f.sample_shape);
  return n;
}

std::string shard_schema_text(ShardKind kind) {
  if (kind == ShardKind::kPair) return "pair history:20x5 future:80x3 source:1";
  std::string text = "scene";
  for (const SceneTensorField& f : scene_tensor_fields()) {  // appends only: GCC 12 warns falsely on operator+
    text.append(" ").append(f.key).append(":");
    for (size_t i = 0; i < f.sample_shape.size(); ++i)
      text.append(i ? "x" : "").append(std::to_string(f.sample_shape[i]));
  }
  return text;
}

void scene_to_record(const Scene& scene, std::span<float> record) {
  float* out = record.data();
  for (const SceneTensorField& f : scene_tensor_fields()) {
    const Tensor& t = scene.*f.in_scene;
    out = std::copy(t.data(), t.data() + t.numel(), out);
  }
}

void record_to_scene_batch(std::span<const float> record, int64_t b, SceneBatch& batch) {
  const float* in = record.data();
  for (const SceneTensorField& f : scene_tensor_fields()) {
    const int64_t n = shape_numel(f.sample_shape);
    std::copy(in, in + n, (batch.*f.in_batch).data() + b * n);
    in += n;
  }
}

void pair_to_record(const TrajectoryPair& pair, std::span<float> record) {
  float* out = std::copy(pair.history.begin(), pair.history.end(), record.data());
  out = std::copy(pair.future.begin(), pair.future.end(), out);
  *out = static_cast<float>(static_cast<int32_t>(pair.source));
}

TrajectoryPair record_to_pair(std::span<const float> record) {
  TrajectoryPair pair;
  const float* in = record.data();
  std::copy(in, in + pair.history.size(), pair.history.begin());
  in += pair.history.size();
  std::copy(in, in + pair.future.size(), pair.future.begin());
  pair.source = static_cast<PairSource>(static_cast<int32_t>(in[pair.future.size()]));
  return pair;
}

// ------------------------------------------------------------------------------------------------
ShardWriter::ShardWriter(const std::filesystem::path& path, ShardKind kind, uint32_t records_per_block)
    : path_(path),
      out_(path),
      kind_(kind),
      records_per_block_(std::max<uint32_t>(records_per_block, 1)),
      scratch_(static_cast<size_t>(shard_record_floats(kind))) {
  const std::string schema = shard_schema_text(kind);
  std::vector<char> prefix(align_up(kHeaderSize + schema.size() + 1), 0);  // header written by finish()
  std::memcpy(prefix.data() + kHeaderSize, schema.data(), schema.size());
  out_.write(prefix.data(), prefix.size());
  block_crc_ = 0;
}

void ShardWriter::append(std::span<const float> record) {
  if (static_cast<int64_t>(record.size()) != shard_record_floats(kind_))
    throw std::invalid_argument(path_.string() + ": record of " + std::to_string(record.size()) +
                                " floats, schema needs " + std::to_string(shard_record_floats(kind_)));
  out_.write(record.data(), record.size_bytes());
  block_crc_ = crc32_update(block_crc_, record.data(), record.size_bytes());
  if (++count_ % records_per_block_ == 0) close_block();
}

void ShardWriter::append(const Scene& scene) {
  validate_scene(scene, path_.string() + ": record " + std::to_string(count_));
  scene_to_record(scene, scratch_);
  append(std::span<const float>(scratch_));
}

void ShardWriter::append(const TrajectoryPair& pair) {
  validate_pair(pair, path_.string() + ": record " + std::to_string(count_));
  pair_to_record(pair, scratch_);
  append(std::span<const float>(scratch_));
}

void ShardWriter::close_block() {
  checksums_.push_back(block_crc_);
  block_crc_ = 0;
}

void ShardWriter::finish() {
  if (finished_) return;
  if (count_ % records_per_block_ != 0) close_block();
  const std::string schema = shard_schema_text(kind_);
  ShardHeader h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.version = kShardFormatVersion;
  h.kind = static_cast<uint32_t>(kind_);
  h.record_floats = static_cast<uint64_t>(shard_record_floats(kind_));
  h.record_count = count_;
  h.records_per_block = records_per_block_;
  h.schema_bytes = static_cast<uint32_t>(schema.size());
  h.data_offset = align_up(kHeaderSize + schema.size() + 1);
  h.checksum_offset = h.data_offset + count_ * h.record_floats * sizeof(float);
  out_.write(checksums_.data(), checksums_.size() * sizeof(uint32_t));
  out_.write_at(0, &h, sizeof h);
  out_.commit();
  finished_ = true;
}

// ------------------------------------------------------------------------------------------------
ShardReader::ShardReader(const std::filesystem::path& path) : name_(path.string()) {
  {
    const InputFile file(path);  // a regular file, its size from the file system
    size_ = static_cast<size_t>(file.size());
    if (size_ > 0) {
      mapping_ = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, file.descriptor(), 0);
      if (mapping_ == MAP_FAILED) {
        mapping_ = nullptr;
        fail(name_, std::string("mmap failed: ") + std::strerror(errno));
      }
      bytes_ = static_cast<const uint8_t*>(mapping_);
    }
  }
  try {
    parse();
  } catch (...) {
    if (mapping_) ::munmap(mapping_, size_);
    throw;
  }
}

ShardReader::ShardReader(std::span<const uint8_t> bytes, std::string name)
    : name_(std::move(name)), bytes_(bytes.data()), size_(bytes.size()) {
  parse();
}

ShardReader::~ShardReader() {
  if (mapping_) ::munmap(mapping_, size_);
}

void ShardReader::parse() {
  if (size_ < kHeaderSize) fail(name_, "not a shard (file too short; truncated?)");
  ShardHeader h;
  std::memcpy(&h, bytes_, sizeof h);
  if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) fail(name_, "not a shard (wrong magic)");
  if (h.version != kShardFormatVersion)
    fail(name_, "unsupported shard format version " + std::to_string(h.version) + " (this build reads " +
                    std::to_string(kShardFormatVersion) + ")");
  if (h.kind != static_cast<uint32_t>(ShardKind::kScene) && h.kind != static_cast<uint32_t>(ShardKind::kPair))
    fail(name_, "unknown schema kind " + std::to_string(h.kind));
  kind_ = static_cast<ShardKind>(h.kind);
  const std::string expected = shard_schema_text(kind_);
  if (h.schema_bytes != expected.size() || kHeaderSize + h.schema_bytes > size_ ||
      std::memcmp(bytes_ + kHeaderSize, expected.data(), expected.size()) != 0)
    fail(name_, "schema mismatch (this build expects '" + expected + "')");
  if (h.record_floats != static_cast<uint64_t>(shard_record_floats(kind_)))
    fail(name_, "record size " + std::to_string(h.record_floats) + " floats does not match the schema");
  if (h.records_per_block == 0) fail(name_, "zero records per checksum block");
  floats_ = h.record_floats;
  count_ = h.record_count;
  records_per_block_ = h.records_per_block;
  data_offset_ = h.data_offset;
  checksum_offset_ = h.checksum_offset;
  const uint64_t record_bytes = floats_ * sizeof(float);
  const uint64_t blocks = (count_ + records_per_block_ - 1) / records_per_block_;
  if (data_offset_ % kAlignment != 0 || data_offset_ < kHeaderSize + h.schema_bytes || count_ > size_ / record_bytes ||
      checksum_offset_ != data_offset_ + count_ * record_bytes || checksum_offset_ > size_ ||
      size_ - checksum_offset_ != blocks * sizeof(uint32_t))
    fail(name_, "size mismatch: header says " + std::to_string(count_) + " records, the file has " +
                    std::to_string(size_) + " bytes (truncated?)");
  verified_ = std::make_unique<std::atomic<uint8_t>[]>(static_cast<size_t>(blocks));
}

void ShardReader::verify_block(uint64_t block) const {
  if (verified_[block].load(std::memory_order_acquire)) return;
  const uint64_t first = block * records_per_block_;
  const uint64_t n = std::min<uint64_t>(records_per_block_, count_ - first);
  const uint64_t record_bytes = floats_ * sizeof(float);
  const uint32_t crc = crc32_update(0, bytes_ + data_offset_ + first * record_bytes, n * record_bytes);
  uint32_t stored;
  std::memcpy(&stored, bytes_ + checksum_offset_ + block * sizeof(uint32_t), sizeof stored);
  if (crc != stored)
    fail(name_, "record " + std::to_string(first) + ".." + std::to_string(first + n - 1) + " (block " +
                    std::to_string(block) + "): checksum mismatch (corrupt data)");
  verified_[block].store(1, std::memory_order_release);
}

void ShardReader::populate() const {
#ifdef MADV_POPULATE_READ
  if (mapping_) ::madvise(mapping_, size_, MADV_POPULATE_READ);
#endif
}

void ShardReader::mark_all_blocks_verified() const {
  const uint64_t blocks = (count_ + records_per_block_ - 1) / records_per_block_;
  for (uint64_t block = 0; block < blocks; ++block) verified_[block].store(1, std::memory_order_release);
}

std::span<const float> ShardReader::record(int64_t index) const {
  if (index < 0 || static_cast<uint64_t>(index) >= count_)
    throw std::out_of_range(name_ + ": record " + std::to_string(index) + " of " + std::to_string(count_));
  verify_block(static_cast<uint64_t>(index) / records_per_block_);
  // The data offset is 64-byte aligned in a page-aligned mapping, so float access is aligned.
  const auto* data = reinterpret_cast<const float*>(bytes_ + data_offset_);
  return {data + static_cast<uint64_t>(index) * floats_, floats_};
}

namespace {
// Whether every value is finite, branch-free over the exponent bits (vectorised); the caller
// looks for the culprit only when this says no.
bool all_finite(std::span<const float> values) {
  constexpr uint32_t kExponent = 0x7f800000u;  // all ones: infinity or NaN
  uint32_t non_finite = 0;
  for (const float v : values)
    non_finite |= static_cast<uint32_t>((std::bit_cast<uint32_t>(v) & kExponent) == kExponent);
  return non_finite == 0;
}
}  // namespace

void ShardReader::validate_record(int64_t index) const {
  const std::span<const float> r = record(index);
  if (!all_finite(r)) fail_non_finite(index, r);
  if (kind_ == ShardKind::kPair) {
    const float source = r.back();
    if (source != std::floor(source) || source < 0 || source > static_cast<float>(PairSource::kLyft))
      fail(name_,
           "record " + std::to_string(index) + ": source " + std::to_string(source) + " is not a source code (0..3)");
  }
}

void ShardReader::fail_non_finite(int64_t index, std::span<const float> r) const {
  const size_t i =
      static_cast<size_t>(std::find_if(r.begin(), r.end(), [](float v) { return !std::isfinite(v); }) - r.begin());
  std::string key = kind_ == ShardKind::kPair ? (i < 100 ? "history" : i < 340 ? "future" : "source") : "";
  if (kind_ == ShardKind::kScene) {
    size_t offset = 0;
    for (const SceneTensorField& f : scene_tensor_fields()) {
      const auto n = static_cast<size_t>(shape_numel(f.sample_shape));
      if (i < offset + n) {
        key = std::string(f.key);
        break;
      }
      offset += n;
    }
  }
  fail(name_, "record " + std::to_string(index) + ": " + key + " non-finite at element " + std::to_string(i));
}

}  // namespace up::storage
