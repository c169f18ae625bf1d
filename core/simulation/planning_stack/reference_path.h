// The reference path of GameFormer-Planner's planning stack (ref/gameformer_planner_loop.md §2.9-2.10):
// the chosen route path, smoothed and sampled every 0.1 m, in the ego frame of the planning step
// (rear axle at the origin, x forward, y left). It is what the route path planner
// (route_path_planner.h) hands to the plan refinement (plan_refinement.h).
#pragma once

#include <Eigen/Core>

namespace up::sim {

// The stack's constants (GameFormer-Planner common_utils.py, Chrysler Pacifica dimensions).
inline constexpr int kStackSteps = 80;            // plan steps, 0.1 .. 8.0 s
inline constexpr double kStackDt = 0.1;           // s
inline constexpr int kPathSamples = 1200;         // 120 m at 0.1 m
inline constexpr double kPathSpacing = 0.1;       // m between samples: s = 0.1 · index
inline constexpr double kEgoFrontLength = 4.049;  // m, rear axle to front bumper
inline constexpr double kEgoWidth = 2.297;        // m

// Columns of ReferencePath::samples.
enum class PathColumn : int { kX = 0, kY = 1, kHeading = 2, kCurvature = 3, kSpeedLimit = 4, kRedLight = 5 };

struct ReferencePath {
  // (1200, 6) float32, row i at arc length 0.1·i m: x, y (m, ego frame), heading (rad, ego frame),
  // signed curvature (1/m, left positive), speed limit v_max (m/s), red-light occupancy (0 or 1).
  // Shorter paths are padded by repeating the last row (§2.10 "Padding").
  Eigen::Matrix<float, kPathSamples, 6, Eigen::RowMajor> samples;
};

}  // namespace up::sim
