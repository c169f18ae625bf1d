#include "core/simulation/metrics/savitzky_golay.h"

#include <Eigen/Dense>

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

namespace up::sim {

std::vector<double> savitzky_golay(const std::vector<double>& signal, int window, int poly_order, int derivative,
                                   double dt) {
  const int n = static_cast<int>(signal.size());
  window = std::min(window, n);
  if (n == 0) return {};
  if (poly_order >= window)
    throw std::invalid_argument("savitzky_golay: poly_order " + std::to_string(poly_order) +
                                " needs a window > it, got " + std::to_string(window) + " samples");
  std::vector<double> out(static_cast<size_t>(n));
  const int before = window / 2;
  // The filter weights depend only on where sample i sits in its window: at most `window` sets.
  std::map<int, Eigen::RowVectorXd> weights_by_offset;
  double factorial = 1.0;
  for (int k = 2; k <= derivative; ++k) factorial *= k;
  for (int i = 0; i < n; ++i) {
    const int first = std::clamp(i - before, 0, n - window);
    auto [it, inserted] = weights_by_offset.try_emplace(first - i);
    if (inserted) {
      // Vandermonde (window, poly_order + 1) in time relative to sample i; the weights are row
      // `derivative` of its pseudo-inverse times k!, since d^k/dt^k sum_c coeffs_c t^c at 0 = k! coeffs_k.
      Eigen::MatrixXd vander(window, poly_order + 1);
      for (int r = 0; r < window; ++r) {
        const double t = (first + r - i) * dt;
        double power = 1.0;
        for (int c = 0; c <= poly_order; ++c, power *= t) vander(r, c) = power;
      }
      const Eigen::MatrixXd pseudo_inverse =
          vander.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(window, window));  // (poly_order + 1, window)
      it->second = derivative <= poly_order ? Eigen::RowVectorXd(factorial * pseudo_inverse.row(derivative))
                                            : Eigen::RowVectorXd::Zero(window);
    }
    double value = 0.0;
    for (int r = 0; r < window; ++r) value += it->second(r) * signal[static_cast<size_t>(first + r)];
    out[static_cast<size_t>(i)] = value;
  }
  return out;
}

}  // namespace up::sim
