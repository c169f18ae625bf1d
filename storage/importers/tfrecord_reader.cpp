#include "storage/importers/tfrecord_reader.h"

#include "storage/file_bytes.h"
#include "storage/importers/crc32c.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace up::storage {
namespace {

constexpr uint64_t kHeaderBytes = 12;  // length (8) + masked length CRC (4)
constexpr uint64_t kFooterBytes = 4;   // masked data CRC

uint32_t load_u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;  // little-endian host (x86-64)
}

uint64_t load_u64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

std::string hex32(uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08X", v);
  return text;
}

uint64_t stream_size(std::istream& in) {
  in.seekg(0, std::ios::end);
  const auto end = in.tellg();
  in.seekg(0, std::ios::beg);
  return end < 0 ? 0 : static_cast<uint64_t>(end);
}

}  // namespace

TfRecordReader::TfRecordReader(const std::filesystem::path& path) : source_(path.string()) {
  size_ = InputFile(path).size();  // a regular file, its size from the file system
  auto file = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*file) throw std::runtime_error(source_ + ": cannot open TFRecord file");
  in_ = std::move(file);
}

TfRecordReader::TfRecordReader(std::string bytes, std::string source_name)
    : in_(std::make_unique<std::istringstream>(std::move(bytes))), source_(std::move(source_name)) {
  size_ = stream_size(*in_);
}

void TfRecordReader::fail(uint64_t record_offset, const std::string& reason) const {
  throw std::runtime_error(source_ + ": record " + std::to_string(index_) + " at offset " +
                           std::to_string(record_offset) + ": " + reason);
}

bool TfRecordReader::next(std::vector<uint8_t>& data) {
  if (offset_ == size_) return false;
  ++index_;
  const uint64_t start = offset_;
  const uint64_t left = size_ - start;
  if (left < kHeaderBytes) fail(start, "truncated header (" + std::to_string(left) + " of 12 bytes)");
  uint8_t header[kHeaderBytes];
  if (!in_->read(reinterpret_cast<char*>(header), kHeaderBytes)) fail(start, "read error (the file shrank?)");
  const uint32_t length_crc = masked_crc32c(std::span<const uint8_t>(header, 8));
  if (length_crc != load_u32(header + 8))
    fail(start, "length CRC mismatch (stored " + hex32(load_u32(header + 8)) + ", computed " + hex32(length_crc) + ")");
  const uint64_t length = load_u64(header);
  if (length > left - kHeaderBytes || left - kHeaderBytes - length < kFooterBytes)
    fail(start, "truncated record: length " + std::to_string(length) + " but only " +
                    std::to_string(left - kHeaderBytes) + " bytes follow the header");
  data.resize(length);
  uint8_t footer[kFooterBytes];
  in_->read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(length));
  in_->read(reinterpret_cast<char*>(footer), kFooterBytes);
  if (!*in_) fail(start, "read error");
  const uint32_t data_crc = masked_crc32c(data);
  if (data_crc != load_u32(footer))
    fail(start, "data CRC mismatch (stored " + hex32(load_u32(footer)) + ", computed " + hex32(data_crc) + ")");
  offset_ = start + kHeaderBytes + length + kFooterBytes;
  return true;
}

}  // namespace up::storage
