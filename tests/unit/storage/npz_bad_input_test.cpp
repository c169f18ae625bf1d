// Bad .npz / .npy / shard input: every rejection is a std::exception whose message names the
// file, the key or record, and the reason. Nothing crashes (the fuzzers push this further).
#include "core/world/synthetic_dataset.h"
#include "storage/data_files.h"
#include "storage/file_bytes.h"
#include "storage/pair_npz.h"
#include "storage/scene_npz.h"
#include "storage/shard.h"
#include "tests/common/scratch_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>

namespace up::storage {
namespace {

void expect_error(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no error raised";
  } catch (const std::exception& e) {
    for (const std::string& part : parts) EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

std::vector<uint8_t> good_scene_bytes(ZipCompression compression) {
  return serialize_npz(scene_to_npz(world::generate_scene(world::DatasetStyle::kNuplan, 1, 0)), compression);
}

TEST(NpzBadInput, TruncatedZipAtEveryLength) {
  for (ZipCompression c : {ZipCompression::kStored, ZipCompression::kDeflated}) {
    const auto bytes = good_scene_bytes(c);
    for (size_t keep : {size_t{0}, size_t{10}, bytes.size() / 3, bytes.size() / 2, bytes.size() - 30, bytes.size() - 1})
      expect_error([&] { scene_from_npz(parse_npz({bytes.data(), keep}, "cut.npz")); }, {"cut.npz"});
  }
}

TEST(NpzBadInput, CorruptMemberFailsItsCrc) {
  auto bytes = good_scene_bytes(ZipCompression::kStored);
  bytes[bytes.size() / 2] ^= 0xFF;
  expect_error([&] { parse_npz(bytes, "flip.npz"); }, {"flip.npz", ".npy", "CRC"});
}

NpzArchive scene_archive() { return scene_to_npz(world::generate_scene(world::DatasetStyle::kNuplan, 1, 0)); }

TEST(NpzBadInput, MissingKeyWrongShapeWrongDtypeNonFinite) {
  NpzArchive missing("m.npz");
  for (const std::string& key : scene_archive().keys())
    if (key != "lanes") missing.add(key, scene_archive().array(key));
  expect_error([&] { scene_from_npz(missing); }, {"m.npz", "missing key 'lanes'"});

  NpzArchive shape = scene_archive();
  shape.add("crosswalks", npy_from_tensor(Tensor({5, 30})));
  expect_error([&] { scene_from_npz(parse_npz(serialize_npz(shape, ZipCompression::kStored), "s.npz")); },
               {"s.npz: crosswalks", "expected shape (5, 30, 3), got (5, 30)"});

  NpzArchive dtype = scene_archive();
  NpyArray text{
      {NpyKind::kUnicode, 4}, {10, 50, 3}, std::vector<uint8_t>(10 * 50 * 3 * 4, 0)};  // right shape, dtype <U1
  dtype.add("route_lanes", text);
  expect_error([&] { scene_from_npz(dtype); }, {"route_lanes", "expected a numeric array, got dtype <U1"});

  NpzArchive nan = scene_archive();
  Tensor bad({21, 7});
  bad[15] = std::numeric_limits<float>::infinity();
  nan.add("ego_agent_past", npy_from_tensor(bad));
  expect_error([&] { scene_from_npz(parse_npz(serialize_npz(nan, ZipCompression::kDeflated), "n.npz")); },
               {"n.npz: ego_agent_past", "non-finite", "flat index 15"});

  NpzArchive pairs = pairs_to_npz(std::vector<TrajectoryPair>(3));
  pairs.add("source", npy_from_int32({1, 9, 2}, {3}));
  expect_error([&] { pairs_from_npz(pairs); }, {"source", "record 1", "unknown source code 9"});
}

TEST(NpzBadInput, WrongMagicVersionAndHeader) {
  auto npy = serialize_npy(npy_from_tensor(Tensor({2, 2})));
  auto magic = npy;
  magic[1] = 'X';
  expect_error([&] { parse_npy(magic, "a.npy"); }, {"a.npy", "wrong magic"});
  auto version = npy;
  version[6] = 9;
  expect_error([&] { parse_npy(version, "a.npy"); }, {"a.npy", "version 9"});
  auto fortran = npy;
  const std::string needle = "False";
  auto it = std::search(fortran.begin(), fortran.end(), needle.begin(), needle.end());
  std::memcpy(&*it, "True ", 5);
  expect_error([&] { parse_npy(fortran, "a.npy"); }, {"Fortran"});
  auto big_endian = npy;
  *std::find(big_endian.begin(), big_endian.end(), '<') = '>';
  expect_error([&] { parse_npy(big_endian, "a.npy"); }, {"big-endian"});
  npy.pop_back();
  expect_error([&] { parse_npy(npy, "a.npy"); }, {"a.npy", "data size mismatch"});
  expect_error([&] { parse_npz(std::vector<uint8_t>(100, 'x'), "junk.npz"); }, {"junk.npz", "not a zip"});
}

TEST(NpzBadInput, EmptyDirectoryAndMissingPath) {
  const auto dir = testing::scratch_dir();
  expect_error([&] { expand_data_files({dir.string()}, ".npz"); }, {dir.string(), "no .npz files"});
  expect_error([&] { expand_data_files({(dir / "nope").string()}, ".npz"); }, {"nope", "no such file"});
  expect_error([&] { read_npz(dir / "nope.npz"); }, {"nope.npz", "cannot open"});
}

TEST(ShardBadInput, MagicVersionSchemaTruncation) {
  const auto dir = testing::scratch_dir();
  {
    ShardWriter w(dir / "p.shard", ShardKind::kPair);
    for (int i = 0; i < 10; ++i) w.append(TrajectoryPair{});
    w.finish();
  }
  const auto good = read_file_bytes(dir / "p.shard");
  auto magic = good;
  magic[0] = 'X';
  expect_error([&] { ShardReader(magic, "m.shard"); }, {"m.shard", "wrong magic"});
  auto version = good;
  version[8] = 7;
  expect_error([&] { ShardReader(version, "v.shard"); }, {"v.shard", "version 7"});
  auto schema = good;
  schema[64 + 5] = 'X';
  expect_error([&] { ShardReader(schema, "s.shard"); }, {"s.shard", "schema mismatch"});
  const std::vector<uint8_t> cut(good.begin(), good.end() - 100);
  expect_error([&] { ShardReader(cut, "t.shard"); }, {"t.shard", "truncated"});
  TrajectoryPair nan_pair;
  nan_pair.future[7] = std::nanf("");
  ShardWriter w(dir / "n.shard", ShardKind::kPair);
  expect_error([&] { w.append(nan_pair); }, {"n.shard", "record 0", "future non-finite at flat index 7"});
}

}  // namespace
}  // namespace up::storage
