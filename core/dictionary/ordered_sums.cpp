// No FMA contraction in this file (GCC contracts a*b + c by default in gnu++ mode): the products
// and the sums must round separately, as in the Eigen expressions this file reproduces.
#pragma GCC optimize("fp-contract=off")

#include "core/dictionary/ordered_sums.h"

#include <algorithm>

namespace up {
namespace {

constexpr int kLanes = 8;  // rows summed side by side

// (x − c)², with c = 0 when there is no centre (x − 0 = x exactly).
template <bool kCentred>
double square_term(float x, const double* c, int64_t j) {
  const double t = kCentred ? static_cast<double>(x) - c[j] : static_cast<double>(x);
  return t * t;
}

// out[i] = Σ_j (rows[i][j] − c[j])²: 8 rows at a time, the rest one by one; every sum starts
// from its first term and adds the others in j order.
template <bool kCentred>
void squared_distances(const float* rows, int64_t n, int64_t d, const double* c, double* out) {
  int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    const float* x = rows + i * d;
    double sum[kLanes];
    for (int r = 0; r < kLanes; ++r) sum[r] = square_term<kCentred>(x[r * d], c, 0);
    for (int64_t j = 1; j < d; ++j)
      for (int r = 0; r < kLanes; ++r) sum[r] += square_term<kCentred>(x[r * d + j], c, j);
    std::copy_n(sum, kLanes, out + i);
  }
  for (; i < n; ++i) {
    const float* x = rows + i * d;
    double sum = square_term<kCentred>(x[0], c, 0);
    for (int64_t j = 1; j < d; ++j) sum += square_term<kCentred>(x[j], c, j);
    out[i] = sum;
  }
}

}  // namespace

void ordered_squared_distances(const float* rows, int64_t n, int64_t d, const double* c, double* out) {
  squared_distances<true>(rows, n, d, c, out);
}

void ordered_squared_norms(const float* rows, int64_t n, int64_t d, double* out) {
  squared_distances<false>(rows, n, d, nullptr, out);
}

void ordered_column_sums(const float* rows, int64_t n, int64_t d, double* out) {
  for (int64_t j = 0; j < d; ++j) out[j] = rows[j];
  for (int64_t i = 1; i < n; ++i)
    for (int64_t j = 0; j < d; ++j) out[j] += static_cast<double>(rows[i * d + j]);
}

}  // namespace up
