// Pair extraction from recorded tracks against a hand-built track with a known answer: a vehicle
// on a circle of radius v/ω (speed v, yaw rate ω) seen from its frame at t0 is at
// (r sin ωτ, r (1 - cos ωτ)) with relative heading ωτ; plus the skip rules and their counts.
#include "storage/importers/recorded_pairs.h"

#include <gtest/gtest.h>

#include <cmath>

namespace up::storage {
namespace {

constexpr double kSpeed = 8.0, kYawRate = 0.3, kHeading0 = 2.9;  // heading wraps past π
constexpr double kX0 = 1000.0, kY0 = -250.0;

// A circular track at 10 Hz with `steps` states; world pose at τ = 0 is (kX0, kY0, kHeading0).
RecordedLog circle_log(int steps, double step_s = 0.1) {
  RecordedLog log;
  log.name = "circle";
  RecordedTrack track{42, RecordedAgentType::kVehicle, false, {}};
  const double r = kSpeed / kYawRate;
  for (int k = 0; k < steps; ++k) {
    const double t = k * step_s, h = kHeading0 + kYawRate * t;
    log.timestamps_s.push_back(t);
    track.states.push_back({kX0 + r * (std::sin(h) - std::sin(kHeading0)),
                            kY0 - r * (std::cos(h) - std::cos(kHeading0)), std::remainder(h, 2 * M_PI),
                            kSpeed * std::cos(h), kSpeed * std::sin(h), true});
  }
  log.tracks.push_back(track);
  return log;
}

TEST(RecordedPairs, CircleSeenFromTheAgentFrameAtT0) {
  const RecordedLog log = circle_log(130);
  const int t0 = 25;
  const TrajectoryPair p = recorded_pair_at(log, log.tracks[0], t0, PairSource::kLyft, 0.01);
  const double r = kSpeed / kYawRate;
  auto expect_pose = [&](double tau, const float* row) {
    EXPECT_NEAR(row[0], r * std::sin(kYawRate * tau), 2e-4) << tau;
    EXPECT_NEAR(row[1], r * (1 - std::cos(kYawRate * tau)), 2e-4) << tau;
    EXPECT_NEAR(row[2], kYawRate * tau, 1e-5) << tau;
  };
  for (int k = 0; k < kHistorySteps; ++k) {
    const float* row = p.history.data() + k * kHistoryFeatures;
    expect_pose(0.1 * (k - 19), row);
    EXPECT_NEAR(row[3], kSpeed, 1e-5);
    EXPECT_NEAR(row[4], kYawRate, 1e-4);  // heading differences, across the ±π wrap
  }
  for (int k = 0; k < kFutureSteps; ++k) expect_pose(0.1 * (k + 1), p.future.data() + k * kFutureFeatures);
  EXPECT_EQ(p.history_at(19, 0), 0.0f);
  EXPECT_EQ(p.source, PairSource::kLyft);
}

TEST(RecordedPairs, FirstRowYawRateUsesAForwardDifferenceAtTheLogStart) {
  const RecordedLog log = circle_log(100);
  const TrajectoryPair p = recorded_pair_at(log, log.tracks[0], 19, PairSource::kWaymo, 0.01);
  EXPECT_NEAR(p.history_at(0, 4), kYawRate, 1e-4);
}

TEST(RecordedPairs, EveryWindowWithStrideAndSkipsCountedByReason) {
  RecordedLog log = circle_log(130);
  RecordedTrack pedestrian = log.tracks[0];
  pedestrian.type = RecordedAgentType::kPedestrian;
  log.tracks.push_back(pedestrian);
  log.tracks[0].states[60].valid = false;  // inside windows t0 = 19..79 whose span holds step 60
  std::vector<TrajectoryPair> pairs;
  PairCounts counts;
  extract_recorded_pairs(log, PairSource::kWaymo, {}, pairs, counts);
  // t0 runs 19..49 (t0 + 80 < 130): 31 windows; those with t0 - 19 <= 60 <= t0 + 80, all 31, are skipped.
  EXPECT_EQ(counts.tracks, 2);
  EXPECT_EQ(counts.non_vehicle_tracks, 1);
  EXPECT_EQ(counts.windows, 31);
  EXPECT_EQ(counts.skipped_invalid, 31);
  EXPECT_EQ(counts.pairs, 0);

  log.tracks[0].states[60].valid = true;
  log.tracks[0].states[5].valid = false;  // only windows with t0 - 19 <= 5, i.e. t0 <= 24
  pairs.clear();
  counts = {};
  extract_recorded_pairs(log, PairSource::kWaymo, {.stride = 5}, pairs, counts);
  EXPECT_EQ(counts.windows, 7);  // t0 = 19, 24, ..., 49
  EXPECT_EQ(counts.skipped_invalid, 2);
  EXPECT_EQ(counts.pairs, 5);
  ASSERT_EQ(pairs.size(), 5u);
}

TEST(RecordedPairs, StepsOffTheTenHertzGridAndShortLogsAreSkipped) {
  RecordedLog log = circle_log(101);
  log.timestamps_s[50] += 0.05;  // steps 49->50 and 50->51 are 0.15 s and 0.05 s
  std::vector<TrajectoryPair> pairs;
  PairCounts counts;
  extract_recorded_pairs(log, PairSource::kLyft, {}, pairs, counts);
  EXPECT_EQ(counts.windows, 2);
  EXPECT_EQ(counts.skipped_off_grid, 2);
  EXPECT_TRUE(pairs.empty());

  const RecordedLog twenty_hz = circle_log(200, 0.05);
  counts = {};
  extract_recorded_pairs(twenty_hz, PairSource::kLyft, {}, pairs, counts);
  EXPECT_EQ(counts.skipped_off_grid, counts.windows);

  const RecordedLog short_log = circle_log(91);
  counts = {};
  extract_recorded_pairs(short_log, PairSource::kWaymo, {}, pairs, counts);
  EXPECT_EQ(counts.short_tracks, 1);
  EXPECT_EQ(counts.windows, 0);
}

TEST(RecordedPairs, ExtractionIsDeterministic) {
  const RecordedLog log = circle_log(150);
  std::vector<TrajectoryPair> a, b;
  PairCounts ca, cb;
  extract_recorded_pairs(log, PairSource::kWaymo, {}, a, ca);
  extract_recorded_pairs(log, PairSource::kWaymo, {}, b, cb);
  ASSERT_EQ(a.size(), 51u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].history, b[i].history);
    EXPECT_EQ(a[i].future, b[i].future);
  }
}

}  // namespace
}  // namespace up::storage
