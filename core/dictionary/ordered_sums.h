// Row reductions in double whose every sum is taken in dimension order, term by term, exactly as
// Eigen's scalar reduction of a float → double cast expression does (res = t_0; res += t_j for
// j = 1 .. D−1), so the results are bit-identical to
//   (x.cast<double>() − c).squaredNorm()   and   points.cast<double>().colwise().sum()
// which k-means's seeding, tolerance and bounds were defined with. They are fast because they
// run 8 rows side by side (8 independent dependency chains in one AVX-512 register) instead of
// one latency-bound chain per row; the multiply and the add are never fused (FMA would round
// once instead of twice and change the bits).
//
//   rows  (N, D) float32 row-major
//   c     (D)    double
//   out   (N)    double
#pragma once

#include <cstdint>

namespace up {

// out[i] = Σ_j (rows[i][j] − c[j])², summed in j order.
void ordered_squared_distances(const float* rows, int64_t n, int64_t d, const double* c, double* out);

// out[c·N + i] = Σ_j (rows[i][j] − centres[c][j])² for centres (T, D), out (T, N): the same bits as
// T calls of the above, reading the rows once for up to 4 centres.
void ordered_squared_distances_to_each(const float* rows, int64_t n, int64_t d, const double* centres, int64_t t,
                                       double* out);

// out[i] = Σ_j rows[i][j]², summed in j order (the squared norm of each row).
void ordered_squared_norms(const float* rows, int64_t n, int64_t d, double* out);

// out[j] = Σ_i rows[i][j], summed in i order (the column sums, for the mean).
void ordered_column_sums(const float* rows, int64_t n, int64_t d, double* out);

}  // namespace up
