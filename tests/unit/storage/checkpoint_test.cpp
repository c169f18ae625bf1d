// Checkpoint files (storage/checkpoint.h): exact round trip of every field, and corruption that
// is always detected: random truncations, random bit flips anywhere in the file, and lengths
// inside a validly hashed payload that point past its end.
#include "storage/checkpoint.h"

#include "core/tensor/random.h"
#include "storage/sha256.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace up::storage {
namespace {

CheckpointState sample_state() {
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
  Rng rng(5);
  for (int p = 0; p < 3; ++p) {
    CheckpointTensor t{"encoder.layer" + std::to_string(p) + ".weight", {4, 3}, p == 0, {}};
    for (int i = 0; i < 12; ++i) t.values.push_back(rng.normal());
    s.parameters.push_back(t);
  }
  s.optimizer_step = 123;
  s.optimizer_tensors = {{"exp_avg", {36}, false, std::vector<float>(36, 0.25f)},
                         {"exp_avg_sq", {36}, false, std::vector<float>(36, 1e-6f)}};
  s.lr_schedule_epoch = 3;
  s.learning_rate = 1e-4;
  s.metrics = {{"loss", 0.5}, {"ade", 1.25}};
  return s;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("uniplanner_checkpoint_test_" + name)).string();
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// The bytes of sample_state() written as a checkpoint file `name`.
std::string saved_sample_bytes(const std::string& name) {
  const std::string path = temp_path(name);
  write_checkpoint(path, sample_state());
  return read_bytes(path);
}

// True when reading `path` throws a CheckpointError that names the file (and nothing else escapes).
bool detected(const std::string& path) {
  try {
    read_checkpoint(path);
  } catch (const CheckpointError& e) {
    return std::string(e.what()).starts_with(path + ": ");
  }
  return false;
}

TEST(Checkpoint, RoundTripKeepsEveryFieldExactly) {
  const std::string path = temp_path("roundtrip.ckpt");
  const CheckpointState s = sample_state();
  write_checkpoint(path, s);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const CheckpointState r = read_checkpoint(path);
  EXPECT_EQ(r.config_text, s.config_text);
  EXPECT_EQ(r.config_sha256, s.config_sha256);
  EXPECT_EQ(r.phase, s.phase);
  EXPECT_EQ(r.phase_fingerprint, s.phase_fingerprint);
  EXPECT_EQ(r.phase_complete, s.phase_complete);
  EXPECT_EQ(r.epoch, s.epoch);
  EXPECT_EQ(r.step, s.step);
  EXPECT_EQ(r.sampler_epoch, s.sampler_epoch);
  EXPECT_EQ(r.sampler_position, s.sampler_position);
  EXPECT_EQ(r.world_size, s.world_size);
  ASSERT_EQ(r.rng_states.size(), 2u);
  EXPECT_EQ(r.rng_states[1].name, "sampler");
  EXPECT_EQ(r.rng_states[1].state, s.rng_states[1].state);
  ASSERT_EQ(r.parameters.size(), 3u);
  for (size_t p = 0; p < 3; ++p) {
    EXPECT_EQ(r.parameters[p].name, s.parameters[p].name);
    EXPECT_EQ(r.parameters[p].shape, s.parameters[p].shape);
    EXPECT_EQ(r.parameters[p].frozen, s.parameters[p].frozen);
    EXPECT_EQ(r.parameters[p].values, s.parameters[p].values);  // bit-exact floats
  }
  EXPECT_EQ(parameters_sha256(r.parameters), parameters_sha256(s.parameters));
  EXPECT_EQ(r.optimizer_step, s.optimizer_step);
  EXPECT_EQ(r.optimizer_tensors[1].values, s.optimizer_tensors[1].values);
  EXPECT_EQ(r.lr_schedule_epoch, s.lr_schedule_epoch);
  EXPECT_EQ(r.learning_rate, s.learning_rate);
  ASSERT_EQ(r.metrics.size(), 2u);
  EXPECT_EQ(r.metrics[1].name, "ade");
  EXPECT_EQ(r.metrics[1].value, 1.25);
}

TEST(Checkpoint, ParameterHashSeesOneBitAndTheFrozenFlag) {
  CheckpointState s = sample_state();
  const std::string before = parameters_sha256(s.parameters);
  s.parameters[2].values[5] = std::nextafter(s.parameters[2].values[5], 10.0f);
  EXPECT_NE(parameters_sha256(s.parameters), before);
  s = sample_state();
  s.parameters[1].frozen = true;
  EXPECT_NE(parameters_sha256(s.parameters), before);
}

TEST(Checkpoint, EveryRandomTruncationIsDetected) {
  const std::string bytes = saved_sample_bytes("truncate.ckpt");
  Rng rng(11);
  const std::string damaged = temp_path("truncated.ckpt");
  for (int trial = 0; trial < 300; ++trial) {  // every length below 60, then random ones
    const size_t keep = trial < 60 ? static_cast<size_t>(trial) : rng.below(bytes.size());
    write_bytes(damaged, bytes.substr(0, keep));
    ASSERT_TRUE(detected(damaged)) << "truncation to " << keep << " of " << bytes.size() << " bytes";
  }
  write_bytes(damaged, bytes + "x");
  EXPECT_TRUE(detected(damaged)) << "an appended byte";
}

TEST(Checkpoint, EveryRandomBitFlipIsDetected) {
  const std::string bytes = saved_sample_bytes("flip.ckpt");
  Rng rng(13);
  const std::string damaged = temp_path("flipped.ckpt");
  for (int trial = 0; trial < 500; ++trial) {
    std::string copy = bytes;
    // the first 56*8 trials sweep every header bit, the rest land anywhere
    const size_t bit = trial < 448 ? static_cast<size_t>(trial) : rng.below(bytes.size() * 8);
    copy[bit / 8] = static_cast<char>(copy[bit / 8] ^ (1 << (bit % 8)));
    write_bytes(damaged, copy);
    ASSERT_TRUE(detected(damaged)) << "flip of bit " << bit;
  }
}

// A payload whose hash is valid but whose lengths lie must fail cleanly, never allocate them.
TEST(Checkpoint, LyingLengthsInsideAValidHashAreBounded) {
  const std::string path = temp_path("lying.ckpt");
  write_checkpoint(path, sample_state());
  std::string bytes = read_bytes(path);
  std::string payload = bytes.substr(kCheckpointHeaderBytes);
  for (int i = 0; i < 8; ++i) payload[static_cast<size_t>(i)] = static_cast<char>(0xff);  // config_text length
  const std::string digest = sha256_hex(payload);
  for (size_t i = 0; i < 32; ++i) bytes[24 + i] = static_cast<char>(std::stoi(digest.substr(2 * i, 2), nullptr, 16));
  write_bytes(path, bytes.substr(0, kCheckpointHeaderBytes) + payload);
  try {
    read_checkpoint(path);
    FAIL() << "a lying length was accepted";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("field 'config_text' claims"), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, MissingAndForeignFilesAreClearErrors) {
  EXPECT_TRUE(detected(temp_path("does_not_exist.ckpt")));
  const std::string path = temp_path("foreign.ckpt");
  write_bytes(path, std::string(100, 'z'));
  try {
    read_checkpoint(path);
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("not a uniplanner checkpoint"), std::string::npos);
  }
}

}  // namespace
}  // namespace up::storage
