#include "storage/dictionary_file.h"

#include <cereal/archives/portable_binary.hpp>
#include <cereal/types/array.hpp>
#include <cereal/types/vector.hpp>
#include <openssl/sha.h>

#include <cstring>
#include <filesystem>
#include <fstream>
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
void serialize(Archive& ar, DictionaryBuildConfig& c) {
  ar(c.features, c.resolution, c.kmeans, c.seed);
}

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

constexpr char kMagic[8] = {'U', 'P', 'D', 'I', 'C', 'T', '\r', '\n'};
constexpr size_t kHeaderBytes = 8 + 4 + 8 + SHA256_DIGEST_LENGTH;

void put_le(std::vector<uint8_t>& out, uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<uint8_t>(value >> (8 * i)));
}

uint64_t get_le(const uint8_t* in, int bytes) {
  uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) value |= static_cast<uint64_t>(in[i]) << (8 * i);
  return value;
}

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
  }
  return stream.str();
}

void check_rows(const std::string& name, const char* field, int64_t rows, int64_t expected) {
  if (rows != expected)
    throw std::runtime_error(name + ": field '" + field + "' has " + std::to_string(rows) + " rows, expected " +
                             std::to_string(expected));
}

TrajectoryDictionary parse_payload(const uint8_t* data, size_t size, const std::string& name) {
  TrajectoryDictionary d;
  std::istringstream stream(std::string(reinterpret_cast<const char*>(data), size), std::ios::binary);
  try {
    cereal::PortableBinaryInputArchive ar(stream);
    ar(d.config);
    d.histories = load_tensor(ar);
    d.futures = load_tensor(ar);
    d.features = load_tensor(ar);
    std::vector<int32_t> sources;
    ar(d.bin_keys, d.pair_indices, sources, d.feature_mean, d.feature_std, d.input_pairs, d.bins);
    for (int32_t s : sources) d.sources.push_back(static_cast<PairSource>(s));
  } catch (const std::exception& e) {
    throw std::runtime_error(name + ": payload does not parse: " + e.what());
  }
  const int64_t m = d.size();
  check_shape(d.histories, {m, kHistorySteps, kHistoryFeatures}, name, "histories");
  check_shape(d.futures, {m, kFutureSteps, kFutureFeatures}, name, "futures");
  check_shape(d.features, {m, kMotionFeatures}, name, "features");
  check_rows(name, "bin_keys", static_cast<int64_t>(d.bin_keys.size()), m);
  check_rows(name, "sources", static_cast<int64_t>(d.sources.size()), m);
  if (m == 0) throw std::runtime_error(name + ": the dictionary has no entries");
  return d;
}

}  // namespace

std::vector<uint8_t> encode_dictionary_file(const TrajectoryDictionary& dictionary) {
  const std::string payload = payload_of(dictionary);
  std::vector<uint8_t> bytes(kMagic, kMagic + 8);
  put_le(bytes, kDictionaryFormatVersion, 4);
  put_le(bytes, payload.size(), 8);
  uint8_t digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const uint8_t*>(payload.data()), payload.size(), digest);
  bytes.insert(bytes.end(), digest, digest + SHA256_DIGEST_LENGTH);
  bytes.insert(bytes.end(), payload.begin(), payload.end());
  return bytes;
}

TrajectoryDictionary decode_dictionary_file(const std::vector<uint8_t>& bytes, const std::string& name) {
  if (bytes.size() < kHeaderBytes)
    throw std::runtime_error(name + ": truncated: " + std::to_string(bytes.size()) +
                             " bytes, shorter than the " + std::to_string(kHeaderBytes) + "-byte header");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw std::runtime_error(name + ": not a uniplanner dictionary file (bad magic)");
  const uint64_t version = get_le(bytes.data() + 8, 4);
  if (version != kDictionaryFormatVersion)
    throw std::runtime_error(name + ": dictionary format version " + std::to_string(version) +
                             ", this build reads version " + std::to_string(kDictionaryFormatVersion));
  const uint64_t payload_size = get_le(bytes.data() + 12, 8);
  if (payload_size != bytes.size() - kHeaderBytes)
    throw std::runtime_error(name + ": truncated or padded: the header promises " + std::to_string(payload_size) +
                             " payload bytes, the file holds " + std::to_string(bytes.size() - kHeaderBytes));
  const uint8_t* payload = bytes.data() + kHeaderBytes;
  uint8_t digest[SHA256_DIGEST_LENGTH];
  SHA256(payload, payload_size, digest);
  if (std::memcmp(digest, bytes.data() + 20, SHA256_DIGEST_LENGTH) != 0)
    throw std::runtime_error(name + ": checksum mismatch: the payload is corrupted");
  return parse_payload(payload, payload_size, name);
}

void write_dictionary_file(const std::string& path, const TrajectoryDictionary& dictionary) {
  const std::vector<uint8_t> bytes = encode_dictionary_file(dictionary);
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot open " + temporary + " for writing");
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out.flush()) throw std::runtime_error(path + ": writing " + temporary + " failed");
  }
  std::filesystem::rename(temporary, path);
}

TrajectoryDictionary read_dictionary_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the dictionary file");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return decode_dictionary_file(bytes, path);
}

}  // namespace up
