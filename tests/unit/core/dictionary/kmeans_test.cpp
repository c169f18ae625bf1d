// k-means++ seeding and Lloyd edge cases (the scikit-learn parity is tests/parity/kmeans_sklearn_test).
#include "core/dictionary/kmeans.h"

#include <gtest/gtest.h>

namespace up {
namespace {

TEST(KMeansPlusPlus, PicksDataPointsDeterministicallyFromTheSeed) {
  const int64_t n = 50, d = 4;
  std::vector<float> points(n * d);
  Rng data(1);
  for (float& p : points) p = data.normal();
  Rng a(7), b(7);
  const std::vector<double> first = kmeans_plus_plus(points.data(), n, d, 3, a);
  EXPECT_EQ(first, kmeans_plus_plus(points.data(), n, d, 3, b));
  for (int c = 0; c < 3; ++c) {
    bool is_point = false;
    for (int64_t i = 0; i < n; ++i)
      is_point |= std::equal(points.begin() + i * d, points.begin() + (i + 1) * d, first.begin() + c * d,
                             [](float p, double q) { return static_cast<double>(p) == q; });
    EXPECT_TRUE(is_point) << "centroid " << c;
  }
}

TEST(KMeansPlusPlus, SecondCentreComesFromTheFarGroup) {
  // Nine points at the origin and one at (100, 100): D² sampling must pick the far point.
  std::vector<float> points(20, 0.0f);
  points[18] = points[19] = 100.0f;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    Rng rng(seed);
    const std::vector<double> c = kmeans_plus_plus(points.data(), 10, 2, 2, rng);
    const bool first_far = c[0] == 100.0;
    EXPECT_EQ(c[first_far ? 2 : 0], 0.0) << seed;
    EXPECT_EQ(c[first_far ? 0 : 2], 100.0) << seed;
  }
}

TEST(Lloyd, IdenticalPointsConvergeWithoutCrashing) {
  const std::vector<float> points(6 * 3, 1.5f);  // six identical points
  Rng rng(1);
  const KMeansResult r = lloyd_kmeans(points.data(), 6, 3, kmeans_plus_plus(points.data(), 6, 3, 2, rng), {});
  EXPECT_EQ(r.iterations, 1);  // no centroid moved: the shift (0) is within the tolerance (0)
  for (double c : r.centroids) EXPECT_EQ(c, 1.5);
}

TEST(Lloyd, RejectsFewerPointsThanClustersAndBadCentroids) {
  const std::vector<float> points(4, 0.0f);
  Rng rng(1);
  EXPECT_THROW(kmeans_plus_plus(points.data(), 1, 4, 2, rng), std::invalid_argument);
  EXPECT_THROW(lloyd_kmeans(points.data(), 2, 2, std::vector<double>(3), {}), std::invalid_argument);
}

}  // namespace
}  // namespace up
