// No FMA contraction in this file (GCC contracts a*b + c by default in gnu++ mode): the products
// and the sums must round separately, as in the Eigen expressions this file reproduces.
#pragma GCC optimize("fp-contract=off")

#include "core/dictionary/ordered_sums.h"

#include <algorithm>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace up {
namespace {

constexpr int kLanes = 8;  // rows summed side by side

// (x − c)², with c = 0 when there is no centre (x − 0 = x exactly).
template <bool kCentred>
double square_term(float x, const double* c, int64_t j) {
  const double t = kCentred ? static_cast<double>(x) - c[j] : static_cast<double>(x);
  return t * t;
}

template <bool kCentred>
void squared_distances(const float* rows, int64_t n, int64_t d, const double* c, double* out);

#if defined(__AVX512F__)
// Columns j0 .. j0+7 of 8 rows (row stride d): column[j] = (rows[0][j0+j], ..., rows[7][j0+j]) as
// doubles: 8 loads and an 8x8 transpose instead of 64 single loads.
[[gnu::always_inline]] inline void load_columns(const float* x, int64_t d, int64_t j0, __m512d column[8]) {
  __m256 r[8], t[8];
  for (int i = 0; i < 8; ++i) r[i] = _mm256_loadu_ps(x + i * d + j0);
  for (int i = 0; i < 8; i += 2)
    t[i] = _mm256_unpacklo_ps(r[i], r[i + 1]), t[i + 1] = _mm256_unpackhi_ps(r[i], r[i + 1]);
  for (int i = 0; i < 8; i += 4) {
    r[i] = _mm256_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(1, 0, 1, 0));
    r[i + 1] = _mm256_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(3, 2, 3, 2));
    r[i + 2] = _mm256_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(1, 0, 1, 0));
    r[i + 3] = _mm256_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(3, 2, 3, 2));
  }
  for (int i = 0; i < 4; ++i) {
    column[i] = _mm512_maskz_cvtps_pd(0xff, _mm256_permute2f128_ps(r[i], r[i + 4], 0x20));
    column[i + 4] = _mm512_maskz_cvtps_pd(0xff, _mm256_permute2f128_ps(r[i], r[i + 4], 0x31));
  }
}

constexpr int kCentresPerPass = 4;

// out[c·n] = Σ_j (x[j] − centres[c][j])² (x[j]² when not kCentred) for 8 rows x (stride d) and
// t <= kCentresPerPass centres (t, d), 8 dimensions per transpose, each transpose serving every
// centre; per centre and row the terms of squared_distances below, added in the same order, so
// the same bits.
template <bool kCentred>
[[gnu::always_inline]] inline void squared_distances_of_8_rows_to_each(const float* x, int64_t d, const double* centres,
                                                                       int t, int64_t n, double* out) {
  __m512d column[8], sum[kCentresPerPass];
  auto term = [&](__m512d value, int c, int64_t j) {
    const __m512d diff = kCentred ? _mm512_sub_pd(value, _mm512_set1_pd(centres[c * d + j])) : value;
    return _mm512_mul_pd(diff, diff);
  };
  int64_t j = 0;
  for (; j + 8 <= d; j += 8) {
    load_columns(x, d, j, column);
    for (int k = 0; k < 8; ++k)
      for (int c = 0; c < t; ++c)
        sum[c] = j + k == 0 ? term(column[0], c, 0) : _mm512_add_pd(sum[c], term(column[k], c, j + k));
  }
  for (; j < d; ++j) {
    const __m512d value = _mm512_set_pd(x[7 * d + j], x[6 * d + j], x[5 * d + j], x[4 * d + j], x[3 * d + j],
                                        x[2 * d + j], x[d + j], x[j]);
    for (int c = 0; c < t; ++c) sum[c] = j == 0 ? term(value, c, 0) : _mm512_add_pd(sum[c], term(value, c, j));
  }
  for (int c = 0; c < t; ++c) _mm512_storeu_pd(out + c * n, sum[c]);
}

// The 8-row block of squared_distances below: one centre (or none).
template <bool kCentred>
void squared_distances_of_8_rows(const float* x, int64_t d, const double* c, double* out) {
  squared_distances_of_8_rows_to_each<kCentred>(x, d, c, 1, 0, out);
}

// out (T, N) as ordered_squared_distances for each centre, the rows read once per group of centres.
void squared_distances_to_each(const float* rows, int64_t n, int64_t d, const double* centres, int64_t t, double* out) {
  for (int64_t first = 0; first < t; first += kCentresPerPass) {
    const int group = static_cast<int>(std::min<int64_t>(kCentresPerPass, t - first));
    int64_t i = 0;
    for (; i + kLanes <= n; i += kLanes)
      squared_distances_of_8_rows_to_each<true>(rows + i * d, d, centres + first * d, group, n, out + first * n + i);
    for (int c = 0; c < group; ++c)
      squared_distances<true>(rows + i * d, n - i, d, centres + (first + c) * d, out + (first + c) * n + i);
  }
}
#else
template <bool kCentred>
void squared_distances_of_8_rows(const float* x, int64_t d, const double* c, double* out) {
  double sum[kLanes];
  for (int r = 0; r < kLanes; ++r) sum[r] = square_term<kCentred>(x[r * d], c, 0);
  for (int64_t j = 1; j < d; ++j)
    for (int r = 0; r < kLanes; ++r) sum[r] += square_term<kCentred>(x[r * d + j], c, j);
  std::copy_n(sum, kLanes, out);
}
#endif

// out[i] = Σ_j (rows[i][j] − c[j])²: 8 rows at a time, the rest one by one; every sum starts
// from its first term and adds the others in j order.
template <bool kCentred>
void squared_distances(const float* rows, int64_t n, int64_t d, const double* c, double* out) {
  int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes) squared_distances_of_8_rows<kCentred>(rows + i * d, d, c, out + i);
  for (; i < n; ++i) {
    const float* x = rows + i * d;
    double sum = square_term<kCentred>(x[0], c, 0);
    for (int64_t j = 1; j < d; ++j) sum += square_term<kCentred>(x[j], c, j);
    out[i] = sum;
  }
}

#if !defined(__AVX512F__)
void squared_distances_to_each(const float* rows, int64_t n, int64_t d, const double* centres, int64_t t, double* out) {
  for (int64_t c = 0; c < t; ++c) squared_distances<true>(rows, n, d, centres + c * d, out + c * n);
}
#endif

}  // namespace

void ordered_squared_distances_to_each(const float* rows, int64_t n, int64_t d, const double* centres, int64_t t,
                                       double* out) {
  squared_distances_to_each(rows, n, d, centres, t, out);
}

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
