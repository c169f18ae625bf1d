// The dictionary file (storage/dictionary_file): exact round trip, deterministic bytes, and clear
// errors for truncated, corrupted, foreign and other-version files.
#include "core/dictionary/synthetic_pairs.h"
#include "storage/dictionary_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace up {
namespace {

TrajectoryDictionary small_dictionary() {
  const SyntheticPairConfig config{600, 31};
  std::vector<TrajectoryPair> pairs;
  for (int64_t i = 0; i < config.total_pairs; ++i) pairs.push_back(generate_synthetic_pair(config, i));
  DictionaryBuildConfig build;
  build.seed = 12345;
  build.kmeans.max_iterations = 50;
  return build_trajectory_dictionary(pairs, build);
}

void expect_error(const std::vector<uint8_t>& bytes, const std::string& message) {
  try {
    decode_dictionary_file(bytes, "dict.bin");
    FAIL() << "accepted a bad file; expected: " << message;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("dict.bin"), std::string::npos) << e.what();
  }
}

TEST(DictionaryFile, RoundTripIsExactAndBytesAreDeterministic) {
  const TrajectoryDictionary d = small_dictionary();
  const std::vector<uint8_t> bytes = encode_dictionary_file(d);
  EXPECT_EQ(bytes, encode_dictionary_file(small_dictionary()));
  const TrajectoryDictionary back = decode_dictionary_file(bytes, "memory");
  EXPECT_EQ(back.histories.values(), d.histories.values());
  EXPECT_EQ(back.futures.values(), d.futures.values());
  EXPECT_EQ(back.features.values(), d.features.values());
  EXPECT_EQ(back.histories.shape(), d.histories.shape());
  EXPECT_EQ(back.bin_keys, d.bin_keys);
  EXPECT_EQ(back.pair_indices, d.pair_indices);
  EXPECT_EQ(back.sources, d.sources);
  EXPECT_EQ(back.feature_mean, d.feature_mean);
  EXPECT_EQ(back.feature_std, d.feature_std);
  EXPECT_EQ(back.input_pairs, d.input_pairs);
  EXPECT_EQ(back.bins, d.bins);
  EXPECT_EQ(back.config.seed, 12345u);
  EXPECT_EQ(back.config.kmeans.max_iterations, 50);
  EXPECT_EQ(back.config.resolution, d.config.resolution);
  EXPECT_EQ(encode_dictionary_file(back), bytes);
}

TEST(DictionaryFile, WritesAtomicallyAndReadsBack) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("dict_" + std::to_string(::getpid()) + ".bin");
  const TrajectoryDictionary d = small_dictionary();
  write_dictionary_file(path.string(), d);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  EXPECT_EQ(read_dictionary_file(path.string()).pair_indices, d.pair_indices);
  std::filesystem::remove(path);
  EXPECT_THROW(read_dictionary_file(path.string()), std::runtime_error);
}

TEST(DictionaryFile, BadFilesGiveClearErrors) {
  const std::vector<uint8_t> good = encode_dictionary_file(small_dictionary());
  expect_error(std::vector<uint8_t>(good.begin(), good.begin() + 30), "shorter than the 52-byte header");
  expect_error(std::vector<uint8_t>(good.begin(), good.end() - 100), "truncated or padded");
  std::vector<uint8_t> other_version = good;
  other_version[8] = 2;
  expect_error(other_version, "dictionary format version 2, this build reads version 1");
  std::vector<uint8_t> foreign = good;
  foreign[0] = 'X';
  expect_error(foreign, "bad magic");
  std::vector<uint8_t> corrupted = good;
  corrupted[good.size() / 2] ^= 0x40;
  expect_error(corrupted, "checksum mismatch");
}

}  // namespace
}  // namespace up
