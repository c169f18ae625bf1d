// The dictionary file (storage/dictionary_file): exact round trip, deterministic bytes, and clear
// errors for truncated, corrupted, foreign and other-version files.
#include "storage/dictionary_file.h"

#include "core/world/unicycle_pairs.h"
#include "tests/common/dictionary_expectations.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace up::storage {
namespace {

TrajectoryDictionary small_dictionary() {
  DictionaryBuildConfig build;
  build.seed = 12345;
  build.kmeans.max_iterations = 50;
  return build_trajectory_dictionary(generate_synthetic_pairs({600, 31}), build);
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
  expect_same_dictionary(back, d);
  EXPECT_EQ(back.config.seed, 12345u);
  EXPECT_EQ(back.config.kmeans.max_iterations, 50);
  EXPECT_EQ(encode_dictionary_file(back), bytes);
}

TEST(DictionaryFile, WritesAtomicallyAndReadsBack) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("dict_" + std::to_string(::getpid()) + ".bin");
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
}  // namespace up::storage
