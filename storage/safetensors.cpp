#include "storage/safetensors.h"

#include "storage/atomic_file.h"
#include "storage/file_bytes.h"
#include "storage/little_endian.h"
#include "storage/parameter_snapshot.h"

#include <nlohmann/json.hpp>

#include <cstring>
#include <stdexcept>

namespace up::storage {
namespace {

using nlohmann::json;

constexpr uint64_t kMaxHeaderBytes = 100ull << 20;  // the reference library's own limit

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& why) {
  throw std::runtime_error("safetensors " + path.string() + ": " + why);
}

std::string build_header(const TensorMap& tensors, const Metadata& metadata) {
  json header = json::object();
  uint64_t offset = 0;
  for (const auto& [name, tensor] : tensors) {
    const uint64_t bytes = static_cast<uint64_t>(tensor.numel()) * sizeof(float);
    header[name] = {{"dtype", "F32"}, {"shape", tensor.shape()}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  if (!metadata.empty()) header["__metadata__"] = metadata;
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');  // align the data section to 8 bytes
  return text;
}

Tensor parse_tensor(const std::filesystem::path& path, const std::string& name, const json& entry,
                    const std::vector<char>& data) {
  if (!entry.is_object() || !entry.contains("dtype") || !entry.contains("shape") || !entry.contains("data_offsets"))
    fail(path, "tensor '" + name + "' lacks dtype, shape or data_offsets");
  if (entry["dtype"] != "F32")
    fail(path, "tensor '" + name + "' has dtype " + entry["dtype"].dump() + "; only F32 is supported");
  Shape shape;
  for (const json& extent : entry["shape"]) {
    if (!extent.is_number_integer() || extent.get<int64_t>() < 0)
      fail(path, "tensor '" + name + "' has a bad shape " + entry["shape"].dump());
    shape.push_back(extent.get<int64_t>());
  }
  const json& offsets = entry["data_offsets"];
  if (!offsets.is_array() || offsets.size() != 2 || !offsets[0].is_number_unsigned() ||
      !offsets[1].is_number_unsigned())
    fail(path, "tensor '" + name + "' has bad data_offsets " + offsets.dump());
  const uint64_t begin = offsets[0], end = offsets[1];
  if (begin > end || end > data.size())
    fail(path, "tensor '" + name + "' data_offsets " + offsets.dump() + " exceed the " + std::to_string(data.size()) +
                   "-byte data section");
  int64_t numel = 1;
  for (int64_t extent : shape) {
    if (extent != 0 && numel > (int64_t{1} << 40) / extent) fail(path, "tensor '" + name + "' is too large");
    numel *= extent;
  }
  if (end - begin != static_cast<uint64_t>(numel) * sizeof(float))
    fail(path, "tensor '" + name + "' holds " + std::to_string(end - begin) + " bytes, shape " + shape_string(shape) +
                   " needs " + std::to_string(numel * sizeof(float)));
  std::vector<float> values(static_cast<size_t>(numel));
  if (numel > 0) std::memcpy(values.data(), data.data() + begin, end - begin);
  return Tensor(std::move(shape), std::move(values));
}

}  // namespace

void write_safetensors(const std::filesystem::path& path, const TensorMap& tensors, const Metadata& metadata) {
  const std::string header = build_header(tensors, metadata);
  AtomicFileWriter out(path);
  char header_size[8];
  put_le(header_size, header.size(), 8);
  out.write(header_size, sizeof header_size);
  out.write(header);
  for (const auto& [name, tensor] : tensors)
    out.write(tensor.data(), static_cast<size_t>(tensor.numel()) * sizeof(float));
  out.commit();
}

SafetensorsFile read_safetensors(const std::filesystem::path& path) {
  const InputFile in(path);  // throws naming the path
  const uint64_t file_size = in.size();
  if (file_size < 8) fail(path, "file of " + std::to_string(file_size) + " bytes is truncated");
  char header_size_bytes[8];
  in.read_at(0, header_size_bytes, sizeof header_size_bytes);
  const uint64_t header_size = get_le(header_size_bytes, 8);
  if (header_size > kMaxHeaderBytes || header_size > file_size - 8)
    fail(path,
         "header size " + std::to_string(header_size) + " exceeds the file (" + std::to_string(file_size) + " bytes)");
  std::string header_text(header_size, '\0');
  in.read_at(8, header_text.data(), header_text.size());
  std::vector<char> data(file_size - 8 - header_size);
  in.read_at(8 + header_size, data.data(), data.size());

  json header;
  try {
    header = json::parse(header_text);
  } catch (const json::parse_error& e) {
    fail(path, std::string("header is not valid JSON: ") + e.what());
  }
  if (!header.is_object()) fail(path, "header is not a JSON object");
  SafetensorsFile file;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      for (const auto& [key, value] : entry.items()) {
        if (!value.is_string()) fail(path, "metadata '" + key + "' is not a string");
        file.metadata[key] = value.get<std::string>();
      }
      continue;
    }
    file.tensors.emplace(name, parse_tensor(path, name, entry, data));
  }
  return file;
}

TensorMap parameters_to_tensors(const ParameterStore& store) {
  TensorMap tensors;
  for (CheckpointTensor& tensor : snapshot_parameters(store))
    tensors.emplace(tensor.name, Tensor(tensor.shape, std::move(tensor.values)));
  return tensors;
}

void tensors_to_parameters(const TensorMap& tensors, ParameterStore& store, bool strict) {
  std::vector<CheckpointTensor> parameters;
  for (const auto& [name, tensor] : tensors) parameters.push_back({name, tensor.shape(), false, tensor.values()});
  restore_parameters(store, parameters, "tensors", /*check_frozen=*/false);
  if (!strict) return;
  for (const auto& [name, tensor] : tensors) {
    try {
      store.find(name);
    } catch (const std::out_of_range&) {
      throw std::runtime_error("tensor '" + name + "' is not a parameter of the model");
    }
  }
}

void export_parameters(const std::filesystem::path& path, const ParameterStore& store) {
  write_safetensors(path, parameters_to_tensors(store), {{"format", "pt"}});
}

void import_parameters(const std::filesystem::path& path, ParameterStore& store, bool strict) {
  const SafetensorsFile file = read_safetensors(path);
  try {
    tensors_to_parameters(file.tensors, store, strict);
  } catch (const std::runtime_error& e) {
    fail(path, e.what());
  }
}

}  // namespace up::storage
