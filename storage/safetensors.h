// safetensors files (the format of Hugging Face's safetensors library, read by PyTorch users):
//
//   u64 little-endian N | N bytes of JSON header | raw tensor bytes
//   header: {"<name>": {"dtype": "F32", "shape": [..], "data_offsets": [begin, end]}, ...,
//            "__metadata__": {"<key>": "<string>"}}   offsets relative to the end of the header
//
// Only float32 ("F32") tensors are written and read: the model, goldens and checkpoints exchange
// float32 only, and a file with another dtype is rejected with its name rather than converted.
// Reading validates the header size against the file, every offset range, and shape x 4 bytes.
#pragma once

#include "core/tensor/parameter_store.h"
#include "core/tensor/tensor.h"

#include <filesystem>
#include <map>
#include <string>

namespace up::storage {

using TensorMap = std::map<std::string, Tensor>;
using Metadata = std::map<std::string, std::string>;

struct SafetensorsFile {
  TensorMap tensors;
  Metadata metadata;
};

// Written crash-safely (storage/atomic_file.h), so a reader never sees half a file.
void write_safetensors(const std::filesystem::path& path, const TensorMap& tensors, const Metadata& metadata = {});
// Throws std::runtime_error naming the file and, where one is at fault, the tensor.
SafetensorsFile read_safetensors(const std::filesystem::path& path);

// Every parameter of the store under its state_dict name.
TensorMap parameters_to_tensors(const ParameterStore& store);
// Copies tensors into the store by name. Every store parameter must be present with its shape;
// with strict, a tensor the store does not know is an error too. Throws naming the parameter.
void tensors_to_parameters(const TensorMap& tensors, ParameterStore& store, bool strict = true);

void export_parameters(const std::filesystem::path& path, const ParameterStore& store);
void import_parameters(const std::filesystem::path& path, ParameterStore& store, bool strict = true);

}  // namespace up::storage
