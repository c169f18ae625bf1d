// Training scenes from the closed-loop world: the same observation path as the simulator, the
// expert's logged future as the label, readable by the trainer, deterministic by seed, and with
// scenario seeds disjoint from the evaluation splits.
#include "phases/closed_loop_training_data.h"

#include "core/simulation/expert_scenes.h"
#include "core/simulation/planners/planner_observation.h"
#include "core/simulation/scenario/scenario_catalog.h"
#include "core/simulation/simulator.h"
#include "phases/synthetic_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace up {
namespace {
namespace fs = std::filesystem;
using phases::ClosedLoopDataOptions;
using phases::ScenarioSpec;

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A small data directory under the test's temp dir, removed first.
ClosedLoopDataOptions small_options(const std::string& name, uint64_t seed) {
  ClosedLoopDataOptions o;
  o.dir =
      (fs::temp_directory_path() / ("closed_loop_training_data_test_" + std::to_string(::getpid())) / name).string();
  fs::remove_all(o.dir);
  o.seed = seed;
  o.train_per_type = 1;
  o.heldout_per_type = 1;
  o.samples_per_scenario = 2;
  o.pairs = 16;
  o.heldout_pairs = 8;
  return o;
}

TEST(ExpertScenes, ObservationIsTheSimulatorsAndTheLabelIsTheExpertsLoggedFuture) {
  const sim::Scenario scenario = sim::make_scenario("starting_left_turn", 11);
  const std::vector<int> frames = sim::expert_scene_frames(scenario, 3);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames.front(), scenario.start_frame());
  EXPECT_LE(frames.back() + kSceneFutureSteps, scenario.num_frames() - 1);
  const std::vector<Scene> scenes = sim::expert_scenes(scenario, 3);
  ASSERT_EQ(scenes.size(), 3u);
  for (size_t i = 0; i < scenes.size(); ++i) {
    const int frame = frames[i];
    validate_scene(scenes[i], "expert scene");
    EXPECT_EQ(scenes[i].token, scenario.name + "_f" + std::to_string(frame));
    // The past is exactly what the simulator's planner is given at that frame (log replay so far).
    std::vector<sim::SimulationFrame> history;
    for (int f = 0; f <= frame; ++f) history.push_back(sim::logged_frame(scenario, f));
    sim::ObservationBuilder builder(scenario);
    const Scene observed = builder.build(sim::PlannerInput{scenario, frame, history});
    EXPECT_EQ(scenes[i].ego_agent_past.values(), observed.ego_agent_past.values());
    EXPECT_EQ(scenes[i].neighbor_agents_past.values(), observed.neighbor_agents_past.values());
    EXPECT_EQ(scenes[i].lanes.values(), observed.lanes.values());
    EXPECT_EQ(scenes[i].route_lanes.values(), observed.route_lanes.values());
    // The label: the expert's rear axle k+1 frames later, in the ego frame of now.
    const sim::Pose now = scenario.expert[static_cast<size_t>(frame)].rear_axle;
    for (int k : {0, 39, 79}) {
      const sim::Pose later = scenario.expert[static_cast<size_t>(frame + 1 + k)].rear_axle;
      const double dx = later.x - now.x, dy = later.y - now.y;
      const double c = std::cos(now.heading), s = std::sin(now.heading);
      EXPECT_NEAR(scenes[i].ego_agent_future.at({k, 0}), c * dx + s * dy, 1e-3) << "frame " << frame << " k " << k;
      EXPECT_NEAR(scenes[i].ego_agent_future.at({k, 1}), -s * dx + c * dy, 1e-3) << "frame " << frame << " k " << k;
    }
  }
  // A left turn: by the end of the label the ego has turned left.
  EXPECT_GT(scenes.front().ego_agent_future.at({79, 2}), 0.3f);
}

