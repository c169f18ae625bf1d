// The closed-loop scenarios come from the synthetic world (core/world/scenario_search.h): every
// type is found, its situation really is in the expert's drive, the map is the world's own map
// with a drivable junction, the expert never touches another track, and the seed decides all.
#include "core/simulation/metrics/map_metrics.h"
#include "core/simulation/scenario/scenario_catalog.h"
#include "core/world/closed_loop_world.h"
#include "core/world/scenario_search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace up::sim {
namespace {

const VehicleParameters kVehicle{};

bool route_has_turn(const Scenario& s, world::Lane::Turn turn) {
  return std::any_of(s.route_lanes.begin(), s.route_lanes.end(), [&](int id) {
    const world::Lane& lane = s.map.world().lanes[static_cast<size_t>(id)];
    return lane.is_connector && lane.turn == turn;
  });
}

double speed_at(const Scenario& s, int frame) { return std::abs(s.expert[static_cast<size_t>(frame)].velocity); }

TEST(ClosedLoopScenarios, EveryTypeIsFoundInTheWorldAndIsWhatItsNameSays) {
  ASSERT_EQ(scenario_types().size(), 13u);
  for (const std::string& type : scenario_types())
    for (uint64_t seed : {1u, 2u}) {
      const Scenario s = make_scenario(type, seed);
      SCOPED_TRACE(s.name);
      EXPECT_EQ(s.num_frames(), world::kClosedLoopFrames);
      EXPECT_EQ(s.start_frame(), 20);
      EXPECT_EQ(s.simulation_steps, 150);
      const int t0 = s.start_frame();
      if (type == "starting_left_turn") {
        EXPECT_TRUE(route_has_turn(s, world::Lane::Turn::kLeft));
      } else if (type == "starting_right_turn") {
        EXPECT_TRUE(route_has_turn(s, world::Lane::Turn::kRight));
      } else if (type == "stationary_in_traffic") {
        EXPECT_LT(speed_at(s, t0 + 50), 0.3);
      } else if (type == "high_magnitude_speed") {
        EXPECT_GE(speed_at(s, t0), 12.0);
      } else if (type == "low_magnitude_speed") {
        EXPECT_LT(speed_at(s, t0), 3.0);
      }
      if (type == "stopping_with_lead") {
        EXPECT_GT(speed_at(s, t0), 3.0);
        double slowest = 1e9;
        for (int f = t0; f <= t0 + 100; ++f) slowest = std::min(slowest, speed_at(s, f));
        EXPECT_LT(slowest, 0.3);
      }
      // The expert's (the simulator's vehicle's) box touches no agent while simulated.
      for (int f = t0; f <= s.end_frame(); ++f) {
        const OrientedBox ego = ego_box(s.expert[static_cast<size_t>(f)].rear_axle, kVehicle);
        for (const AgentTrack& a : s.agents)
          if (a.states[static_cast<size_t>(f)].present) {
            ASSERT_FALSE(boxes_intersect(ego, a.states[static_cast<size_t>(f)].box))
                << "frame " << f << " agent " << a.id;
          }
      }
    }
}

TEST(ClosedLoopScenarios, TheMapIsTheWorldsWithTheJunctionDrivable) {
  const Scenario s = make_scenario("starting_left_turn", 3);
  const world::RoadMap& w = s.map.world();
  ASSERT_EQ(s.map.lanes().size(), w.lanes.size());
  for (const Lane& lane : s.map.lanes()) {
    const world::Lane& source = w.lanes[static_cast<size_t>(lane.id)];
    EXPECT_EQ(lane.speed_limit, source.speed_limit);
    EXPECT_EQ(lane.successors, source.successors);
    EXPECT_EQ(lane.traffic_light, source.signal);
    EXPECT_NEAR(lane.baseline.length(), source.centerline.length(), 1e-9);
    // Every connector strip is drivable; 3 m beyond a road lane's edge is not (there is no
    // neighbour on that side and no connector nearby in the middle of a long lane).
    if (lane.is_connector) {
      for (double f : {0.0, 0.25, 0.5, 0.75, 1.0})
        EXPECT_EQ(s.map.distance_to_drivable_area(lane.baseline.pose_at(f * lane.baseline.length()).position()), 0.0);
    } else if (source.right < 0 && lane.baseline.length() > 40.0) {
      const Pose mid = lane.baseline.pose_at(0.5 * lane.baseline.length());
      const Vec2 outside =
          mid.position() + (0.5 * lane.width + 3.0) * Vec2{std::sin(mid.heading), -std::cos(mid.heading)};
      EXPECT_NEAR(s.map.distance_to_drivable_area(outside), 3.0, 0.05) << "lane " << lane.id;
    }
  }
  ASSERT_EQ(s.map.drivable_polygons().size(), 1u);  // the junction
  // The route is one successor-linked chain of world lanes (validate_scenario checks the links).
  EXPECT_NO_THROW(validate_scenario(s));
}

TEST(ClosedLoopScenarios, TheSeedDecidesTheScenario) {
  const Scenario a = make_scenario("changing_lane", 9), b = make_scenario("changing_lane", 9);
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (size_t f = 0; f < a.expert.size(); ++f) EXPECT_EQ(a.expert[f].rear_axle.x, b.expert[f].rear_axle.x);
  EXPECT_EQ(a.traffic_lights.size(), b.traffic_lights.size());
  const Scenario c = make_scenario("changing_lane", 10);
  EXPECT_NE(c.expert[100].rear_axle.x, a.expert[100].rear_axle.x);
}

TEST(ClosedLoopScenarios, AnUnknownTypeIsAClearError) {
  try {
    make_scenario("traversing_pickup_dropoff", 1);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown scenario type 'traversing_pickup_dropoff'"), std::string::npos)
        << e.what();
  }
}

TEST(LaneChain, FollowsTheLoggedRoadblocksThenGoesStraightToTheMapsEnd) {
  const world::ClosedLoopWorld w = world::generate_closed_loop_world(5, 0);
  int checked = 0;
  for (const world::AgentTrack& t : w.log.tracks) {
    if (t.type != world::AgentType::kVehicle || t.lanes[20] < 0) continue;
    const std::vector<int> chain = world::lane_chain(w.log.map, t, 20);
    ASSERT_FALSE(chain.empty());
    EXPECT_EQ(chain.front(), t.lanes[20]);
    for (size_t k = 0; k + 1 < chain.size(); ++k) {
      const auto& next = w.log.map.lanes[static_cast<size_t>(chain[k])].successors;
      EXPECT_NE(std::find(next.begin(), next.end(), chain[k + 1]), next.end());
    }
    EXPECT_TRUE(w.log.map.lanes[static_cast<size_t>(chain.back())].successors.empty());
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

}  // namespace
}  // namespace up::sim
