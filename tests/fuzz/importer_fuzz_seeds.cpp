// Writes seed inputs for waymo_fuzz and lyft_fuzz into DIR/corpus_waymo and DIR/corpus_lyft:
// a small framed Scenario (two tracks, 100 steps, one invalid state), and an agents .zarray and
// blosc chunk of three records, each with lyft_fuzz's mode byte in front.
//   importer_fuzz_seeds DIR
#include "storage/importers/lyft_records.h"
#include "storage/importers/tfrecord_writer.h"
#include "storage/importers/waymo_scenario.pb.h"

#include <blosc.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

void write(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string waymo_seed() {
  waymo::open_dataset::Scenario s;
  s.set_scenario_id("seed");
  s.set_sdc_track_index(0);
  for (int i = 0; i < 2; ++i) {
    auto* t = s.add_tracks();
    t->set_id(i + 1);
    t->set_object_type(waymo::open_dataset::Track::TYPE_VEHICLE);
    for (int j = 0; j < 100; ++j) {
      auto* st = t->add_states();
      st->set_center_x(j * (i + 1.0));
      st->set_heading(0.01f * j);
      st->set_velocity_x(10.0f);
      st->set_valid(i == 0 || j != 50);
    }
  }
  for (int j = 0; j < 100; ++j) s.add_timestamps_seconds(0.1 * j);
  s.add_tracks_to_predict()->set_track_index(1);
  const std::string data = s.SerializeAsString();
  return up::storage::frame_tfrecord(std::span(reinterpret_cast<const uint8_t*>(data.data()), data.size()));
}

std::string lyft_chunk_seed() {
  std::vector<uint8_t> raw(3 * 116);
  for (size_t i = 0; i < raw.size(); ++i) raw[i] = static_cast<uint8_t>(i * 7);
  std::vector<uint8_t> packed(raw.size() + BLOSC_MAX_OVERHEAD);
  const int n = blosc_compress_ctx(5, 1, 116, raw.size(), raw.data(), packed.data(), packed.size(), "lz4", 0, 1);
  return std::string(1, '\1') + std::string(reinterpret_cast<const char*>(packed.data()), static_cast<size_t>(n));
}

std::string lyft_zarray_seed() {
  return std::string(1, '\0') +
         R"({"chunks":[20000],"compressor":{"blocksize":0,"clevel":5,"cname":"lz4","id":"blosc","shuffle":1},)"
         R"("dtype":[["centroid","<f8",[2]],["extent","<f4",[3]],["yaw","<f4"],["velocity","<f4",[2]],)"
         R"(["track_id","<u8"],["label_probabilities","<f4",[17]]],"fill_value":null,"filters":null,)"
         R"("order":"C","shape":[20802],"zarr_format":2})";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir / "corpus_waymo");
  std::filesystem::create_directories(dir / "corpus_lyft");
  write(dir / "corpus_waymo" / "scenario.tfrecord", waymo_seed());
  write(dir / "corpus_lyft" / "agents_chunk", lyft_chunk_seed());
  write(dir / "corpus_lyft" / "agents_zarray", lyft_zarray_seed());
  return 0;
}
