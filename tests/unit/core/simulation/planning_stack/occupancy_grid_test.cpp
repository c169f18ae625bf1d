// The occupancy grid (occupancy_grid.h) against cells worked out by hand, on a straight path along
// x (sample i at x = 0.1·i m, y = 0, θ = 0).
#include "core/simulation/planning_stack/occupancy_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>

namespace up::sim {
namespace {

constexpr int kX = static_cast<int>(PathColumn::kX), kRed = static_cast<int>(PathColumn::kRedLight);

std::unique_ptr<ReferencePath> straight_path() {
  auto path = std::make_unique<ReferencePath>();
  path->samples.setZero();
  for (int i = 0; i < kPathSamples; ++i) {
    path->samples(i, kX) = 0.1f * static_cast<float>(i);
    path->samples(i, static_cast<int>(PathColumn::kSpeedLimit)) = 10.0f;
  }
  return path;
}

NeighborForecast forecast(std::function<double(int)> x, std::function<double(int)> y, double length, double width) {
  NeighborForecast n;
  for (int t = 0; t < kStackSteps; ++t) {
    n.positions(t, 0) = x(t);
    n.positions(t, 1) = y(t);
  }
  n.current_x = x(0);
  n.length = length;
  n.width = width;
  return n;
}

// The occupied cells [first, last] of a row, or {-1, -1}; asserts they are contiguous.
std::pair<int, int> occupied_span(const OccupancyGrid& grid, int t) {
  int first = -1, last = -1;
  for (int j = 0; j < grid.cols(); ++j)
    if (grid(t, j) != 0.0) {
      if (first < 0) first = j;
      EXPECT_EQ(last < 0 ? j : last + 1, j) << "row " << t << " is not one span";
      last = j;
    }
  return {first, last};
}

using Span = std::pair<int, int>;
const Span kNone{-1, -1};

TEST(OccupancyGrid, HandComputedCells) {
  const auto path = straight_path();
  for (int i = 800; i < 850; ++i) path->samples(i, kRed) = 1.0f;  // red light over 80.0 .. 84.9 m
  const std::vector<NeighborForecast> neighbors = {
      // A: standing at s = 20.0 (x 20.02 -> sample 200), 0.5 m left; length 4, width 2:
      //    |l| 0.5 < 1 + 1.1485 + 0.3; start 20 − (2 + 3) = 15, end 22 -> sub-cells 150..219 -> cells 15..21.
      forecast([](int) { return 20.02; }, [](int) { return 0.5; }, 4.0, 2.0),
      // B: at s = 50.0, 2.5 m left until t = 40, then 2.4 m: |l| < 2.4485 only from t = 40;
      //    length 5: start 44.5, end 52.5 -> sub-cells 445..524 -> cells 44..52.
      forecast([](int) { return 50.03; }, [](int t) { return t < 40 ? 2.5 : 2.4; }, 5.0, 2.0),
      // C: starts behind the path (x −2 at t = 0 snaps to sample 0): skipped although it drives on.
      forecast([](int t) { return -3.0 + (t + 1); }, [](int) { return 0.0; }, 4.0, 2.0),
      // E: drives backwards from x 5.02, reaching sample 0 at t = 25: rows 0 .. 24 only;
      //    t = 0: s 5.0, start clipped to 0, end 7.0 -> cells 0..6; t = 24: s 0.2 -> end 2.2 -> cells 0..2.
      forecast([](int t) { return 5.02 - 0.2 * t; }, [](int) { return 0.0; }, 4.0, 2.0),
      // F: at s = 119.5 near the path end: start 114.5, end 121.5 clipped to 120 -> cells 114..119.
      forecast([](int) { return 119.52; }, [](int) { return -1.0; }, 4.0, 2.0),
  };
  NeighborForecast empty = forecast([](int) { return 30.0; }, [](int) { return 0.0; }, 4.0, 2.0);
  empty.current_x = 0.0;  // D: an empty slot, though its forecast is on the path
  std::vector<NeighborForecast> all = neighbors;
  all.push_back(empty);

  const OccupancyGrid grid = occupancy_grid(*path, all);
  ASSERT_EQ(grid.rows(), kStackSteps);
  ASSERT_EQ(grid.cols(), kOccupancyCells);
  for (int t = 0; t < kStackSteps; ++t) {
    SCOPED_TRACE("row " + std::to_string(t));
    // E: end = s + 2 with s = 0.1·round(10·(5.02 − 0.2 t)) = 5.0 − 0.2 t -> last sub-cell 69 − 2 t.
    const Span e = t < 25 ? Span{0, (69 - 2 * t) / 10} : kNone;
    EXPECT_EQ(occupied_span(grid.block(t, 0, 1, 12), 0), e);
    EXPECT_EQ(occupied_span(grid.block(t, 12, 1, 20), 0), (Span{15 - 12, 21 - 12}));  // A
    const Span b = t >= 40 ? Span{44 - 32, 52 - 32} : kNone;
    EXPECT_EQ(occupied_span(grid.block(t, 32, 1, 40), 0), b);                           // B
    EXPECT_EQ(occupied_span(grid.block(t, 72, 1, 20), 0), (Span{80 - 72, 84 - 72}));    // red light
    EXPECT_EQ(occupied_span(grid.block(t, 92, 1, 28), 0), (Span{114 - 92, 119 - 92}));  // F
  }
  EXPECT_EQ(grid.sum(), [&] {  // nothing else is occupied: the count of every span above
    double cells = 0;
    for (int t = 0; t < kStackSteps; ++t) cells += (t < 25 ? (69 - 2 * t) / 10 + 1 : 0) + 7 + (t >= 40 ? 9 : 0) + 5 + 6;
    return cells;
  }());
}

TEST(OccupancyGrid, NoNeighboursLeavesTheRedLight) {
  const auto path = straight_path();
  for (int i = 305; i < 312; ++i) path->samples(i, kRed) = 1.0f;  // 30.5 .. 31.1 m: cells 30 and 31
  const OccupancyGrid grid = occupancy_grid(*path, {});
  for (int t = 0; t < kStackSteps; ++t) EXPECT_EQ(occupied_span(grid, t), (Span{30, 31}));
}

TEST(OccupancyGrid, RefinementViewMasksAtAndBehindTheNetworkPlan) {
  const auto path = straight_path();
  const std::vector<NeighborForecast> a = {forecast([](int) { return 20.02; }, [](int) { return 0.0; }, 4.0, 2.0)};
  const OccupancyGrid grid = occupancy_grid(*path, a);  // cells 15..21 in every row
  StepVector s_net;
  for (int t = 0; t < kStackSteps; ++t) s_net(t) = 0.1 * (t < 10 ? 149 : t < 20 ? 150 : 185);
  const OccupancyGrid view = refinement_occupancy(grid, s_net);
  ASSERT_EQ(view.rows(), kRefinementRows);
  ASSERT_EQ(view.cols(), kOccupancyCells);
  for (int t = 0; t < kRefinementRows; ++t) {
    SCOPED_TRACE("row " + std::to_string(t));
    // j > 14.9 keeps cell 15; j > 15.0 drops it (strict); j > 18.5 keeps 19..21.
    const Span expected = t < 10 ? Span{15, 21} : t < 20 ? Span{16, 21} : Span{19, 21};
    EXPECT_EQ(occupied_span(view, t), expected);
  }
}

}  // namespace
}  // namespace up::sim
