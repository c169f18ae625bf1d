// The configuration of a training run: every value the three phases, the data and the run
// directory depend on, as one plain struct, plus the table of its dotted keys.
//
// The key table (config_fields()) is the single description of the configuration: the YAML
// loader and the key=value overrides (phases/config_file.h) set fields through it, the canonical text
// (canonical_config_text) that is hashed into checkpoints is printed through it, and each phase's
// fingerprint is the canonical text of the keys that phase's result depends on. This file knows
// no YAML and opens no file.
#pragma once

#include "dist/non_finite_policy.h"

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace up::phases {

// One training phase's optimiser schedule (ref/uniplanner.md §3, §5, §7).
struct PhaseSchedule {
  int64_t epochs = 1;
  int64_t batch_size = 32;  // global batch: split evenly over the ranks
  double lr = 1e-3;         // AdamW learning rate
  double weight_decay = 0.01;
  std::vector<int64_t> lr_milestones;  // MultiStepLR epochs at which lr *= lr_gamma
  double lr_gamma = 0.5;
  double grad_clip = 0.0;  // max global gradient L2 norm; 0 = no clipping
};

struct DataConfig {
  std::string dir = "data/quickstart";  // synthetic or prepared data lives here
  bool generate_when_absent = true;     // make synthetic data when `dir` holds none
  int64_t train_scenes = 64;
  int64_t heldout_scenes = 16;
  int64_t pairs = 512;  // auxiliary trajectory pairs (GFTM, dictionary)
  int64_t heldout_pairs = 64;
};

struct ModelConfig {
  int64_t d_model = 32;        // d: GFTM, prior and main network width (paper 256)
  int64_t heads = 4;           // attention heads (paper 8)
  int64_t encoder_layers = 1;  // (paper 3)
  int64_t ffn_dim = 64;        // (paper 1024)
  double dropout = 0.0;        // (paper 0.1)
  int64_t modes = 6;           // prediction modes per agent
  int64_t decoder_levels = 0;  // interaction levels above level 0
};

struct AblationConfig {
  bool gftm = true;   // without GFTM there is no prior token and phase I is skipped
  bool s2d = true;    // without S2D the prior is never masked
  bool hftdn = true;  // without HFTDN the dictionary and phase III are skipped
};

struct S2dConfig {
  double threshold = 0.7;  // ε of m = [p > ε]
};

struct DictionaryConfig {
  int64_t clusters = 2;                                          // k-means clusters per bin
  std::vector<double> bin_resolution{2.0, 1.0, 0.02, 0.1, 0.1};  // r over [ā, v̄, κ̄, ω̄, ᾱ]
};

struct RetrievalConfig {
  int64_t top_k = 9;
  int64_t groups = 3;
  double alpha = 0.3;
};

struct CheckpointConfig {
  int64_t every_steps = 50;  // write a checkpoint every N optimiser steps (0 = only at phase ends)
  int64_t keep_last = 3;     // step checkpoints kept, besides each phase's final one
};

// How the phases train data-parallel (dist/data_parallel.h). In no phase fingerprint: with 2
// ranks none of these changes a result, only how fast it comes and how a fault ends the job.
struct DistributedConfig {
  int64_t bucket_bytes = int64_t{1} << 20;  // gradient all-reduce bucket size
  bool overlap = true;                      // start buckets during backward (false: all at the end)
  dist::NonFinitePolicy non_finite = dist::NonFinitePolicy::kSkipStep;  // a non-finite loss/gradient: skip | stop
  double step_timeout_seconds = 1800.0;  // watchdog: MPI_Abort when a step takes longer (0 = off)
  int64_t checksum_every_steps = 100;    // cross-rank parameter checksum period (0 = phase ends only)
};

struct LoggingConfig {
  int64_t progress_every_steps = 10;  // rank 0 progress line period
  std::string level = "info";         // spdlog level name
};

struct RunConfig {
  std::string run_dir = "runs/quickstart";
  uint64_t seed = 7;
  DataConfig data;
  ModelConfig model;
  AblationConfig ablation;
  S2dConfig s2d;
  DictionaryConfig dictionary;
  RetrievalConfig retrieval;
  PhaseSchedule gftm{.epochs = 2,
                     .batch_size = 64,
                     .lr = 2e-3,
                     .weight_decay = 0.01,
                     .lr_milestones = {},
                     .lr_gamma = 0.5,
                     .grad_clip = 0.0};
  PhaseSchedule main{.epochs = 2,
                     .batch_size = 16,
                     .lr = 2e-4,
                     .weight_decay = 0.01,
                     .lr_milestones = {},
                     .lr_gamma = 0.5,
                     .grad_clip = 5.0};
  PhaseSchedule hftdn{.epochs = 2,
                      .batch_size = 16,
                      .lr = 1e-4,
                      .weight_decay = 0.01,
                      .lr_milestones = {},
                      .lr_gamma = 0.5,
                      .grad_clip = 5.0};
  CheckpointConfig checkpoint;
  DistributedConfig dist;
  LoggingConfig logging;
};

// One dotted key of the configuration. parse() receives the value as text (a YAML scalar, or
// "[a, b]" for a list) and throws std::invalid_argument saying what was expected.
struct ConfigField {
  std::string key;          // "gftm.lr"
  std::string description;  // one line, shown by `uniplanner train --list-keys`
  std::function<void(RunConfig&, std::string_view text)> parse;
  std::function<std::string(const RunConfig&)> format;
  bool is_list = false;
};

const std::vector<ConfigField>& config_fields();
const ConfigField* find_config_field(std::string_view key);  // nullptr when unknown

// Sets `key` from `text`. Throws std::invalid_argument "<where>: unknown key 'x'" (with the
// closest known key) or "<where>: key 'x': <what was wrong>".
void set_config_value(RunConfig& config, std::string_view key, std::string_view text, std::string_view where);

// Cross-field checks (e.g. modes >= 1, milestones increasing); throws naming the key.
void validate_config(const RunConfig& config);

// Applies one "key=value" assignment: the one parser of a command-line override or a line of the
// canonical text. Throws std::invalid_argument "<where> '<assignment>': expected key=value" or
// "<where> '<assignment>': key 'x': <what was wrong>" (unknown keys get the closest known key).
void apply_override(RunConfig& config, std::string_view assignment, std::string_view where = "override");

// The configuration stored as canonical text (a checkpoint's config_text): every "key=value" line
// is applied to the defaults; errors name `where` and the line's number and text.
RunConfig run_config_from_canonical_text(std::string_view text, std::string_view where);

// "key=value\n" for every key in table order: the text that is hashed and stored in checkpoints.
std::string canonical_config_text(const RunConfig& config);
// The same lines restricted to keys under one of `prefixes` ("gftm" matches "gftm.lr").
std::string canonical_config_text(const RunConfig& config, const std::vector<std::string>& prefixes);

}  // namespace up::phases
