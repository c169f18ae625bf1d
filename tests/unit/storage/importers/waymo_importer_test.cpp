// Waymo Open Motion importer: CRC-32C and TFRecord framing, Scenario decoding against the decoded
// facts of the real test file (ref/datasets.md §5.1), and bad input (truncation, both CRCs, a bad
// protobuf, inconsistent fields): clear errors naming file, record and offset or field.
#include "storage/importers/crc32c.h"
#include "storage/importers/recorded_pairs.h"
#include "storage/importers/tfrecord_reader.h"
#include "storage/importers/tfrecord_writer.h"
#include "storage/importers/waymo_reader.h"
#include "storage/importers/waymo_scenario.pb.h"
#include "tests/common/real_datasets.h"
#include "tests/common/scratch_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

namespace up::storage {
namespace {

using testing::expect_error_naming;
namespace wod = waymo::open_dataset;

std::span<const uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

// A scenario of `steps` steps at 0.1 s with one vehicle (the SDC) driving straight along +x.
wod::Scenario small_scenario(int steps) {
  wod::Scenario s;
  s.set_scenario_id("unit");
  s.set_current_time_index(10);
  s.set_sdc_track_index(0);
  wod::Track* t = s.add_tracks();
  t->set_id(7);
  t->set_object_type(wod::Track::TYPE_VEHICLE);
  for (int j = 0; j < steps; ++j) {
    s.add_timestamps_seconds(0.1 * j);
    wod::ObjectState* st = t->add_states();
    st->set_center_x(10.0 + j);
    st->set_center_y(-3.0);
    st->set_velocity_x(10.0f);
    st->set_valid(true);
  }
  return s;
}

std::string serialized(const wod::Scenario& s) { return s.SerializeAsString(); }

TEST(Crc32c, MatchesTheCheckValueAndTheTfRecordMask) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32c(bytes_of(check)), 0xE3069283u);
  const uint32_t crc = 0xE3069283u;
  EXPECT_EQ(masked_crc32c(bytes_of(check)), ((crc >> 15) | (crc << 17)) + 0xA282EAD8u);
}

// Bit by bit, straight from the definition: reflected polynomial 0x82F63B78, inverted in and out.
uint32_t bitwise_crc32c(std::span<const uint8_t> bytes) {
  uint32_t crc = 0xFFFFFFFFu;
  for (uint8_t b : bytes) {
    crc ^= b;
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ ((crc & 1u) ? 0x82F63B78u : 0u);
  }
  return crc ^ 0xFFFFFFFFu;
}

TEST(Crc32c, EqualsTheDefinitionForEveryLengthAndAlignment) {
  std::vector<uint8_t> data(1200 + 64);
  uint32_t state = 12345;
  for (uint8_t& byte : data) byte = static_cast<uint8_t>((state = state * 1664525u + 1013904223u) >> 24);
  for (size_t offset : {0, 1, 3, 8, 13, 32, 63})
    for (size_t length = 0; length <= 1200; ++length) {
      const std::span<const uint8_t> piece(data.data() + offset, length);
      ASSERT_EQ(crc32c(piece), bitwise_crc32c(piece)) << "offset " << offset << " length " << length;
    }
}

TEST(TfRecord, ReadsConcatenatedRecordsAndStopsCleanly) {
  const std::string a = "first", b = "second record";
  TfRecordReader reader(frame_tfrecord(bytes_of(a)) + frame_tfrecord(bytes_of(b)), "mem.tfrecord");
  std::vector<uint8_t> data;
  ASSERT_TRUE(reader.next(data));
  EXPECT_EQ(std::string(data.begin(), data.end()), a);
  ASSERT_TRUE(reader.next(data));
  EXPECT_EQ(std::string(data.begin(), data.end()), b);
  EXPECT_EQ(reader.record_index(), 1);
  EXPECT_FALSE(reader.next(data));
}

