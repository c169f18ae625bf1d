// The framed-file header (storage/framed_file.h) shared by checkpoints and dictionary files: the
// files written before it existed (fixtures/old_format.*, written by main 9c30786's own code)
// still read, and re-writing what they hold gives the same bytes, so the on-disk formats did not
// change; every format error is a FileFormatError naming the file.
#include "storage/framed_file.h"

#include "storage/atomic_file.h"
#include "storage/checkpoint.h"
#include "storage/dictionary_file.h"
#include "storage/file_bytes.h"
#include "storage/sha256.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace up::storage {
namespace {

namespace fs = std::filesystem;

const fs::path kFixtures = fs::path(UNIPLANNER_SOURCE_DIR) / "tests/unit/storage/fixtures";

// The state tests/unit/storage/fixtures/old_format.ckpt was written from.
CheckpointState fixture_state() {
  CheckpointState s;
  s.config_text = "seed=7\nmain.lr=0.0002\n";
  s.config_sha256 = sha256_hex(s.config_text);
  s.phase = "main";
  s.phase_fingerprint = sha256_hex("main fingerprint");
  s.phase_complete = true;
  s.epoch = 3;
  s.step = 123;
  s.sampler_epoch = 3;
  s.sampler_position = 7;
  s.world_size = 2;
  s.rng_states = {{"init", {1, 2}}, {"sampler", {0xfeedfacecafebeefULL, 99}}};
  for (int p = 0; p < 2; ++p) {
    CheckpointTensor t{"encoder.layer" + std::to_string(p) + ".weight", {2, 3}, p == 0, {}};
    for (int i = 0; i < 6; ++i) t.values.push_back(0.5f * static_cast<float>(i) - static_cast<float>(p));
    s.parameters.push_back(t);
  }
  s.optimizer_step = 123;
  s.optimizer_tensors = {{"exp_avg", {12}, false, std::vector<float>(12, 0.25f)}};
  s.lr_schedule_epoch = 3;
  s.learning_rate = 1e-4;
  s.metrics = {{"loss", 0.5}, {"ade", 1.25}};
  return s;
}

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("uniplanner_framed_" + std::to_string(::getpid()) + "_" + name)).string();
}

TEST(FramedFile, AnOldCheckpointReadsAndRewritesToTheSameBytes) {
  const fs::path old = kFixtures / "old_format.ckpt";
  const CheckpointState read = read_checkpoint(old.string());
  const CheckpointState expected = fixture_state();
  EXPECT_EQ(read.config_text, expected.config_text);
  EXPECT_EQ(read.phase_fingerprint, expected.phase_fingerprint);
  EXPECT_EQ(read.sampler_position, 7);
  EXPECT_EQ(read.rng_states[1].state[0], 0xfeedfacecafebeefULL);
  EXPECT_EQ(parameters_sha256(read.parameters), parameters_sha256(expected.parameters));
  EXPECT_EQ(read.metrics[1].value, 1.25);
  const std::string rewritten = temp_path("rewritten.ckpt");
  write_checkpoint(rewritten, expected);
  EXPECT_EQ(read_file_bytes(rewritten), read_file_bytes(old)) << "the checkpoint format changed";
  fs::remove(rewritten);
}

TEST(FramedFile, AnOldDictionaryFileReadsAndRewritesToTheSameBytes) {
  const fs::path old = kFixtures / "old_format.updict";
  const TrajectoryDictionary dictionary = read_dictionary_file(old.string());
  EXPECT_GT(dictionary.size(), 0);
  EXPECT_EQ(dictionary.config.seed, 12345u);
  EXPECT_EQ(dictionary.config.kmeans.max_iterations, 50);
  EXPECT_EQ(encode_dictionary_file(dictionary), read_file_bytes(old)) << "the dictionary format changed";
}

TEST(FramedFile, HeadersKeepTheirSizesAndFieldOrder) {
  const FrameFormat with_reserved{.magic = "ABCDEFGH", .version = 3, .reserved_word = true, .kind = "test file"};
  const FrameFormat without{.magic = "ABCDEFGH", .version = 3, .reserved_word = false, .kind = "test file"};
  EXPECT_EQ(with_reserved.header_bytes(), 56u);
  EXPECT_EQ(without.header_bytes(), 52u);
  const std::string bytes = encode_framed(with_reserved, "payload");
  ASSERT_EQ(bytes.size(), 56u + 7);
  EXPECT_EQ(bytes.substr(0, 8), "ABCDEFGH");
  EXPECT_EQ(bytes.substr(8, 8), std::string("\x03\0\0\0\0\0\0\0", 8));   // version, reserved word
  EXPECT_EQ(bytes.substr(16, 8), std::string("\x07\0\0\0\0\0\0\0", 8));  // payload size
  const auto digest = sha256_digest("payload");
  EXPECT_EQ(bytes.substr(24, 32), std::string(reinterpret_cast<const char*>(digest.data()), 32));
  EXPECT_EQ(decode_framed(bytes, with_reserved, "t"), "payload");
  EXPECT_EQ(decode_framed(encode_framed(without, ""), without, "t"), "");
}

void expect_format_error(const std::string& bytes, const FrameFormat& format, const std::string& message) {
  try {
    decode_framed(bytes, format, "f.bin");
    FAIL() << "accepted; expected " << message;
  } catch (const FileFormatError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("f.bin: ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(FramedFile, EveryDamageIsAFileFormatErrorNamingTheFile) {
  const FrameFormat format{
      .magic = "ABCDEFGH", .version = 1, .reserved_word = true, .kind = "test file", .max_payload_bytes = 100};
  const std::string good = encode_framed(format, "payload bytes");
  expect_format_error(good.substr(0, 20), format, "shorter than the 56-byte header");
  expect_format_error("X" + good.substr(1), format, "not a uniplanner test file (bad magic)");
  std::string version = good;
  version[8] = 2;
  expect_format_error(version, format, "test file format version 2, this build reads version 1");
  std::string reserved = good;
  reserved[12] = 1;
  expect_format_error(reserved, format, "reserved word is not 0");
  expect_format_error(good + "x", format, "truncated or padded");
  expect_format_error(good.substr(0, good.size() - 1), format, "truncated or padded");
  std::string flipped = good;
  flipped.back() ^= 1;
  expect_format_error(flipped, format, "checksum mismatch");
  expect_format_error(encode_framed(format, std::string(101, 'p')), format, "more than the 100 a test file may hold");
}

TEST(FramedFile, CheckpointAndDictionaryErrorsShareOneType) {
  const std::string path = temp_path("foreign.bin");
  write_file_atomically(path, std::string(100, 'z'));
  EXPECT_THROW(read_checkpoint(path), FileFormatError);
  EXPECT_THROW(read_checkpoint(path), CheckpointError);
  EXPECT_THROW(read_dictionary_file(path), FileFormatError);
  fs::remove(path);
}

}  // namespace
}  // namespace up::storage
