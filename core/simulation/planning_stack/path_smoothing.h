// The chosen lattice path smoothed as GameFormer-Planner's post_process does (ref/gameformer_planner_loop.md
// §2.9): every 10th point (about 2.5 m apart) fitted with natural cubic splines x(s), y(s) over the
// chord length s, then sampled every 0.1 m with heading and signed curvature. Global frame.
#pragma once

#include "core/simulation/geometry.h"

#include <optional>
#include <vector>

namespace up::sim {

struct PathSample {
  double x = 0.0, y = 0.0;
  double heading = 0.0;    // rad, atan2(y', x')
  double curvature = 0.0;  // 1/m, left positive
};

// One coordinate as a natural cubic spline through (knots[i], values[i]): second derivative 0 at
// both ends. Knots strictly increasing, at least 2.
class NaturalCubicSpline {
 public:
  NaturalCubicSpline(const std::vector<double>& knots, const std::vector<double>& values);
  struct Value {
    double value = 0.0, first = 0.0, second = 0.0;  // f, f', f''
  };
  Value at(double t) const;  // t in [knots.front(), knots.back()); the last piece extends past it

 private:
  std::vector<double> knots_, a_, b_, c_, d_;  // f = a + b·u + c·u² + d·u³ on piece i, u = t - knots[i]
};

// Every 10th point (Q: the points after the last multiple of 10 are dropped), splined and sampled
// at s = 0, 0.1, ... < s_end, at most `max_samples`. nullopt when fewer than 2 points remain or two
// of them coincide (the reference raises; the planner falls back).
std::optional<std::vector<PathSample>> smooth_path(const std::vector<Vec2>& points, size_t max_samples);

}  // namespace up::sim
