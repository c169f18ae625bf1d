#include "core/simulation/savitzky_golay.h"

#include <Eigen/Dense>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace up::sim {

std::vector<double> savitzky_golay(const std::vector<double>& signal, int window, int poly_order, int derivative,
                                   double dt) {
  const int n = static_cast<int>(signal.size());
  window = std::min(window, n);
  if (n == 0) return {};
  if (poly_order >= window)
    throw std::invalid_argument("savitzky_golay: poly_order " + std::to_string(poly_order) + " needs a window > it, got " +
                                std::to_string(window) + " samples");
  std::vector<double> out(static_cast<size_t>(n));
  const int before = window / 2;
  for (int i = 0; i < n; ++i) {
    const int first = std::clamp(i - before, 0, n - window);
    // Vandermonde (window, poly_order + 1) in time relative to sample i.
    Eigen::MatrixXd vander(window, poly_order + 1);
    Eigen::VectorXd values(window);
    for (int r = 0; r < window; ++r) {
      const double t = (first + r - i) * dt;
      double power = 1.0;
      for (int c = 0; c <= poly_order; ++c, power *= t) vander(r, c) = power;
      values(r) = signal[static_cast<size_t>(first + r)];
    }
    const Eigen::VectorXd coeffs = vander.colPivHouseholderQr().solve(values);
    // d^k/dt^k of sum_c coeffs_c t^c at t = 0 is k! coeffs_k.
    double factorial = 1.0;
    for (int k = 2; k <= derivative; ++k) factorial *= k;
    out[static_cast<size_t>(i)] = derivative <= poly_order ? factorial * coeffs(derivative) : 0.0;
  }
  return out;
}

}  // namespace up::sim
