// The projection onto the reference path (path_projection.h): the block-pruned search against
// brute force (every sample, first minimum wins) on paths that curve, come back along themselves
// and hold exact ties, and the signed lateral offset.
#include "core/simulation/planning_stack/path_projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

namespace up::sim {
namespace {

constexpr int kX = static_cast<int>(PathColumn::kX), kY = static_cast<int>(PathColumn::kY);
constexpr int kHeading = static_cast<int>(PathColumn::kHeading);

// GF's argmin: every sample, the first of equal distances.
int brute_force_nearest(const ReferencePath& path, double x, double y) {
  int best = 0;
  double best_squared = INFINITY;
  for (int i = 0; i < kPathSamples; ++i) {
    const double dx = x - path.samples(i, kX), dy = y - path.samples(i, kY);
    if (dx * dx + dy * dy < best_squared) {
      best_squared = dx * dx + dy * dy;
      best = i;
    }
  }
  return best;
}

// Out to 59.9 m along x and back along the same line (sample 600 + k sits on sample 599 − k).
std::unique_ptr<ReferencePath> out_and_back() {
  auto path = std::make_unique<ReferencePath>();
  path->samples.setZero();
  for (int i = 0; i < kPathSamples; ++i) {
    const int along = i < 600 ? i : kPathSamples - 1 - i;
    path->samples(i, kX) = 0.1f * static_cast<float>(along);
    path->samples(i, kHeading) = i < 600 ? 0.0f : static_cast<float>(M_PI);
  }
  return path;
}

// A left turn of radius 20 m after 30 m, then on around the circle.
std::unique_ptr<ReferencePath> turning() {
  auto path = std::make_unique<ReferencePath>();
  path->samples.setZero();
  for (int i = 0; i < kPathSamples; ++i) {
    const double s = 0.1 * i;
    const double angle = s < 30.0 ? 0.0 : (s - 30.0) / 20.0;
    path->samples(i, kX) = static_cast<float>(s < 30.0 ? s : 30.0 + 20.0 * std::sin(angle));
    path->samples(i, kY) = static_cast<float>(s < 30.0 ? 0.0 : 20.0 - 20.0 * std::cos(angle));
    path->samples(i, kHeading) = static_cast<float>(angle);
  }
  return path;
}

TEST(PathProjection, MatchesBruteForceEverywhere) {
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> x(-20.0, 80.0), y(-30.0, 50.0);
  for (const auto& path : {out_and_back(), turning()}) {
    const PathProjector projector(*path);
    for (int n = 0; n < 3000; ++n) {
      const double px = x(rng), py = y(rng);
      ASSERT_EQ(projector.nearest_sample(px, py), brute_force_nearest(*path, px, py)) << px << ", " << py;
    }
    // On the samples themselves, where out-and-back has exact ties.
    for (int i = 0; i < kPathSamples; i += 7)
      ASSERT_EQ(projector.nearest_sample(path->samples(i, kX), path->samples(i, kY) + 0.25),
                brute_force_nearest(*path, path->samples(i, kX), path->samples(i, kY) + 0.25));
  }
}

TEST(PathProjection, FirstMinimumWinsAndTheOffsetIsSigned) {
  const auto path = out_and_back();
  const PathProjector projector(*path);
  // (10, 0.3) is exactly as near sample 1099 (on the way back) as sample 100: the first wins.
  const FrenetPoint p = projector.to_frenet(10.0, 0.3);
  EXPECT_EQ(p.index, 100);
  EXPECT_DOUBLE_EQ(p.s, 0.1 * 100);
  EXPECT_NEAR(p.l, 0.3, 1e-6);  // left of a heading-0 sample
  EXPECT_NEAR(projector.to_frenet(10.0, -0.3).l, -0.3, 1e-6);
  // Behind the path start: sample 0, s = 0.
  EXPECT_EQ(projector.to_frenet(-4.0, 1.0).index, 0);
  // On the way back (heading π) left is −y: move the outgoing line away, then sample 1150 (x 4.9).
  path->samples.topRows(600).col(kY).setConstant(5.0f);
  const PathProjector moved(*path);
  const FrenetPoint back = moved.to_frenet(4.9, -0.2);
  EXPECT_EQ(back.index, 1150);
  EXPECT_NEAR(back.l, 0.2, 1e-6);
}

TEST(PathProjection, OffsetOnACurve) {
  const auto path = turning();
  const PathProjector projector(*path);
  // Inside the turn (towards the centre (30, 20)) is left: 1 m inside the point at 90° of arc.
  const double angle = M_PI / 2, inside = 1.0;
  const FrenetPoint p =
      projector.to_frenet(30.0 + (20.0 - inside) * std::sin(angle), 20.0 - (20.0 - inside) * std::cos(angle));
  EXPECT_NEAR(p.s, 30.0 + 20.0 * angle, 0.051);
  EXPECT_NEAR(p.l, inside, 0.01);
}

}  // namespace
}  // namespace up::sim
