#include "core/simulation/planning_stack/path_smoothing.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace up::sim {
namespace {

constexpr size_t kKnotStride = 10;
constexpr double kSampleSpacing = 0.1;  // m

}  // namespace

NaturalCubicSpline::NaturalCubicSpline(const std::vector<double>& knots, const std::vector<double>& values)
    : knots_(knots), a_(values) {
  const size_t n = knots.size();
  if (n < 2 || values.size() != n)
    throw std::invalid_argument("NaturalCubicSpline: needs >= 2 knots and one value each");
  std::vector<double> h(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) {
    h[i] = knots[i + 1] - knots[i];
    if (!(h[i] > 0.0)) throw std::invalid_argument("NaturalCubicSpline: knots must increase strictly");
  }
  // The tridiagonal system for c (half the second derivatives): rows 0 and n-1 are c = 0 (natural
  // ends); row i: h[i-1]·c[i-1] + 2(h[i-1] + h[i])·c[i] + h[i]·c[i+1] = 3Δ slope. Thomas algorithm.
  std::vector<double> diag(n, 1.0), upper(n, 0.0), rhs(n, 0.0);
  std::vector<double> lower(n, 0.0);
  for (size_t i = 1; i + 1 < n; ++i) {
    lower[i] = h[i - 1];
    diag[i] = 2.0 * (h[i - 1] + h[i]);
    upper[i] = h[i];
    rhs[i] = 3.0 * (a_[i + 1] - a_[i]) / h[i] - 3.0 * (a_[i] - a_[i - 1]) / h[i - 1];
  }
  for (size_t i = 1; i < n; ++i) {
    const double m = lower[i] / diag[i - 1];
    diag[i] -= m * upper[i - 1];
    rhs[i] -= m * rhs[i - 1];
  }
  c_.assign(n, 0.0);
  c_[n - 1] = rhs[n - 1] / diag[n - 1];
  for (size_t i = n - 1; i-- > 0;) c_[i] = (rhs[i] - upper[i] * c_[i + 1]) / diag[i];
  b_.resize(n - 1);
  d_.resize(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) {
    d_[i] = (c_[i + 1] - c_[i]) / (3.0 * h[i]);
    b_[i] = (a_[i + 1] - a_[i]) / h[i] - h[i] * (2.0 * c_[i] + c_[i + 1]) / 3.0;
  }
}

NaturalCubicSpline::Value NaturalCubicSpline::at(double t) const {
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), t);
  const size_t i = std::min(static_cast<size_t>(std::max<std::ptrdiff_t>(it - knots_.begin() - 1, 0)), b_.size() - 1);
  const double u = t - knots_[i];
  return {a_[i] + b_[i] * u + c_[i] * u * u + d_[i] * u * u * u, b_[i] + 2.0 * c_[i] * u + 3.0 * d_[i] * u * u,
          2.0 * c_[i] + 6.0 * d_[i] * u};
}

std::optional<std::vector<PathSample>> smooth_path(const std::vector<Vec2>& points, size_t max_samples) {
  std::vector<double> s, x, y;
  for (size_t i = 0; i < points.size(); i += kKnotStride) {
    const Vec2 p = points[i];
    s.push_back(s.empty() ? 0.0 : s.back() + norm(p - Vec2{x.back(), y.back()}));
    x.push_back(p.x);
    y.push_back(p.y);
  }
  if (s.size() < 2) return std::nullopt;
  for (size_t i = 1; i < s.size(); ++i)
    if (!(s[i] > s[i - 1])) return std::nullopt;
  const NaturalCubicSpline sx(s, x), sy(s, y);
  std::vector<PathSample> samples;
  for (size_t k = 0; samples.size() < max_samples; ++k) {
    const double t = kSampleSpacing * static_cast<double>(k);
    if (!(t < s.back())) break;
    const NaturalCubicSpline::Value fx = sx.at(t), fy = sy.at(t);
    const double speed2 = fx.first * fx.first + fy.first * fy.first;
    samples.push_back({fx.value, fy.value, std::atan2(fy.first, fx.first),
                       (fx.first * fy.second - fy.first * fx.second) / std::pow(speed2, 1.5)});
  }
  return samples;
}

}  // namespace up::sim