TEST(TfRecord, TruncatedRecordNamesFileRecordAndOffset) {
  const std::string first = frame_tfrecord(bytes_of(std::string("ok")));
  const std::string second = frame_tfrecord(bytes_of(std::string("cut short")));
  TfRecordReader reader(first + second.substr(0, second.size() - 3), "cut.tfrecord");
  std::vector<uint8_t> data;
  ASSERT_TRUE(reader.next(data));
  expect_error_naming([&] { reader.next(data); },
                      {"cut.tfrecord", "record 1", "offset " + std::to_string(first.size()), "truncated record"});
  TfRecordReader header_only(first.substr(0, 7), "h.tfrecord");
  expect_error_naming([&] { header_only.next(data); }, {"h.tfrecord", "record 0 at offset 0", "truncated header"});
}

TEST(TfRecord, BothChecksumsAreVerified) {
  std::string framed = frame_tfrecord(bytes_of(std::string("payload")));
  std::string bad_data = framed;
  bad_data[13] ^= 0x01;  // a data byte
  std::vector<uint8_t> data;
  TfRecordReader r1(bad_data, "d.tfrecord");
  expect_error_naming([&] { r1.next(data); }, {"d.tfrecord", "record 0 at offset 0", "data CRC mismatch"});
  std::string bad_length = framed;
  bad_length[0] ^= 0x01;  // the length, so its CRC no longer matches
  TfRecordReader r2(bad_length, "l.tfrecord");
  expect_error_naming([&] { r2.next(data); }, {"l.tfrecord", "record 0", "length CRC mismatch"});
  std::string bad_footer = framed;
  bad_footer.back() ^= 0x01;
  TfRecordReader r3(bad_footer, "f.tfrecord");
  expect_error_naming([&] { r3.next(data); }, {"data CRC mismatch"});
}

TEST(WaymoScenario, BadProtobufAndInconsistentFieldsAreClearErrors) {
  const std::string garbage(64, '\xff');
  expect_error_naming([&] { decode_waymo_scenario(bytes_of(garbage), "g.tfrecord: record 0"); },
                      {"g.tfrecord: record 0", "not a valid Scenario protobuf"});
  wod::Scenario short_track = small_scenario(12);
  short_track.mutable_tracks(0)->mutable_states()->RemoveLast();
  expect_error_naming([&] { decode_waymo_scenario(bytes_of(serialized(short_track)), "s: record 2"); },
                      {"s: record 2", "tracks[0]", "11 states for 12 timestamps"});
  wod::Scenario bad_sdc = small_scenario(12);
  bad_sdc.set_sdc_track_index(5);
  expect_error_naming([&] { decode_waymo_scenario(bytes_of(serialized(bad_sdc)), "x"); },
                      {"sdc_track_index", "out of range"});
  wod::Scenario bad_predict = small_scenario(12);
  bad_predict.add_tracks_to_predict()->set_track_index(-1);
  expect_error_naming([&] { decode_waymo_scenario(bytes_of(serialized(bad_predict)), "x"); }, {"tracks_to_predict[0]"});
  wod::Scenario nan_state = small_scenario(12);
  nan_state.mutable_tracks(0)->mutable_states(3)->set_heading(std::nanf(""));
  expect_error_naming([&] { decode_waymo_scenario(bytes_of(serialized(nan_state)), "x"); },
                      {"tracks[0]: states[3]", "non-finite"});
}

TEST(WaymoScenario, InvalidStatesKeepOnlyTheirFlag) {
  wod::Scenario s = small_scenario(12);
  wod::ObjectState* st = s.mutable_tracks(0)->mutable_states(4);
  st->Clear();
  st->set_center_z(5.0);  // as most invalid states in real files
  const WaymoScenario w = decode_waymo_scenario(bytes_of(serialized(s)), "x");
  EXPECT_FALSE(w.log.tracks[0].states[4].valid);
  EXPECT_TRUE(w.log.tracks[0].states[5].valid);
  EXPECT_TRUE(w.log.tracks[0].is_ego);
  EXPECT_EQ(w.log.tracks[0].id, 7);
}