TEST(ClosedLoopTrainingData, TrainingSeedsAreDisjointFromEveryEvaluationScenario) {
  const ClosedLoopDataOptions defaults;
  const auto evaluation = phases::evaluation_scenarios(defaults.avoid);
  // It covers the splits `simulate` builds with its default seed (random sample, hard candidates).
  phases::SplitOptions split;
  for (const ScenarioSpec& s : phases::evaluation_candidate_specs(split))
    EXPECT_TRUE(evaluation.contains({s.type, s.seed})) << sim::scenario_name(s.type, s.seed);
  EXPECT_EQ(evaluation.size(), sim::scenario_types().size() * (64 + 256));
  const phases::TrainingSpecs specs = phases::training_specs(defaults.seed, 8, 2, evaluation);
  EXPECT_EQ(specs.train.size(), sim::scenario_types().size() * 8);
  EXPECT_EQ(specs.heldout.size(), sim::scenario_types().size() * 2);
  std::set<std::pair<std::string, uint64_t>> train;
  for (const ScenarioSpec& s : specs.train) {
    EXPECT_FALSE(evaluation.contains({s.type, s.seed})) << sim::scenario_name(s.type, s.seed);
    train.emplace(s.type, s.seed);
  }
  for (const ScenarioSpec& s : specs.heldout) {
    EXPECT_FALSE(evaluation.contains({s.type, s.seed})) << sim::scenario_name(s.type, s.seed);
    EXPECT_FALSE(train.contains({s.type, s.seed})) << "held-out scenario also in train";
  }
}

TEST(ClosedLoopTrainingData, AStreamSeedAnEvaluationSplitCouldContainIsSkipped) {
  const phases::TrainingSpecs natural = phases::training_specs(7, 2, 1, {});
  const ScenarioSpec first = natural.train.front();
  const phases::TrainingSpecs avoided = phases::training_specs(7, 2, 1, {{first.type, first.seed}});
  EXPECT_EQ(avoided.skipped, 1);
  ASSERT_EQ(avoided.train.size(), natural.train.size());
  EXPECT_NE(avoided.train.front().seed, first.seed);
  EXPECT_EQ(avoided.train.front().seed, natural.train[1].seed);  // the stream moves on by one
}

TEST(ClosedLoopTrainingData, TheTrainerReadsTheDirectoryWithTheRightShapesAndItIsDeterministicBySeed) {
  const ClosedLoopDataOptions options = small_options("a", 7);
  phases::write_closed_loop_training_data(options);
  phases::RunConfig config;
  config.data.dir = options.dir;
  config.data.generate_when_absent = false;
  phases::prepare_synthetic_data(config);  // prepared data: left as it is, no error
  const size_t types = sim::scenario_types().size();
  const std::vector<Scene> train = phases::read_scenes(config, "train");
  const std::vector<Scene> heldout = phases::read_scenes(config, "heldout");
  ASSERT_EQ(train.size(), types * 2);
  ASSERT_EQ(heldout.size(), types * 2);
  EXPECT_EQ(phases::read_pairs(config, "train").size(), 16u);
  EXPECT_EQ(phases::read_pairs(config, "heldout").size(), 8u);
  for (const Scene& scene : train) {
    validate_scene(scene, scene.token);
    EXPECT_EQ(scene.ego_agent_past.shape(), (std::vector<int64_t>{kScenePastFrames, kEgoPastFeatures}));
    EXPECT_EQ(scene.ego_agent_future.shape(), (std::vector<int64_t>{kSceneFutureSteps, kPoseFeatures}));
    EXPECT_EQ(scene.map_name, "synthetic_closed_loop");
  }
  // Every type is in train; a moving expert gives a label ahead of the ego.
  int moving = 0;
  for (const Scene& scene : train) moving += scene.ego_agent_future.at({79, 0}) > 5.0f;
  EXPECT_GT(moving, static_cast<int>(types));

  const ClosedLoopDataOptions same = small_options("b", 7);
  phases::write_closed_loop_training_data(same);
  const ClosedLoopDataOptions other = small_options("c", 8);
  phases::write_closed_loop_training_data(other);
  for (const char* file :
       {"scenes/train/scene_000000.npz", "scenes/heldout/scene_000003.npz", "pairs/train/pairs_00000.npz"}) {
    EXPECT_EQ(file_bytes(fs::path(options.dir) / file), file_bytes(fs::path(same.dir) / file)) << file;
  }
  EXPECT_NE(file_bytes(fs::path(options.dir) / "scenes/train/scene_000000.npz"),
            file_bytes(fs::path(other.dir) / "scenes/train/scene_000000.npz"));
  fs::remove_all(fs::path(options.dir).parent_path());
}

}  // namespace
}  // namespace up
