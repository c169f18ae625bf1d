// The synthetic world and the feature builder: determinism by seed, GameFormer conventions of the
// built scene, pair extraction geometry, and each dataset style's character.
#include "core/data/motion_statistics.h"
#include "core/data/scene_ego_pair.h"
#include "core/world/feature_builder.h"
#include "core/world/synthetic_dataset.h"
#include "storage/pair_npz.h"
#include "storage/scene_npz.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace up {
namespace {

using world::DatasetStyle;

TEST(SyntheticWorld, SameSeedSameBytesOtherSeedOtherBytes) {
  for (int i = 0; i < 3; ++i) {
    const auto a = storage::serialize_npz(storage::scene_to_npz(world::generate_scene(DatasetStyle::kNuplan, 7, i)),
                                          storage::ZipCompression::kDeflated);
    const auto b = storage::serialize_npz(storage::scene_to_npz(world::generate_scene(DatasetStyle::kNuplan, 7, i)),
                                          storage::ZipCompression::kDeflated);
    const auto c = storage::serialize_npz(storage::scene_to_npz(world::generate_scene(DatasetStyle::kNuplan, 8, i)),
                                          storage::ZipCompression::kDeflated);
    EXPECT_EQ(a, b) << "scene " << i;
    EXPECT_NE(a, c) << "scene " << i;
  }
  const auto p1 = world::generate_pairs(DatasetStyle::kLyft, 3, 5),
             p2 = world::generate_pairs(DatasetStyle::kLyft, 3, 5);
  ASSERT_FALSE(p1.empty());
  EXPECT_EQ(storage::serialize_npz(storage::pairs_to_npz(p1), storage::ZipCompression::kStored),
            storage::serialize_npz(storage::pairs_to_npz(p2), storage::ZipCompression::kStored));
}

TEST(FeatureBuilder, SceneFollowsGameFormerConventions) {
  const Scene scene = world::generate_scene(DatasetStyle::kNuplan, 1, 0);
  validate_scene(scene, "synthetic scene");
  const Tensor& ego = scene.ego_agent_past;
  for (int c = 0; c < 3; ++c) EXPECT_EQ(ego.at({20, c}), 0.0f) << "t0 row is the origin, column " << c;
  // Body-frame velocity: longitudinal ≈ speed, lateral ≈ 0 for a lane-keeping car.
  EXPECT_NEAR(ego.at({20, ego_col::kVy}), 0.0f, 0.5f);
  // Positions advance with the velocity: x(t0) − x(t0−1) ≈ vx · 0.1 s.
  EXPECT_NEAR(ego.at({20, 0}) - ego.at({19, 0}), ego.at({20, ego_col::kVx}) * 0.1f, 0.05f);
  EXPECT_NEAR(scene.ego_agent_future.at({0, 0}), ego.at({20, ego_col::kVx}) * 0.1f, 0.1f);

  const Tensor& nb = scene.neighbor_agents_past;
  double previous = 0;
  int present = 0;
  for (int a = 0; a < kSceneNeighbors; ++a) {
    const double d = std::hypot(nb.at({a, 20, 0}), nb.at({a, 20, 1}));
    if (d == 0) continue;
    ++present;
    EXPECT_GE(d + 1e-4, previous) << "neighbours sorted by distance at t0";
    previous = d;
    const float one_hot = nb.at({a, 20, neighbor_col::kIsVehicle}) + nb.at({a, 20, neighbor_col::kIsPedestrian}) +
                          nb.at({a, 20, neighbor_col::kIsBicycle});
    EXPECT_EQ(one_hot, 1.0f);
    for (int t = 0; t < kScenePastFrames; ++t) EXPECT_GT(nb.at({a, t, neighbor_col::kLength}), 0.0f) << "padded past";
  }
  EXPECT_EQ(present, kSceneNeighbors);

  int lanes = 0;
  for (int l = 0; l < kSceneLanes; ++l) {
    float one_hot = 0;
    for (int c = lane_col::kGreen; c <= lane_col::kUnknown; ++c) one_hot += scene.lanes.at({l, 0, c});
    if (one_hot == 0) continue;
    ++lanes;
    EXPECT_EQ(one_hot, 1.0f);
    const float dx = scene.lanes.at({l, 1, 0}) - scene.lanes.at({l, 0, 0}),
                dy = scene.lanes.at({l, 1, 1}) - scene.lanes.at({l, 0, 1});
    EXPECT_NEAR(std::atan2(dy, dx), scene.lanes.at({l, 0, 2}), 1e-3) << "heading from consecutive points";
    EXPECT_EQ(scene.lanes.at({l, 49, 2}), scene.lanes.at({l, 48, 2})) << "last heading repeated";
  }
  EXPECT_GT(lanes, 0);
  EXPECT_NE(scene.route_lanes.at({0, 0, 0}), 0.0f) << "the ego's route is near the ego";
}

TEST(FeatureBuilder, HandBuiltWorldGivesExactFrames) {
  // One straight lane along +y given by its two end points only (both farther than 60 m: the
  // lane still counts, by its distance as a line); the ego drives north at 10 m/s, one agent
  // 20 m ahead of its centre, stopped, first seen at step 15.
  world::RoadMap map;
  world::Lane lane;
  lane.centerline = world::Polyline({{0, -100}, {0, 100}});
  map.lanes.push_back(lane);
  std::vector<world::AgentTrack> tracks(2);
  for (int t = 0; t < 101; ++t) {
    tracks[0].states.push_back({0, -50 + t * 1.0, M_PI / 2, 0, 10, 0, 0, 0, true});
    tracks[1].states.push_back({0, -10, M_PI / 2, 0, 0, 0, 0, 0, t >= 15});
  }
  tracks[1].type = world::AgentType::kPedestrian;
  const int route[] = {0};
  const Scene s = build_scene({&map, tracks, 0, 20, 0.0, route});
  EXPECT_FLOAT_EQ(s.ego_agent_past.at({0, 0}), -20.0f);  // 2 s back at 10 m/s, in the ego frame (x forward)
  EXPECT_NEAR(s.ego_agent_past.at({0, 1}), 0.0f, 1e-5);
  EXPECT_FLOAT_EQ(s.ego_agent_past.at({20, ego_col::kVx}), 10.0f);
  EXPECT_FLOAT_EQ(s.ego_agent_future.at({79, 0}), 80.0f);
  EXPECT_NEAR(s.neighbor_agents_past.at({0, 20, 0}), 21.461f, 1e-4);  // box centre vs rear axle
  EXPECT_FLOAT_EQ(s.neighbor_agents_past.at({0, 0, 0}), s.neighbor_agents_past.at({0, 20, 0}));  // padded from later
  EXPECT_EQ(s.neighbor_agents_past.at({0, 20, neighbor_col::kIsPedestrian}), 1.0f);
  EXPECT_NEAR(s.lanes.at({0, 0, 0}), -100.0 - (-30.0 - 1.461), 1e-3);  // lane start, 68.5 m behind
  EXPECT_NEAR(s.lanes.at({0, 0, 2}), 0.0f, 1e-6);
  EXPECT_EQ(s.lanes.at({0, 0, lane_col::kUnknown}), 1.0f);
  EXPECT_EQ(s.lanes.at({1, 0, lane_col::kUnknown}), 0.0f);  // only one lane exists
  EXPECT_NEAR(s.route_lanes.at({0, 49, 0}), 100.0 - (-30.0 - 1.461), 1e-3);
}

TEST(PairExtraction, PairsAreInTheAgentFrameAtT0) {
  world::AgentTrack track;
  for (int t = 0; t < 120; ++t) {  // a circle of radius 20 m at 5 m/s, counter-clockwise
    const double a = 0.25 * t * 0.1;
    track.states.push_back(
        {20 * std::sin(a) + 1000, -20 * std::cos(a) - 500, a, 5 * std::cos(a), 5 * std::sin(a), 0, 0, 0.25, true});
  }
  const auto pairs = world::extract_pairs(track, PairSource::kWaymo, 10);
  ASSERT_EQ(pairs.size(), 3u);  // t0 = 19, 29, 39 (t0 + 80 < 120)
  const TrajectoryPair& p = pairs[0];
  EXPECT_NEAR(p.history_at(19, 0), 0.0f, 1e-4);
  EXPECT_NEAR(p.history_at(19, 2), 0.0f, 1e-6);
  EXPECT_NEAR(p.history_at(0, 3), 5.0f, 1e-4);
  EXPECT_NEAR(p.history_at(0, 4), 0.25f, 1e-6);
  EXPECT_GT(p.future_at(79, 1), 0.0f) << "turning left means +y";
  EXPECT_NEAR(p.future_at(79, 2), 0.25 * 8.0, 1e-3);  // 8 s at 0.25 rad/s
  MotionStatistics s;
  s.add(p, {});
  EXPECT_EQ(s.transitions[static_cast<size_t>(MotionType::kLeftTurn)][static_cast<size_t>(MotionType::kLeftTurn)], 1);
}

TEST(SyntheticWorld, StylesHaveTheirOwnCharacter) {
  const auto nuplan = world::generate_world(DatasetStyle::kNuplan, 1, 0);
  const auto waymo = world::generate_world(DatasetStyle::kWaymo, 1, 0);
  const auto lyft = world::generate_world(DatasetStyle::kLyft, 1, 0);
  EXPECT_DOUBLE_EQ(nuplan.dt, 0.1);  // 20 Hz native, resampled
  EXPECT_EQ(nuplan.steps(), 102);    // 203 native steps → every 2nd
  EXPECT_EQ(waymo.steps(), 201);
  EXPECT_EQ(lyft.steps(), 251);
  EXPECT_GT(nuplan.map.lanes[0].centerline.points()[0].y(), 3e6);  // UTM-sized
  EXPECT_LT(waymo.map.lanes[0].centerline.points()[0].x(), -4000);
  const auto ego_pair = ego_pair_from_scene(world::generate_scene(DatasetStyle::kNuplan, 1, 0));
  EXPECT_EQ(ego_pair.source, PairSource::kNuplan);
  EXPECT_EQ(ego_pair.history_at(19, 0), 0.0f);
}

TEST(SyntheticWorld, AllFourMotionTypesAndTurnsRarerThanForward) {
  for (DatasetStyle style : {DatasetStyle::kNuplan, DatasetStyle::kWaymo, DatasetStyle::kLyft}) {
    MotionStatistics s;
    if (style == DatasetStyle::kNuplan) {
      for (uint64_t i = 0; i < 300; ++i) s.add(ego_pair_from_scene(world::generate_scene(style, 11, i)), {});
    } else {
      for (uint64_t w = 0; w < 40; ++w)
        for (const TrajectoryPair& p : world::generate_pairs(style, 11, w)) s.add(p, {});
    }
    SCOPED_TRACE(static_cast<int>(style));
    for (MotionType m : kAllMotionTypes) EXPECT_GT(s.history[static_cast<size_t>(m)], 0) << motion_type_name(m);
    EXPECT_LT(s.history_share(MotionType::kLeftTurn), s.history_share(MotionType::kForward));
    EXPECT_LT(s.history_share(MotionType::kRightTurn), s.history_share(MotionType::kForward));
  }
}

// The junction rules of the traffic simulation act: over a few worlds of each kind, vehicles stop
// at red lights, at all-way stops, give way, stop for pedestrians, change lanes and turn both ways.
world::TrafficEvents events_of(world::Layout layout, bool signalized, int worlds) {
  world::TrafficEvents sum;
  for (int w = 0; w < worlds; ++w) {
    Rng rng(5, static_cast<uint64_t>(w));
    world::RoadLayoutConfig layout_config;
    layout_config.layout = layout;
    layout_config.signalized = signalized;
    world::TrafficConfig traffic;
    traffic.steps = 200;
    world::TrafficEvents e;
    world::simulate_traffic(world::build_road_map(layout_config, rng), traffic, rng, &e);
    sum.red_light_stops += e.red_light_stops;
    sum.stop_sign_stops += e.stop_sign_stops;
    sum.give_way_waits += e.give_way_waits;
    sum.crosswalk_stops += e.crosswalk_stops;
    sum.queue_stops += e.queue_stops;
    sum.lane_changes += e.lane_changes;
    sum.left_turns += e.left_turns;
    sum.right_turns += e.right_turns;
    sum.straight_crossings += e.straight_crossings;
  }
  std::printf(
      "layout %d signalized %d: red %d, stop sign %d, give way %d, crosswalk %d, queue %d, lane changes %d, "
      "left %d, right %d, straight %d\n",
      static_cast<int>(layout), signalized, sum.red_light_stops, sum.stop_sign_stops, sum.give_way_waits,
      sum.crosswalk_stops, sum.queue_stops, sum.lane_changes, sum.left_turns, sum.right_turns, sum.straight_crossings);
  return sum;
}

TEST(TrafficSimulation, JunctionRulesReallyAct) {
  const auto signalized = events_of(world::Layout::kFourWay, true, 4);
  EXPECT_GT(signalized.red_light_stops, 0);
  EXPECT_GT(signalized.give_way_waits, 0) << "left turns give way to oncoming traffic";
  EXPECT_GT(signalized.crosswalk_stops, 0);
  EXPECT_GT(signalized.lane_changes, 0);
  EXPECT_GT(signalized.left_turns, 0);
  EXPECT_GT(signalized.right_turns, 0);
  EXPECT_EQ(signalized.stop_sign_stops, 0) << "no all-way stop at a signalised junction";
  const auto all_way_stop = events_of(world::Layout::kFourWay, false, 4);
  EXPECT_GT(all_way_stop.stop_sign_stops, 0);
  EXPECT_GT(all_way_stop.give_way_waits, 0) << "the later arrival waits";
  EXPECT_EQ(all_way_stop.red_light_stops, 0) << "no lights";
}

}  // namespace
}  // namespace up