TEST(WaymoScenario, WrittenFileImportsToTheExpectedPairs) {
  const std::filesystem::path file = testing::scratch_dir() / "two.tfrecord";
  {
    std::ofstream out(file, std::ios::binary);
    out << frame_tfrecord(bytes_of(serialized(small_scenario(100))))
        << frame_tfrecord(bytes_of(serialized(small_scenario(91))));
  }
  std::vector<TrajectoryPair> pairs;
  PairCounts counts;
  const int64_t records = read_waymo_file(
      file, [&](const WaymoScenario& s) { extract_recorded_pairs(s.log, PairSource::kWaymo, {}, pairs, counts); });
  EXPECT_EQ(records, 2);
  ASSERT_EQ(pairs.size(), 1u);  // 100 steps give one window; 91 steps (the WOMD training split) none
  EXPECT_EQ(counts.short_tracks, 1);
  EXPECT_EQ(pairs[0].source, PairSource::kWaymo);
  EXPECT_NEAR(pairs[0].history_at(0, 0), -19.0f, 1e-4);  // 1 m per step, 19 steps before t0
  EXPECT_NEAR(pairs[0].history_at(19, 3), 10.0f, 1e-6);  // speed from velocity_x
  EXPECT_NEAR(pairs[0].future_at(79, 0), 80.0f, 1e-4);
}

TEST(WaymoRealFile, MatchesTheDecodedFacts) {
  UP_REAL_DATASET_OR_SKIP(path, "waymo/motion_data_one_scenario.tfrecord");
  std::vector<WaymoScenario> scenarios;
  EXPECT_EQ(read_waymo_file(path, [&](const WaymoScenario& s) { scenarios.push_back(s); }), 1);
  ASSERT_EQ(scenarios.size(), 1u);
  const WaymoScenario& s = scenarios[0];
  EXPECT_EQ(s.scenario_id, "637f20cafde22ff8");
  ASSERT_EQ(s.log.timestamps_s.size(), 91u);
  EXPECT_DOUBLE_EQ(s.log.timestamps_s[0], 0.0);
  EXPECT_NEAR(s.log.timestamps_s[1], 0.10002, 1e-9);
  EXPECT_NEAR(s.log.timestamps_s[90], 9.00004, 1e-6);
  EXPECT_EQ(s.current_time_index, 10);
  ASSERT_EQ(s.log.tracks.size(), 83u);
  int types[4] = {}, states = 0, valid = 0;
  int64_t min_id = 1 << 30, max_id = 0;
  for (const RecordedTrack& t : s.log.tracks) {
    ++types[static_cast<int>(t.type)];
    min_id = std::min(min_id, t.id);
    max_id = std::max(max_id, t.id);
    for (const RecordedState& st : t.states) {
      ++states;
      valid += st.valid;
    }
  }
  EXPECT_EQ(types[0], 70);
  EXPECT_EQ(types[1], 10);
  EXPECT_EQ(types[2], 3);
  EXPECT_EQ(min_id, 1580);
  EXPECT_EQ(max_id, 2406);
  EXPECT_EQ(states, 7553);
  EXPECT_EQ(valid, 4596);
  EXPECT_EQ(s.sdc_track_index, 82);
  const RecordedTrack& ego = s.log.tracks[82];
  EXPECT_TRUE(ego.is_ego);
  EXPECT_EQ(ego.id, 2406);
  EXPECT_EQ(ego.type, RecordedAgentType::kVehicle);
  EXPECT_NEAR(ego.states[10].x, -7785.92, 0.01);
  EXPECT_NEAR(ego.states[10].y, -6683.41, 0.01);
  EXPECT_NEAR(ego.states[10].heading, -1.5458, 1e-4);
  EXPECT_EQ(s.tracks_to_predict, (std::vector<int>{72, 43, 42}));
}

TEST(WaymoRealFile, HeaderBytesAndSingleRecordFraming) {
  UP_REAL_DATASET_OR_SKIP(path, "waymo/motion_data_one_scenario.tfrecord");
  TfRecordReader reader(path);
  std::vector<uint8_t> data;
  ASSERT_TRUE(reader.next(data));
  EXPECT_EQ(data.size(), 952947u);
  EXPECT_EQ(masked_crc32c(data), 0x82B6FE07u);
  EXPECT_FALSE(reader.next(data));
}

}  // namespace
}  // namespace up::storage
