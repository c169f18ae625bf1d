// Lyft Level 5 importer: zarr v2 metadata and blosc chunks, the packed record layouts against the
// decoded facts of the real test scene (ref/datasets.md §5.2), the RecordedLog it becomes, a zarr the
// test writes itself with a known answer, and bad input on that written zarr (missing .zarray,
// wrong dtype or shape, bad or missing chunks, out-of-range intervals): clear errors naming the
// file and the record or field, never a crash. Only the real-file tests skip without ../shared.
#include "storage/atomic_file.h"
#include "storage/file_bytes.h"
#include "storage/importers/lyft_reader.h"
#include "storage/importers/recorded_pairs.h"
#include "tests/common/lyft_zarr_writer.h"
#include "tests/common/real_datasets.h"
#include "tests/common/scratch_dir.h"

#include <blosc.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <set>

namespace up::storage {
namespace {

namespace fs = std::filesystem;
using testing::expect_error_naming;

constexpr const char* kScene = "lyft/single_scene.zarr";

// The straight-drive zarr of lyft_zarr_writer.h, freshly written into this test's scratch dir.
fs::path written_zarr() {
  const fs::path dir = testing::scratch_dir() / "scene.zarr";
  testing::write_straight_drive_zarr(dir);
  return dir;
}

void write_text(const fs::path& path, const std::string& text) {
  write_file_atomically(path, std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

nlohmann::json read_json(const fs::path& path) {
  const std::vector<uint8_t> bytes = read_file_bytes(path);
  return nlohmann::json::parse(bytes.begin(), bytes.end());
}

TEST(LyftRecords, DtypesHaveTheDocumentedRecordSizes) {
  auto bytes = [](std::span<const ZarrField> fields) {
    int64_t n = 0;
    for (const ZarrField& f : fields) n += zarr_field_bytes(f);
    return n;
  };
  EXPECT_EQ(bytes(lyft_scene_dtype()), 96);
  EXPECT_EQ(bytes(lyft_frame_dtype()), 136);
  EXPECT_EQ(bytes(lyft_agent_dtype()), 116);
}

TEST(LyftRealFile, ScenesFramesAndAgentsMatchTheDecodedFacts) {
  UP_REAL_DATASET_OR_SKIP(zarr, kScene);
  LyftZarr lyft(zarr);
  ASSERT_EQ(lyft.scenes().size(), 1u);
  const LyftScene& scene = lyft.scenes()[0];
  EXPECT_EQ(scene.frame_begin, 0);
  EXPECT_EQ(scene.frame_end, 248);
  EXPECT_EQ(scene.host, "host-a101");
  EXPECT_EQ(scene.start_time_ns, 1571846863319362048);
  EXPECT_EQ(scene.end_time_ns - scene.start_time_ns, 25'000'000'000);

  const std::vector<LyftFrame> frames = lyft.frames(0, 248);
  EXPECT_EQ(frames[0].timestamp_ns, 1571846881502692276);
  EXPECT_EQ(frames[1].timestamp_ns - frames[0].timestamp_ns, 99'963'410);
  EXPECT_EQ(frames[0].agent_begin, 0);
  EXPECT_EQ(frames[0].agent_end, 87);
  EXPECT_EQ(frames[0].traffic_light_end, 24);
  EXPECT_NEAR(frames[0].ego_translation[0], -664.10, 0.005);
  EXPECT_NEAR(frames[0].ego_translation[1], 1069.47, 0.005);
  EXPECT_NEAR(frames[0].ego_translation[2], 271.47, 0.005);
  EXPECT_NEAR(frames[0].ego_rotation[0], -0.657, 5e-4);
  EXPECT_NEAR(frames[0].ego_rotation[1], -0.754, 5e-4);
  EXPECT_NEAR(frames[0].ego_rotation[3], 0.754, 5e-4);
  EXPECT_EQ(frames[247].agent_begin, 20668);
  EXPECT_EQ(frames[247].agent_end, 20802);
  EXPECT_EQ(frames[247].traffic_light_begin, 3210);
  EXPECT_EQ(frames[247].traffic_light_end, 3216);
  for (size_t k = 1; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].agent_begin, frames[k - 1].agent_end);  // contiguous intervals
    const int64_t step = frames[k].timestamp_ns - frames[k - 1].timestamp_ns;
    EXPECT_GE(step, 99'340'000);  // about 10 Hz: 99.34-100.27 ms
    EXPECT_LE(step, 100'270'000);
  }

  const std::vector<LyftAgent> agents = lyft.agents(0, 20802);  // crosses into the padded chunk 1
  const LyftAgent& a = agents[0];
  EXPECT_NEAR(a.centroid[0], -655.03, 0.005);
  EXPECT_NEAR(a.centroid[1], 1059.15, 0.005);
  EXPECT_NEAR(a.extent[0], 4.753, 5e-4);
  EXPECT_NEAR(a.extent[1], 1.904, 5e-4);
  EXPECT_NEAR(a.extent[2], 1.741, 5e-4);
  EXPECT_NEAR(a.yaw, 2.269, 5e-4);
  EXPECT_EQ(a.velocity[0], 0.0f);
  EXPECT_EQ(a.track_id, 1u);
  EXPECT_EQ(a.label_probabilities[3], 1.0f);
  std::set<uint64_t> ids;
  int argmax_counts[kLyftLabelCount] = {};
  for (const LyftAgent& agent : agents) {
    ids.insert(agent.track_id);
    const auto& p = agent.label_probabilities;
    ++argmax_counts[std::max_element(p.begin(), p.end()) - p.begin()];
  }
  EXPECT_EQ(ids.size(), 1653u);
  EXPECT_EQ(*ids.begin(), 1u);
  EXPECT_EQ(*ids.rbegin(), 1653u);
  EXPECT_EQ(argmax_counts[1], 14666);  // UNKNOWN
  EXPECT_EQ(argmax_counts[3], 5749);   // CAR
  EXPECT_EQ(argmax_counts[14], 309);   // PEDESTRIAN
  EXPECT_EQ(argmax_counts[12], 78);    // CYCLIST
}

TEST(LyftRealFile, SceneBecomesARecordedLogWithTheEgoFirst) {
  UP_REAL_DATASET_OR_SKIP(zarr, kScene);
  LyftZarr lyft(zarr);
  const RecordedLog log = lyft.recorded_scene(0);
  ASSERT_EQ(log.timestamps_s.size(), 248u);
  EXPECT_NEAR(log.timestamps_s[247], 24.70, 0.005);
  ASSERT_EQ(log.tracks.size(), 1654u);  // ego + 1,653 agent tracks
  const RecordedTrack& ego = log.tracks[0];
  EXPECT_TRUE(ego.is_ego);
  EXPECT_EQ(ego.type, RecordedAgentType::kVehicle);
  EXPECT_NEAR(ego.states[0].heading, 2.288, 5e-4);
  // Central-difference velocity of the ego at frame 1.
  const double dt = log.timestamps_s[2] - log.timestamps_s[0];
  EXPECT_NEAR(ego.states[1].vx, (ego.states[2].x - ego.states[0].x) / dt, 1e-9);
  int64_t observed = 0;
  for (size_t i = 1; i < log.tracks.size(); ++i)
    for (const RecordedState& s : log.tracks[i].states) observed += s.valid;
  EXPECT_EQ(observed, 20802);  // every agent record lands in exactly one track state

  std::vector<TrajectoryPair> ego_pairs;
  PairCounts counts;
  RecordedLog ego_only = log;
  ego_only.tracks.resize(1);
  extract_recorded_pairs(ego_only, PairSource::kLyft, {}, ego_pairs, counts);
  EXPECT_EQ(counts.pairs, 248 - 99);  // valid at every frame, all steps on the 10 Hz grid
  EXPECT_EQ(counts.skipped_off_grid, 0);
}

TEST(LyftWrittenFile, StraightDriveImportsToTheKnownLogAndPairs) {
  LyftZarr lyft(written_zarr());
  ASSERT_EQ(lyft.scenes().size(), 1u);
  EXPECT_EQ(lyft.scenes()[0].host, "host-test");
  const RecordedLog log = lyft.recorded_scene(0);
  ASSERT_EQ(log.timestamps_s.size(), static_cast<size_t>(testing::kStraightDriveFrames));
  EXPECT_NEAR(log.timestamps_s[129], 12.9, 1e-9);
  ASSERT_EQ(log.tracks.size(), 3u);  // ego, car 7, pedestrian 9 (sorted by id)
  const RecordedTrack& ego = log.tracks[0];
  EXPECT_TRUE(ego.is_ego);
  EXPECT_NEAR(ego.states[0].heading, testing::kEgoHeading, 1e-9);
  EXPECT_NEAR(ego.states[50].vx, testing::kEgoSpeed * std::cos(testing::kEgoHeading), 1e-6);
  EXPECT_NEAR(ego.states[50].vy, testing::kEgoSpeed * std::sin(testing::kEgoHeading), 1e-6);
  EXPECT_EQ(log.tracks[1].type, RecordedAgentType::kVehicle);
  EXPECT_EQ(log.tracks[2].type, RecordedAgentType::kPedestrian);
  int pedestrian_states = 0;
  for (const RecordedState& state : log.tracks[2].states) pedestrian_states += state.valid;
  EXPECT_EQ(pedestrian_states, 60);

  // The ego's pairs, in its own frame at t0: straight ahead at 0.8 m per step, no lateral motion.
  std::vector<TrajectoryPair> pairs;
  PairCounts counts;
  RecordedLog ego_only = log;
  ego_only.tracks.resize(1);
  extract_recorded_pairs(ego_only, PairSource::kLyft, {}, pairs, counts);
  ASSERT_EQ(counts.pairs, testing::kStraightDriveFrames - 99);
  for (const TrajectoryPair& pair : pairs) {
    for (int k = 0; k < kFutureSteps; ++k) {
      EXPECT_NEAR(pair.future_at(k, 0), testing::kEgoSpeed * 0.1 * (k + 1), 1e-3) << "step " << k;
      EXPECT_NEAR(pair.future_at(k, 1), 0.0, 1e-3) << "step " << k;
      EXPECT_NEAR(pair.future_at(k, 2), 0.0, 1e-5) << "step " << k;
    }
    EXPECT_NEAR(pair.history_at(0, 0), -testing::kEgoSpeed * 0.1 * (kHistorySteps - 1), 1e-3);
    EXPECT_NEAR(pair.history_at(kHistorySteps - 1, 3), testing::kEgoSpeed, 1e-3);  // v
  }
}

TEST(LyftBadInput, MissingZarrayWrongDtypeAndShapeNameFileAndField) {
  const fs::path dir = written_zarr();
  const fs::path meta_path = dir / "agents" / ".zarray";
  const nlohmann::json good = read_json(meta_path);

  nlohmann::json yaw_f8 = good;
  yaw_f8["dtype"][2][1] = "<f8";
  write_text(meta_path, yaw_f8.dump());
  expect_error_naming([&] { LyftZarr{dir}; }, {"agents/.zarray", "dtype: field 2 'yaw'", "expected <f4, got <f8"});

  nlohmann::json centroid3 = good;
  centroid3["dtype"][0][2] = {3};
  write_text(meta_path, centroid3.dump());
  expect_error_naming([&] { LyftZarr{dir}; }, {"field 0 'centroid'", "expected shape [2], got [3]"});

  nlohmann::json two_d = good;
  two_d["shape"] = {testing::kStraightDriveAgentRecords, 2};
  write_text(meta_path, two_d.dump());
  expect_error_naming([&] { LyftZarr{dir}; }, {"agents/.zarray", "shape", "one-dimensional"});

  nlohmann::json no_order = good;
  no_order.erase("order");
  write_text(meta_path, no_order.dump());
  expect_error_naming([&] { LyftZarr{dir}; }, {"agents/.zarray", "order"});

  write_text(meta_path, "{ not json");
  expect_error_naming([&] { LyftZarr{dir}; }, {"agents/.zarray", "not valid JSON"});

  fs::remove(meta_path);
  expect_error_naming([&] { LyftZarr{dir}; }, {"agents/.zarray", "missing"});
}

TEST(LyftBadInput, BadOrMissingBloscChunksNameTheChunkFile) {
  const fs::path dir = written_zarr();
  const fs::path chunk = dir / "agents" / "1";
  const std::vector<uint8_t> good = read_file_bytes(chunk);
  ASSERT_GT(good.size(), 400u) << "the damage below needs a chunk of some size";

  std::vector<uint8_t> cut(good.begin(), good.end() - 100);
  write_file_atomically(chunk, cut);
  expect_error_naming([&] { LyftZarr(dir).recorded_scene(0); }, {"agents/1", "blosc chunk", "compressed bytes"});

  std::vector<uint8_t> wrong_size = good;
  wrong_size[4] ^= 0x10;  // nbytes
  write_file_atomically(chunk, wrong_size);
  expect_error_naming([&] { LyftZarr(dir).recorded_scene(0); }, {"agents/1", "uncompressed size"});

  write_file_atomically(chunk, std::vector<uint8_t>(good.begin(), good.begin() + 9));
  expect_error_naming([&] { LyftZarr(dir).recorded_scene(0); }, {"agents/1", "truncated header"});

  // Damaged compressed payloads: an error or (blosc has no checksum) wrong values, never a crash.
  for (size_t at = 200; at < good.size(); at += good.size() / 7) {
    std::vector<uint8_t> damaged = good;
    damaged[at] ^= 0x5A;
    write_file_atomically(chunk, damaged);
    try {
      LyftZarr(dir).recorded_scene(0);
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("agents"), std::string::npos) << e.what();
    }
  }

  fs::remove(chunk);
  expect_error_naming([&] { LyftZarr(dir).recorded_scene(0); }, {"agents/1", "missing chunk file"});
}

TEST(LyftBadInput, FrameIntervalOutsideTheAgentsNamesTheRecord) {
  const fs::path dir = written_zarr();
  const fs::path chunk = dir / "frames" / "0";
  const std::vector<uint8_t> packed = read_file_bytes(chunk);
  std::vector<uint8_t> raw(testing::kStraightDriveFrameChunk * 136);
  ASSERT_EQ(blosc_decompress_ctx(packed.data(), raw.data(), raw.size(), 1), static_cast<int>(raw.size()));
  const int64_t beyond = 1'000'000;
  std::memcpy(raw.data() + 5 * 136 + 16, &beyond, 8);  // frame 5 agent_index_interval end
  std::vector<uint8_t> repacked(raw.size() + BLOSC_MAX_OVERHEAD);
  const int n = blosc_compress_ctx(5, 1, 136, raw.size(), raw.data(), repacked.data(), repacked.size(), "lz4", 0, 1);
  ASSERT_GT(n, 0);
  repacked.resize(static_cast<size_t>(n));
  write_file_atomically(chunk, repacked);
  expect_error_naming([&] { LyftZarr(dir).recorded_scene(0); },
                      {"frames: record 5", "agent_index_interval [",
                       "outside agents (" + std::to_string(testing::kStraightDriveAgentRecords) + " records)"});
}

}  // namespace
}  // namespace up::storage
