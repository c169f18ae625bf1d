// The occupancy grid of GameFormer-Planner's planning stack (ref/gameformer_planner_loop.md §3): where,
// along the reference path and when, the network's own forecasts of its neighbours stand, on a
// 1 m × 0.1 s grid. It is what the speed refinement's safety term keeps the ego's front bumper out of.
//
//   O (80, 120): row t = time (t+1)·0.1 s, column j = path cell [j, j+1) m. 1 = occupied.
//   1. every row starts as the path's red-light column (1200 sub-cells of 0.1 m);
//   2. neighbour n is skipped entirely when its current x is 0 (an empty slot) or its first
//      forecast point snaps to s ≤ 0 (at or behind the path start);
//   3. else at each t with s_n(t) > 0 and |l_n(t)| < ½·width_n + ½·kEgoWidth + 0.3, the sub-cells
//      floor(10·start) .. floor(10·end) − 1 are set, start = clip(s − (½·length_n + 3), 0, 120),
//      end = clip(s + ½·length_n, 0, 120);
//   4. a cell is occupied when any of its 10 sub-cells is.
// Then the refinement's view Ô (30, 120) keeps O[t, j] only where j > s_net(t) strictly (nothing at
// or behind where the network's own plan already is at t) and only rows 0.1 .. 3.0 s.
// The (Q) quirks kept are listed in docs/closed_loop.md ("The planning stack: quirks kept").
#pragma once

#include "core/simulation/planning_stack/reference_path.h"

#include <Eigen/Core>

#include <span>

namespace up::sim {

inline constexpr int kOccupancyCells = 120;             // 1 m cells, 0 .. 120 m (GF MAX_LEN)
inline constexpr int kCellSubcells = 10;                // 0.1 m sub-cells per cell, one per path sample
inline constexpr int kStackNeighbors = 10;              // neighbours the occupancy reads (GF's predicted ones)
inline constexpr int kRefinementRows = 30;              // rows the refinement sees, 0.1 .. 3.0 s
inline constexpr double kOccupancyLateralMargin = 0.3;  // m added to the half widths
inline constexpr double kOccupancyRearMargin = 3.0;     // m added behind a neighbour's rear

using StepVector = Eigen::Matrix<double, kStackSteps, 1>;  // one value per plan step, 0.1 .. 8.0 s
// 0/1 cells, rows = time steps, columns = kOccupancyCells path cells.
using OccupancyGrid = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One neighbour as the occupancy sees it: the network's forecast and its current box.
struct NeighborForecast {
  Eigen::Matrix<double, kStackSteps, 2> positions;  // (80, 2) best-mode mean x, y (ego frame), 0.1 .. 8.0 s
  double current_x = 0.0;  // m, its current x (neighbor_agents_past[n, -1, x]); 0 marks an empty slot
  double length = 0.0;     // m, current frame
  double width = 0.0;      // m, current frame
};

// O (80, 120) from any number of neighbours (GF passes its 10).
OccupancyGrid occupancy_grid(const ReferencePath& path, std::span<const NeighborForecast> neighbors);

// Ô (30, 120): grid (80, 120) masked to cells j > network_arc_lengths(t) and cut to the first 30 rows.
OccupancyGrid refinement_occupancy(const OccupancyGrid& grid, const StepVector& network_arc_lengths);

}  // namespace up::sim
