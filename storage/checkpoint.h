// Training checkpoints: the whole state a phase needs to resume bit-exactly, in one file.
//
// File layout (all integers little-endian):
//   bytes  0..7   magic "UPLNCKPT"
//          8..11  uint32 format version (kCheckpointFormatVersion)
//         12..15  uint32 reserved, 0
//         16..23  uint64 payload size in bytes (= file size - 56)
//         24..55  SHA-256 of the payload
//         56..    payload: a Cereal portable-binary archive of CheckpointState
// The header is storage/framed_file.h's, with its reserved word. Reading checks, in order: that
// the path is a regular file, the size of the header, magic, version, reserved word, payload size
// against the file's size, the SHA-256, then decodes the payload with every length bounded by the
// bytes that remain before anything is allocated; any failure is a CheckpointError naming the
// file and what was wrong. Writing is atomic (storage/atomic_file.h).
#pragma once

#include "storage/framed_file.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace up::storage {

inline constexpr uint32_t kCheckpointFormatVersion = 1;
inline constexpr uint64_t kCheckpointHeaderBytes = 56;
inline constexpr uint64_t kMaxCheckpointPayloadBytes = uint64_t{64} << 30;  // 64 GiB

// A checkpoint that cannot be read (missing, truncated, corrupt, incompatible).
class CheckpointError : public FileFormatError {
 public:
  using FileFormatError::FileFormatError;
};

// A named float32 tensor with its frozen flag (parameters) or just a name (optimiser moments).
struct CheckpointTensor {
  std::string name;            // state_dict name, e.g. "gftm.lstm.weight_ih_l0"
  std::vector<int64_t> shape;  // PyTorch shape
  bool frozen = false;
  std::vector<float> values;  // (numel) row-major
};

struct RngStateRecord {
  std::string name;                 // what the stream is for, e.g. "sampler"
  std::array<uint64_t, 2> state{};  // Rng::state()
};

struct NamedValue {
  std::string name;  // "final_loss", "ade", ...
  double value = 0.0;
};

struct CheckpointState {
  std::string config_text;        // the canonical configuration of the run (phases/run_config.h)
  std::string config_sha256;      // SHA-256 of config_text
  std::string phase;              // "gftm", "main" or "hftdn"
  std::string phase_fingerprint;  // SHA-256 of the configuration the phase's result depends on
  bool phase_complete = false;    // true for a phase's final checkpoint
  int64_t epoch = 0;              // completed epochs of the phase
  int64_t step = 0;               // optimiser steps taken in the phase
  int64_t sampler_epoch = 0;      // the sampler's epoch (its permutation seed)
  int64_t sampler_position = 0;   // batches of that epoch already consumed
  int32_t world_size = 1;
  std::vector<RngStateRecord> rng_states;
  std::vector<CheckpointTensor> parameters;         // every parameter of the model, frozen flag included
  int64_t optimizer_step = 0;                       // AdamW's bias-correction step t
  std::vector<CheckpointTensor> optimizer_tensors;  // AdamW moments: "exp_avg", "exp_avg_sq" (numel)
  int64_t lr_schedule_epoch = 0;                    // MultiStepLR last_epoch
  double learning_rate = 0.0;                       // the current lr
  std::vector<NamedValue> metrics;                  // the phase's latest loss and open-loop metrics
};

// Serialises with the header above and writes atomically. Throws std::system_error on I/O errors.
void write_checkpoint(const std::string& path, const CheckpointState& state);
// Throws CheckpointError "<path>: <what is wrong>" for a missing, truncated, corrupt or
// incompatible file.
CheckpointState read_checkpoint(const std::string& path);

// SHA-256 over every parameter's name, shape, frozen flag and values, in order: equal for two
// checkpoints exactly when their parameters are bit-identical.
std::string parameters_sha256(const std::vector<CheckpointTensor>& parameters);

}  // namespace up::storage
