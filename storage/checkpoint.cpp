#include "storage/checkpoint.h"

#include "storage/atomic_file.h"
#include "storage/framed_file.h"
#include "storage/little_endian.h"
#include "storage/sha256.h"

#include <cereal/archives/portable_binary.hpp>

#include <bit>
#include <sstream>

namespace up::storage {
namespace {

constexpr FrameFormat kCheckpointFrame{.magic = "UPLNCKPT",
                                       .version = kCheckpointFormatVersion,
                                       .reserved_word = true,
                                       .kind = "checkpoint",
                                       .max_payload_bytes = kMaxCheckpointPayloadBytes};
static_assert(kCheckpointFrame.header_bytes() == kCheckpointHeaderBytes);

// ---------------------------------------------------------------------------------------------
// Payload encoding. Every variable-length field is a uint64 count followed by the elements; the
// reader bounds each count by the bytes left in the payload before it allocates.
// ---------------------------------------------------------------------------------------------
class PayloadReader {
 public:
  PayloadReader(std::istream& stream, uint64_t payload_bytes)
      : archive_(stream), stream_(stream), total_(payload_bytes) {}

  template <typename T>
  T scalar() {
    T value{};
    archive_(value);
    return value;
  }
  uint64_t count(uint64_t element_bytes, const char* field) {
    const auto n = scalar<uint64_t>();
    const uint64_t remaining = total_ - static_cast<uint64_t>(stream_.tellg());
    if (n > remaining / element_bytes)
      throw CheckpointError(std::string("field '") + field + "' claims " + std::to_string(n) + " elements but only " +
                            std::to_string(remaining) + " bytes remain");
    return n;
  }
  std::string text(const char* field) {
    std::string value(count(1, field), '\0');
    if (!value.empty()) archive_(cereal::binary_data(value.data(), value.size()));
    return value;
  }
  template <typename T>
  std::vector<T> array(const char* field) {
    std::vector<T> values(count(sizeof(T), field));
    if (!values.empty()) archive_(cereal::binary_data(values.data(), values.size() * sizeof(T)));
    return values;
  }
  bool at_end() { return static_cast<uint64_t>(stream_.tellg()) == total_; }

 private:
  cereal::PortableBinaryInputArchive archive_;
  std::istream& stream_;
  uint64_t total_;
};

class PayloadWriter {
 public:
  explicit PayloadWriter(std::ostream& stream) : archive_(stream) {}

  template <typename T>
  void scalar(T value) {
    archive_(value);
  }
  void text(const std::string& value) {
    scalar<uint64_t>(value.size());
    if (!value.empty()) archive_(cereal::binary_data(value.data(), value.size()));
  }
  template <typename T>
  void array(const std::vector<T>& values) {
    scalar<uint64_t>(values.size());
    if (!values.empty()) archive_(cereal::binary_data(values.data(), values.size() * sizeof(T)));
  }

