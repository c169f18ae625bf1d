// libFuzzer target for the Waymo reader: the input is a whole TFRecord file (framing, both CRCs)
// whose records are decoded as Scenario protos and cut into pairs; every rejection must be a
// std::exception. Run by tests/fuzz/run_importer_fuzzers.sh.
#include "storage/importers/recorded_pairs.h"
#include "storage/importers/tfrecord_reader.h"
#include "storage/importers/waymo_reader.h"

#include <cstddef>
#include <cstdint>
#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    up::storage::TfRecordReader reader(std::string(reinterpret_cast<const char*>(data), size), "fuzz.tfrecord");
    std::vector<uint8_t> record;
    std::vector<up::TrajectoryPair> pairs;
    up::storage::PairCounts counts;
    while (reader.next(record)) {
      const up::storage::WaymoScenario s = up::storage::decode_waymo_scenario(record, "fuzz.tfrecord");
      up::storage::extract_recorded_pairs(s.log, up::PairSource::kWaymo, {}, pairs, counts);
    }
  } catch (const std::exception&) {
  }
  return 0;
}
