#include "storage/dictionary_file.h"

#include "storage/atomic_file.h"
#include "storage/framed_file.h"

#include <cereal/archives/portable_binary.hpp>
#include <cereal/types/array.hpp>
#include <cereal/types/string.hpp>
#include <cereal/types/vector.hpp>

#include <sstream>
#include <stdexcept>

namespace up {

// ---------------------------------------------------------------------------------------------
// Cereal serialisation of the dictionary's parts (fixed-width types only).
// ---------------------------------------------------------------------------------------------
template <class Archive>
void serialize(Archive& ar, MotionFeatureConfig& c) {
  ar(c.step_seconds, c.max_acceleration, c.max_curvature, c.min_speed_for_curvature);
}

template <class Archive>
void serialize(Archive& ar, KMeansConfig& c) {
  int32_t clusters = c.n_clusters, iterations = c.max_iterations;
  ar(clusters, iterations, c.tolerance);
  c.n_clusters = clusters, c.max_iterations = iterations;
}

template <class Archive>
void serialize(Archive& ar, MotionThresholds& t) {
  ar(t.stationary_speed, t.turn_heading, t.turn_curvature, t.turn_yaw_rate);
}

template <class Archive>
void serialize(Archive& ar, DictionaryBuildConfig& c) {
  ar(c.features, c.resolution, c.kmeans, c.seed, c.motion);
}

template <class Archive>
void serialize(Archive& ar, MotionStatistics& s) {
  ar(s.dataset, s.pairs, s.history, s.future, s.transitions);
}

}  // namespace up

namespace up::storage {
namespace {

template <class Archive>
void save_tensor(Archive& ar, const Tensor& t) {
  ar(t.shape(), t.values());
}

template <class Archive>
Tensor load_tensor(Archive& ar) {
  Shape shape;
  std::vector<float> values;
  ar(shape, values);
  return Tensor(std::move(shape), std::move(values));  // throws when numel and size disagree
}

constexpr FrameFormat kDictionaryFrame{
    .magic = "UPDICT\r\n", .version = kDictionaryFormatVersion, .reserved_word = false, .kind = "dictionary"};
static_assert(kDictionaryFrame.header_bytes() == 52);

std::string payload_of(const TrajectoryDictionary& d) {
  std::ostringstream stream(std::ios::binary);
  {
    cereal::PortableBinaryOutputArchive ar(stream);
    ar(d.config);
    save_tensor(ar, d.histories);
    save_tensor(ar, d.futures);
    save_tensor(ar, d.features);
    std::vector<int32_t> sources;
    for (PairSource s : d.sources) sources.push_back(static_cast<int32_t>(s));
    ar(d.bin_keys, d.pair_indices, sources, d.feature_mean, d.feature_std, d.input_pairs, d.bins);
    ar(d.input_motion, d.entry_motion);
  }
  return stream.str();
}

void check_rows(const std::string& name, const char* field, int64_t rows, int64_t expected) {
  if (rows != expected)
    throw FileFormatError(name + ": field '" + field + "' has " + std::to_string(rows) + " rows, expected " +
                          std::to_string(expected));
}

TrajectoryDictionary parse_payload(std::string_view payload, const std::string& name) {
  TrajectoryDictionary d;
  std::istringstream stream{std::string(payload), std::ios::binary};
  try {
    cereal::PortableBinaryInputArchive ar(stream);
    ar(d.config);
    d.histories = load_tensor(ar);
    d.futures = load_tensor(ar);
    d.features = load_tensor(ar);
    std::vector<int32_t> sources;
    ar(d.bin_keys, d.pair_indices, sources, d.feature_mean, d.feature_std, d.input_pairs, d.bins);
    ar(d.input_motion, d.entry_motion);
    for (int32_t s : sources) d.sources.push_back(static_cast<PairSource>(s));
  } catch (const std::exception& e) {
    throw FileFormatError(name + ": payload does not parse: " + e.what());
  }
  const int64_t m = d.size();
  try {
    check_shape(d.histories, {m, kHistorySteps, kHistoryFeatures}, name, "histories");
    check_shape(d.futures, {m, kFutureSteps, kFutureFeatures}, name, "futures");
    check_shape(d.features, {m, kMotionFeatures}, name, "features");
  } catch (const std::invalid_argument& e) {
    throw FileFormatError(e.what());
  }
  check_rows(name, "bin_keys", static_cast<int64_t>(d.bin_keys.size()), m);
  check_rows(name, "sources", static_cast<int64_t>(d.sources.size()), m);
  if (m == 0) throw FileFormatError(name + ": the dictionary has no entries");
  return d;
}

}  // namespace

std::vector<uint8_t> encode_dictionary_file(const TrajectoryDictionary& dictionary) {
  const std::string bytes = encode_framed(kDictionaryFrame, payload_of(dictionary));
  return std::vector<uint8_t>(bytes.begin(), bytes.end());
}

TrajectoryDictionary decode_dictionary_file(const std::vector<uint8_t>& bytes, const std::string& name) {
  const std::string_view view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  return parse_payload(decode_framed(view, kDictionaryFrame, name), name);
}

void write_dictionary_file(const std::string& path, const TrajectoryDictionary& dictionary) {
  write_file_atomically(path, encode_framed(kDictionaryFrame, payload_of(dictionary)));
}

TrajectoryDictionary read_dictionary_file(const std::string& path) {
  return parse_payload(read_framed_file(path, kDictionaryFrame), path);
}

}  // namespace up::storage