 private:
  cereal::PortableBinaryOutputArchive archive_;
};

void write_tensors(PayloadWriter& out, const std::vector<CheckpointTensor>& tensors) {
  out.scalar<uint64_t>(tensors.size());
  for (const CheckpointTensor& tensor : tensors) {
    out.text(tensor.name);
    out.array(tensor.shape);
    out.scalar<uint8_t>(tensor.frozen ? 1 : 0);
    out.array(tensor.values);
  }
}

std::vector<CheckpointTensor> read_tensors(PayloadReader& in, const char* field) {
  // A tensor takes at least 25 bytes (three counts and a flag).
  std::vector<CheckpointTensor> tensors(in.count(25, field));
  for (CheckpointTensor& tensor : tensors) {
    tensor.name = in.text(field);
    tensor.shape = in.array<int64_t>(field);
    const auto frozen = in.scalar<uint8_t>();
    if (frozen > 1) throw CheckpointError(std::string(field) + " '" + tensor.name + "': bad frozen flag");
    tensor.frozen = frozen == 1;
    tensor.values = in.array<float>(field);
    int64_t numel = 1;
    for (int64_t extent : tensor.shape) {
      if (extent < 0 || (extent > 0 && numel > (int64_t{1} << 40) / extent))
        throw CheckpointError(std::string(field) + " '" + tensor.name + "': bad shape");
      numel *= extent;
    }
    if (numel != static_cast<int64_t>(tensor.values.size()))
      throw CheckpointError(std::string(field) + " '" + tensor.name + "': shape holds " + std::to_string(numel) +
                            " values, file has " + std::to_string(tensor.values.size()));
  }
  return tensors;
}

std::string encode_payload(const CheckpointState& s) {
  std::ostringstream stream(std::ios::binary);
  {
    PayloadWriter out(stream);
    out.text(s.config_text);
    out.text(s.config_sha256);
    out.text(s.phase);
    out.text(s.phase_fingerprint);
    out.scalar<uint8_t>(s.phase_complete ? 1 : 0);
    out.scalar(s.epoch);
    out.scalar(s.step);
    out.scalar(s.sampler_epoch);
    out.scalar(s.sampler_position);
    out.scalar(s.world_size);
    out.scalar<uint64_t>(s.rng_states.size());
    for (const RngStateRecord& rng : s.rng_states) {
      out.text(rng.name);
      out.scalar(rng.state[0]);
      out.scalar(rng.state[1]);
    }
    write_tensors(out, s.parameters);
    out.scalar(s.optimizer_step);
    write_tensors(out, s.optimizer_tensors);
    out.scalar(s.lr_schedule_epoch);
    out.scalar(s.learning_rate);
    out.scalar<uint64_t>(s.metrics.size());
    for (const NamedValue& metric : s.metrics) {
      out.text(metric.name);
      out.scalar(metric.value);
    }
  }
  return stream.str();
}

CheckpointState decode_payload(const std::string& payload) {
  std::istringstream stream(payload, std::ios::binary);
  PayloadReader in(stream, payload.size());
  CheckpointState s;
  s.config_text = in.text("config_text");
  s.config_sha256 = in.text("config_sha256");
  s.phase = in.text("phase");
  s.phase_fingerprint = in.text("phase_fingerprint");
  const auto complete = in.scalar<uint8_t>();
  if (complete > 1) throw CheckpointError("bad phase_complete flag");
  s.phase_complete = complete == 1;
  s.epoch = in.scalar<int64_t>();
  s.step = in.scalar<int64_t>();
  s.sampler_epoch = in.scalar<int64_t>();
  s.sampler_position = in.scalar<int64_t>();
  s.world_size = in.scalar<int32_t>();
  s.rng_states.resize(in.count(24, "rng_states"));
  for (RngStateRecord& rng : s.rng_states) {
    rng.name = in.text("rng_states");
    rng.state[0] = in.scalar<uint64_t>();
    rng.state[1] = in.scalar<uint64_t>();
  }
  s.parameters = read_tensors(in, "parameters");
  s.optimizer_step = in.scalar<int64_t>();
  s.optimizer_tensors = read_tensors(in, "optimizer_tensors");
  s.lr_schedule_epoch = in.scalar<int64_t>();
  s.learning_rate = in.scalar<double>();
  s.metrics.resize(in.count(16, "metrics"));
  for (NamedValue& metric : s.metrics) {
    metric.name = in.text("metrics");
    metric.value = in.scalar<double>();
  }
  if (!in.at_end()) throw CheckpointError("payload has trailing bytes");
  if (s.world_size < 1 || s.epoch < 0 || s.step < 0 || s.sampler_position < 0)
    throw CheckpointError("negative counters or world size");
  return s;
}

}  // namespace

void write_checkpoint(const std::string& path, const CheckpointState& state) {
  write_file_atomically(path, encode_framed(kCheckpointFrame, encode_payload(state)));
}

CheckpointState read_checkpoint(const std::string& path) {
  std::string payload;
  try {
    payload = read_framed_file(path, kCheckpointFrame);
  } catch (const std::runtime_error& e) {  // a format error or one of opening and reading: both name the path
    throw CheckpointError(e.what());
  }
  try {
    return decode_payload(payload);
  } catch (const CheckpointError& e) {
    throw CheckpointError(path + ": " + e.what());
  } catch (const cereal::Exception& e) {
    throw CheckpointError(path + ": corrupt payload: " + e.what());
  }
}

std::string parameters_sha256(const std::vector<CheckpointTensor>& parameters) {
  Sha256 hash;
  for (const CheckpointTensor& tensor : parameters) {
    hash.update(tensor.name);
    hash.update("\0", 1);
    for (int64_t extent : tensor.shape) {
      char bytes[8];
      put_le(bytes, static_cast<uint64_t>(extent), 8);
      hash.update(bytes, 8);
    }
    hash.update(tensor.frozen ? "F" : "T", 1);
    static_assert(std::endian::native == std::endian::little, "hashes little-endian float bytes");
    hash.update(tensor.values.data(), tensor.values.size() * sizeof(float));
  }
  return hash.hex_digest();
}

}  // namespace up::storage
