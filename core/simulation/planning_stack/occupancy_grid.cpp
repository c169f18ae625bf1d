#include "core/simulation/planning_stack/occupancy_grid.h"

#include "core/simulation/planning_stack/path_projection.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace up::sim {

namespace {

constexpr int kSubcells = kOccupancyCells * kCellSubcells;  // 1200, one per path sample
constexpr double kPathLength = kOccupancyCells;             // m

using SubcellRows = Eigen::Matrix<uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;  // (80, 1200) 0/1

// Marks, in each row, the sub-cells the neighbour's box covers at that time (rule 3).
void mark_neighbor(const PathProjector& projector, const NeighborForecast& neighbor, SubcellRows& subcells) {
  if (neighbor.current_x == 0.0) return;  // empty slot
  std::vector<FrenetPoint> track(kStackSteps);
  for (int t = 0; t < kStackSteps; ++t)
    track[t] = projector.to_frenet(neighbor.positions(t, 0), neighbor.positions(t, 1));
  if (track[0].s <= 0.0) return;  // starts at or behind the path start: the whole neighbour is ignored
  const double lateral_limit = 0.5 * neighbor.width + 0.5 * kEgoWidth + kOccupancyLateralMargin;
  for (int t = 0; t < kStackSteps; ++t) {
    if (!(track[t].s > 0.0 && std::abs(track[t].l) < lateral_limit)) continue;
    const double start = std::clamp(track[t].s - (0.5 * neighbor.length + kOccupancyRearMargin), 0.0, kPathLength);
    const double end = std::clamp(track[t].s + 0.5 * neighbor.length, 0.0, kPathLength);
    const int first = static_cast<int>(start * kCellSubcells), last = static_cast<int>(end * kCellSubcells);
    for (int i = first; i < last; ++i) subcells(t, i) = 1;
  }
}

}  // namespace

OccupancyGrid occupancy_grid(const ReferencePath& path, std::span<const NeighborForecast> neighbors) {
  // Rule 1: every time row starts as the red-light column.
  Eigen::Matrix<uint8_t, 1, Eigen::Dynamic> red_light(kSubcells);
  for (int i = 0; i < kSubcells; ++i) red_light(i) = path.samples(i, static_cast<int>(PathColumn::kRedLight)) != 0.0f;
  SubcellRows subcells = red_light.replicate(kStackSteps, 1);
  const PathProjector projector(path);
  for (const NeighborForecast& neighbor : neighbors) mark_neighbor(projector, neighbor, subcells);
  // Rule 4: a 1 m cell is the max of its 10 sub-cells.
  OccupancyGrid grid(kStackSteps, kOccupancyCells);
  for (int t = 0; t < kStackSteps; ++t) {
    const uint8_t* row = subcells.data() + t * kSubcells;
    for (int j = 0; j < kOccupancyCells; ++j)
      grid(t, j) = *std::max_element(row + j * kCellSubcells, row + (j + 1) * kCellSubcells);
  }
  return grid;
}

OccupancyGrid refinement_occupancy(const OccupancyGrid& grid, const StepVector& network_arc_lengths) {
  OccupancyGrid masked(kRefinementRows, kOccupancyCells);
  for (int t = 0; t < kRefinementRows; ++t)
    for (int j = 0; j < kOccupancyCells; ++j)
      masked(t, j) = static_cast<double>(j) > network_arc_lengths(t) ? grid(t, j) : 0.0;
  return masked;
}

}  // namespace up::sim
