// Every size and switch of the UniPlanner network (ref/uniplanner.md §3-8, ref/gameformer.md §2), with the
// paper's numbers as the "paper" preset and a tiny preset for tests. The PyTorch reference
// (tests/reference/uniplanner_reference.py, PAPER / TINY) carries the same two presets.
//
// Derived widths follow GameFormer: point-net d/4 -> d/2 -> d, GMM hidden 2d, score hidden d/4,
// future-encoder hidden d/4, planner MLP 2d -> d, GFTM head d -> 2d.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace up::model {

struct UniPlannerConfig {
  int64_t d = 256;  // hidden size
  int64_t heads = 8;
  int64_t ffn = 1024;
  int64_t encoder_layers = 3;
  int64_t decoder_levels = 0;        // interaction levels on top of level 0 (paper: 0)
  int64_t neighbors = 20;            // encoded neighbours
  int64_t predicted_neighbors = 10;  // decoded and supervised neighbours
  int64_t modes = 6;
  int64_t history = 21;  // past frames incl. t0; GFTM sees the last history-1
  int64_t future = 80;
  int64_t lanes = 40;
  int64_t lane_points = 50;
  int64_t crosswalks = 5;
  int64_t crosswalk_points = 30;
  int64_t route_lanes = 10;
  int64_t route_points = 50;
  int64_t segment = 10;    // points max-pooled into one map token
  int64_t candidates = 9;  // HFTDN's retrieved futures K
  int64_t groups = 3;      // HFTDN's groups n (K / n futures each)
  float dropout = 0.1f;
  float s2d_threshold = 0.7f;  // ε
  bool use_gftm = true;        // ablation switches (paper Tables 4-5)
  bool use_s2d = true;
  bool use_hftdn = true;

  int64_t agents() const { return neighbors + 1; }                    // A, encoded actors
  int64_t decoded_agents() const { return predicted_neighbors + 1; }  // N
  // 21 actors + 200 lane + 15 crosswalk (+ 1 prior) tokens in the paper config.
  int64_t encoder_tokens() const;

  // Throws std::invalid_argument naming the first inconsistent field.
  void validate() const;
};

UniPlannerConfig paper_config();
UniPlannerConfig tiny_config();  // tests: d 8, 2 heads, 2 encoder layers, 1 interaction level
// "paper" or "tiny"; throws naming the unknown preset.
UniPlannerConfig config_preset(std::string_view name);

}  // namespace up::model
