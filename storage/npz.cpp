#include "storage/npz.h"

#include "storage/atomic_file.h"
#include "storage/file_bytes.h"

#include <algorithm>
#include <stdexcept>

namespace up::storage {

void NpzArchive::add(std::string key, NpyArray array) {
  for (auto& [k, a] : arrays_)
    if (k == key) {
      a = std::move(array);
      return;
    }
  arrays_.emplace_back(std::move(key), std::move(array));
}

bool NpzArchive::contains(std::string_view key) const {
  return std::any_of(arrays_.begin(), arrays_.end(), [&](const auto& kv) { return kv.first == key; });
}

const NpyArray& NpzArchive::array(std::string_view key) const {
  for (const auto& [k, a] : arrays_)
    if (k == key) return a;
  throw std::runtime_error(source_ + ": missing key '" + std::string(key) + "'");
}

std::vector<std::string> NpzArchive::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : arrays_) out.push_back(kv.first);
  return out;
}

void NpzArchive::check_shape_of(std::string_view key, const Shape& expected) const {
  const Shape& got = array(key).shape;
  bool ok = got.size() == expected.size();
  for (size_t i = 0; ok && i < got.size(); ++i) ok = expected[i] < 0 || expected[i] == got[i];
  if (!ok)
    throw std::runtime_error(where(key) + ": expected shape " + shape_string(expected) + ", got " + shape_string(got));
}

Tensor NpzArchive::tensor(std::string_view key, const Shape& expected) const {
  check_shape_of(key, expected);
  return npy_to_tensor(array(key), where(key));
}

std::vector<int64_t> NpzArchive::integers(std::string_view key, const Shape& expected) const {
  check_shape_of(key, expected);
  return npy_to_int64(array(key), where(key));
}

std::string NpzArchive::text(std::string_view key) const { return npy_to_string(array(key), where(key)); }

NpzArchive parse_npz(std::span<const uint8_t> bytes, std::string_view source) {
  NpzArchive archive{std::string(source)};
  for (ZipMember& m : parse_zip(bytes, source)) {
    const std::string member_where = std::string(source) + ": " + m.name;
    if (m.name.size() < 5 || m.name.substr(m.name.size() - 4) != ".npy")
      throw std::runtime_error(member_where + ": not an .npy member");
    archive.add(m.name.substr(0, m.name.size() - 4), parse_npy(std::move(m.data), member_where));
  }
  return archive;
}

std::vector<uint8_t> serialize_npz(const NpzArchive& archive, ZipCompression compression) {
  std::vector<ZipMember> members;
  for (const std::string& key : archive.keys()) members.push_back({key + ".npy", serialize_npy(archive.array(key))});
  return serialize_zip(members, compression);
}

NpzArchive read_npz(const std::filesystem::path& path) { return parse_npz(read_file_bytes(path), path.string()); }

void write_npz(const std::filesystem::path& path, const NpzArchive& archive, ZipCompression compression) {
  write_file_atomically(path, serialize_npz(archive, compression));
}

}  // namespace up::storage
