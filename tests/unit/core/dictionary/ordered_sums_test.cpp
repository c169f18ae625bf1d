// core/dictionary/ordered_sums.h gives bit for bit the Eigen expressions k-means was defined with
// (so the dictionary file does not change): every row count around the 8-row blocks, the two
// k-means dimensions (100 histories, 240 futures) and an odd one, values of mixed magnitude.
#include "core/dictionary/ordered_sums.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace up {
namespace {

std::vector<float> mixed_values(int64_t count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal;
  std::vector<float> values(count);
  for (int64_t i = 0; i < count; ++i) values[i] = normal(rng) * (i % 3 == 0 ? 1e3f : i % 3 == 1 ? 1.0f : 1e-3f);
  return values;
}

TEST(OrderedSums, SameBitsAsEigenForEveryBlockRemainder) {
  for (int64_t d : {100, 240, 7})
    for (int64_t n = 1; n <= 19; ++n) {
      const std::vector<float> rows = mixed_values(n * d, static_cast<uint32_t>(n * d));
      std::vector<double> centre(d);
      for (int64_t j = 0; j < d; ++j) centre[j] = 0.37 * static_cast<double>(rows[j]) + 1e-3 * static_cast<double>(j);
      const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> x(rows.data(), n,
                                                                                                      d);
      const Eigen::Map<const Eigen::RowVectorXd> c(centre.data(), d);
      std::vector<double> distances(n), norms(n), sums(d);
      ordered_squared_distances(rows.data(), n, d, centre.data(), distances.data());
      ordered_squared_norms(rows.data(), n, d, norms.data());
      ordered_column_sums(rows.data(), n, d, sums.data());
      for (int64_t i = 0; i < n; ++i) {
        ASSERT_EQ(distances[i], (x.row(i).cast<double>() - c).squaredNorm()) << "d " << d << " n " << n << " row " << i;
        ASSERT_EQ(norms[i], x.row(i).cast<double>().squaredNorm()) << "d " << d << " n " << n << " row " << i;
      }
      const Eigen::RowVectorXd eigen_sums = x.cast<double>().colwise().sum();
      for (int64_t j = 0; j < d; ++j) ASSERT_EQ(sums[j], eigen_sums(j)) << "d " << d << " n " << n << " column " << j;
    }
}

TEST(OrderedSums, DistancesToEachCentreAreThoseOfOneCentreAtATime) {
  for (int64_t d : {100, 240, 7})
    for (int64_t n : {1, 8, 13, 19})
      for (int64_t t : {1, 2, 3, 5}) {  // groups of up to 4 centres, and a remainder
        const std::vector<float> rows = mixed_values(n * d, static_cast<uint32_t>(n * d + t));
        std::vector<double> centres(t * d);
        for (int64_t k = 0; k < t * d; ++k)
          centres[k] = 0.5 * static_cast<double>(rows[k % (n * d)]) - 1e-2 * static_cast<double>(k);
        std::vector<double> each(t * n), one(n);
        ordered_squared_distances_to_each(rows.data(), n, d, centres.data(), t, each.data());
        for (int64_t c = 0; c < t; ++c) {
          ordered_squared_distances(rows.data(), n, d, centres.data() + c * d, one.data());
          for (int64_t i = 0; i < n; ++i)
            ASSERT_EQ(each[c * n + i], one[i]) << "d " << d << " n " << n << " centre " << c << " row " << i;
        }
      }
}

TEST(OrderedSums, DifferentInputsGiveDifferentSums) {  // the comparison above is not vacuous
  std::vector<float> rows = mixed_values(16 * 100, 3);
  std::vector<double> before(16), after(16);
  ordered_squared_norms(rows.data(), 16, 100, before.data());
  rows[9 * 100 + 50] += 1.0f;
  ordered_squared_norms(rows.data(), 16, 100, after.data());
  for (int64_t i = 0; i < 16; ++i) EXPECT_EQ(before[i] == after[i], i != 9) << "row " << i;
}

}  // namespace
}  // namespace up
