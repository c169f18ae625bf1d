// Lloyd k-means (core/dictionary/kmeans) against scikit-learn's KMeans(algorithm="lloyd") from the
// same initial centroids: same labels, centroids within 1e-5, same iteration count. Runs
// tests/reference/kmeans_reference.py with /usr/bin/python3 (python3-sklearn).
#include "core/dictionary/kmeans.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace up {
namespace {

struct Case {
  int64_t n, d;
  int k;
  KMeansConfig config;
};

struct SklearnResult {
  int iterations = 0;
  std::vector<int32_t> labels;
  std::vector<double> centroids;
};

// Blobs around `k` random centres (spread `separation`), unit noise: (n, d).
std::vector<float> blobs(int64_t n, int64_t d, int k, float separation, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> centres(k * d), points(n * d);
  for (float& c : centres) c = separation * rng.normal();
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < d; ++j) points[i * d + j] = centres[(i % k) * d + j] + rng.normal();
  return points;
}

SklearnResult run_sklearn(const std::vector<float>& points, const std::vector<double>& init, const Case& c) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("kmeans_parity_" + std::to_string(::getpid()) + "_" + std::to_string(c.n));
  std::filesystem::create_directories(dir);
  const std::string in = (dir / "in.txt").string(), out = (dir / "out.txt").string();
  {
    std::FILE* f = std::fopen(in.c_str(), "w");
    std::fprintf(f, "%lld %lld %d %d %.17g\n", static_cast<long long>(c.n), static_cast<long long>(c.d), c.k,
                 c.config.max_iterations, c.config.tolerance);
    for (int64_t i = 0; i < c.n; ++i)
      for (int64_t j = 0; j < c.d; ++j) std::fprintf(f, "%.9g%c", points[i * c.d + j], j + 1 == c.d ? '\n' : ' ');
    for (int r = 0; r < c.k; ++r)
      for (int64_t j = 0; j < c.d; ++j) std::fprintf(f, "%.17g%c", init[r * c.d + j], j + 1 == c.d ? '\n' : ' ');
    std::fclose(f);
  }
  const std::string command = std::string("/usr/bin/python3 ") + UNIPLANNER_SOURCE_DIR +
                              "/tests/reference/kmeans_reference.py " + in + " " + out;
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  SklearnResult result;
  std::ifstream f(out);
  f >> result.iterations;
  result.labels.resize(c.n);
  for (auto& l : result.labels) f >> l;
  result.centroids.resize(c.k * c.d);
  for (auto& v : result.centroids) f >> v;
  EXPECT_TRUE(f.good()) << "could not read " << out;
  std::filesystem::remove_all(dir);
  return result;
}

void expect_same_as_sklearn(const std::vector<float>& points, const std::vector<double>& init, const Case& c) {
  const KMeansResult ours = lloyd_kmeans(points.data(), c.n, c.d, init, c.config);
  const SklearnResult theirs = run_sklearn(points, init, c);
  EXPECT_EQ(ours.iterations, theirs.iterations);
  EXPECT_EQ(ours.labels, theirs.labels);
  ASSERT_EQ(ours.centroids.size(), theirs.centroids.size());
  double worst = 0;
  for (size_t i = 0; i < ours.centroids.size(); ++i)
    worst = std::max(worst, std::abs(ours.centroids[i] - theirs.centroids[i]));
  EXPECT_LT(worst, 1e-5) << "largest centroid difference";
}

TEST(KMeansVsSklearn, TwoOverlappingClustersFromKMeansPlusPlus) {
  const Case c{600, 100, 2, {2, 300, 1e-4}};
  const std::vector<float> points = blobs(c.n, c.d, c.k, 0.15f, 11);
  Rng rng(3);
  expect_same_as_sklearn(points, kmeans_plus_plus(points.data(), c.n, c.d, c.k, rng), c);
}

TEST(KMeansVsSklearn, FuturesSizedPointsZeroToleranceThreeClusters) {
  const Case c{500, 240, 3, {3, 300, 0.0}};
  const std::vector<float> points = blobs(c.n, c.d, c.k, 0.1f, 12);
  Rng rng(4);
  expect_same_as_sklearn(points, kmeans_plus_plus(points.data(), c.n, c.d, c.k, rng), c);
}

TEST(KMeansVsSklearn, IterationCapStopsEarly) {
  const Case c{400, 100, 2, {2, 2, 0.0}};
  const std::vector<float> points = blobs(c.n, c.d, 4, 0.1f, 13);
  Rng rng(5);
  expect_same_as_sklearn(points, kmeans_plus_plus(points.data(), c.n, c.d, c.k, rng), c);
  EXPECT_EQ(
      lloyd_kmeans(points.data(), c.n, c.d, kmeans_plus_plus(points.data(), c.n, c.d, c.k, rng), c.config).iterations,
      2);
}

TEST(KMeansVsSklearn, EmptyClusterTakesTheFarthestPoint) {
  const Case c{300, 100, 3, {3, 300, 1e-4}};
  const std::vector<float> points = blobs(c.n, c.d, 2, 1.0f, 14);
  std::vector<double> init(points.begin(), points.begin() + 2 * c.d);  // points 0 and 1
  init.resize(3 * c.d, 1000.0);                                        // a centroid no point is near
  const KMeansResult first = lloyd_kmeans(points.data(), c.n, c.d, init, {3, 1, 0.0});
  EXPECT_GE(std::count(first.labels.begin(), first.labels.end(), 2), 1);  // the relocation ran
  expect_same_as_sklearn(points, init, c);
}

}  // namespace
}  // namespace up
