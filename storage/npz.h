// A .npz file: named .npy arrays in a zip (np.savez stores them, np.savez_compressed deflates).
// Keys are the member names without ".npy", in file order.
//
// Typed access validates as it reads: tensor(key, shape) checks the key is present, the dtype is
// numeric, the shape matches (-1 = any extent) and every value is finite, and its error names the
// archive, the key and the reason, e.g. "scenes/a.npz: lanes: expected shape (40, 50, 7), got (40, 50)".
#pragma once

#include "storage/npy.h"
#include "storage/zip_archive.h"

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace up::storage {

class NpzArchive {
 public:
  explicit NpzArchive(std::string source = "<memory>") : source_(std::move(source)) {}

  void add(std::string key, NpyArray array);  // replaces an existing key
  bool contains(std::string_view key) const;
  const NpyArray& array(std::string_view key) const;  // throws "<source>: missing key '<key>'"
  std::vector<std::string> keys() const;
  const std::string& source() const { return source_; }

  Tensor tensor(std::string_view key, const Shape& expected) const;
  std::vector<int64_t> integers(std::string_view key, const Shape& expected) const;
  std::string text(std::string_view key) const;

 private:
  std::string where(std::string_view key) const { return source_ + ": " + std::string(key); }
  void check_shape_of(std::string_view key, const Shape& expected) const;

  std::string source_;
  std::vector<std::pair<std::string, NpyArray>> arrays_;
};

NpzArchive parse_npz(std::span<const uint8_t> bytes, std::string_view source);
std::vector<uint8_t> serialize_npz(const NpzArchive& archive, ZipCompression compression);

NpzArchive read_npz(const std::filesystem::path& path);
void write_npz(const std::filesystem::path& path, const NpzArchive& archive, ZipCompression compression);

}  // namespace up::storage
