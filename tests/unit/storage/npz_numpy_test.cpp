// .npz / .npy against numpy itself, both directions: numpy reads what we write (stored and
// deflated) and we read what numpy writes (np.savez, np.savez_compressed, format v2, every dtype).
#include "storage/atomic_file.h"
#include "storage/file_bytes.h"
#include "storage/npz.h"
#include "storage/pair_npz.h"
#include "storage/scene_npz.h"
#include "tests/common/scratch_dir.h"

#include <gtest/gtest.h>

namespace up::storage {
namespace {

// The formula npz_roundtrip.py also uses: value[i] = (i % 97) * 0.25 - 7.
float pattern_value(int64_t i) { return static_cast<float>(i % 97) * 0.25f - 7.0f; }
Tensor pattern(Shape shape) {
  Tensor t(std::move(shape));
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = pattern_value(i);
  return t;
}
void expect_pattern(const Tensor& t) {
  for (int64_t i = 0; i < t.numel(); ++i) ASSERT_EQ(t[i], pattern_value(i)) << "flat index " << i;
}

Scene pattern_scene() {
  Scene s;
  s.map_name = "cpp_town";
  s.token = "0123456789abcdef";
  for (const SceneTensorField& f : scene_tensor_fields()) s.*f.in_scene = pattern(f.sample_shape);
  return s;
}

TEST(NpzNumpy, NumpyReadsWhatWeWrite) {
  const auto dir = testing::scratch_dir();
  write_scene_npz(dir / "cpp_scene_stored.npz", pattern_scene(), ZipCompression::kStored);
  write_scene_npz(dir / "cpp_scene_deflated.npz", pattern_scene(), ZipCompression::kDeflated);
  std::vector<TrajectoryPair> pairs(4);
  const PairSource sources[] = {PairSource::kNuplan, PairSource::kWaymo, PairSource::kLyft, PairSource::kUnknown};
  for (size_t i = 0; i < pairs.size(); ++i) {
    for (size_t k = 0; k < pairs[i].history.size(); ++k)
      pairs[i].history[k] = pattern_value(static_cast<int64_t>(i * 100 + k));
    for (size_t k = 0; k < pairs[i].future.size(); ++k)
      pairs[i].future[k] = pattern_value(static_cast<int64_t>(i * 240 + k));
    pairs[i].source = sources[i];
  }
  write_pairs_npz(dir / "cpp_pairs.npz", pairs, ZipCompression::kDeflated);
  write_file_atomically(dir / "cpp_vector.npy", serialize_npy(npy_from_tensor(pattern({7}))));
  write_file_atomically(dir / "cpp_scalar.npy", serialize_npy(npy_from_tensor(pattern({}))));
  EXPECT_EQ(testing::run_reference_script("npz_roundtrip.py", "check " + dir.string()), 0);
}

TEST(NpzNumpy, WeReadWhatNumpyWrites) {
  const auto dir = testing::scratch_dir();
  ASSERT_EQ(testing::run_reference_script("npz_roundtrip.py", "write " + dir.string()), 0);

  for (const char* name : {"py_scene_stored.npz", "py_scene_deflated.npz"}) {  // float32 and float64
    SCOPED_TRACE(name);
    const Scene scene = read_scene_npz(dir / name);
    EXPECT_EQ(scene.map_name, "py_town");
    EXPECT_EQ(scene.token, "00ff00ff00ff00ff");
    for (const SceneTensorField& f : scene_tensor_fields()) expect_pattern(scene.*f.in_scene);
  }

  const NpzArchive mixed = read_npz(dir / "py_dtypes.npz");
  expect_pattern(mixed.tensor("f4", {3, 4}));
  expect_pattern(mixed.tensor("f8", {3, 4}));
  for (const char* key : {"i1", "i2", "i4", "i8", "u1", "u2", "u4", "u8", "b1"}) {
    SCOPED_TRACE(key);
    const std::vector<int64_t> values = mixed.integers(key, {3, 4});
    for (int64_t i = 0; i < 12; ++i)
      EXPECT_EQ(values[i], key[0] == 'i' ? i - 5 : key[0] == 'u' ? i * 20 : (i % 3 == 0 ? 1 : 0));
    EXPECT_EQ(mixed.tensor(key, {3, 4})[11], static_cast<float>(values[11]));
  }
  EXPECT_EQ(mixed.tensor("scalar", {})[0], 2.5f);
  EXPECT_EQ(mixed.tensor("empty", {0, 5}).numel(), 0);
  EXPECT_EQ(mixed.text("text"), "Grüße");

  const std::vector<TrajectoryPair> pairs = read_pairs_npz(dir / "py_pairs.npz");  // int64 source
  ASSERT_EQ(pairs.size(), 6u);
  EXPECT_EQ(pairs[3].source, PairSource::kLyft);
  EXPECT_EQ(pairs[2].history_at(0, 0), pattern_value(200));
  EXPECT_EQ(pairs[5].future_at(79, 2), pattern_value(5 * 240 + 239));

  const NpyArray v2 = parse_npy(read_file_bytes(dir / "py_v2.npy"), "py_v2.npy");
  expect_pattern(npy_to_tensor(v2, "py_v2.npy"));
  EXPECT_EQ(v2.shape, (Shape{2, 3}));
}

TEST(NpzNumpy, ReadBackIsBitIdenticalAndDeterministic) {
  const Scene scene = pattern_scene();
  const auto stored = serialize_npz(scene_to_npz(scene), ZipCompression::kStored);
  const auto deflated = serialize_npz(scene_to_npz(scene), ZipCompression::kDeflated);
  EXPECT_LT(deflated.size(), stored.size());
  EXPECT_EQ(serialize_npz(scene_to_npz(scene), ZipCompression::kDeflated), deflated);
  for (const auto* bytes : {&stored, &deflated}) {
    const Scene back = scene_from_npz(parse_npz(*bytes, "memory"));
    for (const SceneTensorField& f : scene_tensor_fields())
      EXPECT_EQ((back.*f.in_scene).values(), (scene.*f.in_scene).values());
  }
}

}  // namespace
}  // namespace up::storage
