// Steps 4-7 of GameFormer-Planner's planning stack (ref/gameformer_planner_loop.md §1, GF
// Planner/planner_utils.py `TrajectoryPlanner.plan`): the network's plan is moved onto the
// reference path and its speed along the path is re-optimised against the network's own forecasts
// of its neighbours.
//
//   4. the plan's 80 points snap to their nearest path samples idx_k: s_net = 0.1·idx (80,),
//      ds_init_k = (s_net_k − s_net_{k−1}) / 0.1 with s_net_{−1} = 0 (m/s, may be negative);
//      each neighbour n = 1 .. 10 of the last decoded level takes its highest-scored mode's means;
//   5. occupancy_grid() and refinement_occupancy() (occupancy_grid.h);
//   6. refine_speeds() from ds_init with vt_k = v_max[idx_k] (speed_refinement.h);
//   7. back to poses: plan_k = path row clip(floor(10·S_k), 0, 1199), columns x, y, θ. The heading
//      is the path's, not the motion's.
//
// Agent order (checked against core/model/scene_encoder.cpp and prediction_decoder.h): the
// decoder's agent axis N is the encoder's actor order, row 0 = the ego and row n ≥ 1 = the scene's
// neighbour slot n − 1 (neighbor_agents_past[n − 1]), which the feature builder fills closest to
// the ego first (empty slots are zero). GF drops the ego row in the same way ([:, 1:]) and reads
// the first 10 neighbour slots' current x, length and width.
//
// Bad input (wrong shape, non-finite value, no neighbour prediction) throws std::invalid_argument
// "plan refinement: <field>: ..." for the caller to log as a fallback to the raw plan.
#pragma once

#include "core/data/scene.h"
#include "core/model/uniplanner_model.h"
#include "core/simulation/planning_stack/occupancy_grid.h"
#include "core/simulation/planning_stack/speed_refinement.h"

#include <array>
#include <vector>

namespace up::sim {

// Step 4, the ego: the network plan on the path.
struct NetworkPlanOnPath {
  std::array<int, kStackSteps> indices{};  // idx_k, nearest path sample of plan point k
  StepVector arc_lengths;                  // s_net_k = 0.1·idx_k, m
  StepVector speeds;                       // ds_init_k, m/s
};

// plan (1, 80, 3) x, y, θ in the ego frame (ModelOutputs::plan); only x, y are read.
NetworkPlanOnPath snap_plan_to_path(const ReferencePath& path, const Tensor& plan);

// Step 4, the neighbours: for decoded agent rows n = 1 .. min(N − 1, 10) of `level`
// (trajectory (1, N, M, 80, 4), score (1, N, M)), the means of the mode with the largest score
// (the first on a tie), with neighbor_agents_past (20, 21, 11)'s current x, length and width of
// slot n − 1.
std::vector<NeighborForecast> select_neighbor_forecasts(const model::DecodedLevel& level,
                                                        const Tensor& neighbor_agents_past);

struct PlanRefinement {
  Tensor plan;                   // (1, 80, 3) refined x, y, θ in the ego frame: ModelOutputs::plan's shape
  NetworkPlanOnPath network;     // step 4
  OccupancyGrid occupancy;       // Ô (30, 120) the refinement saw
  SpeedRefinementResult speeds;  // step 6
};

// Steps 4-7 for one planning step: outputs of the network on a batch of one (plan (1, 80, 3),
// levels.back() the last interaction level), and the scene it was run on (its ego current vx and ax,
// its neighbours' current boxes).
PlanRefinement refine_plan(const ReferencePath& path, const model::ModelOutputs& outputs, const Scene& scene,
                           const GaussNewtonSettings& settings = {});

}  // namespace up::sim
