#include "storage/parameter_snapshot.h"

#include <algorithm>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

namespace up::storage {

std::vector<CheckpointTensor> snapshot_parameters(const ParameterStore& store) {
  std::vector<CheckpointTensor> tensors;
  for (const ParameterInfo& info : store.infos()) {
    const float* begin = store.values().data() + info.offset;
    tensors.push_back({info.name, info.shape, info.frozen, std::vector<float>(begin, begin + info.numel)});
  }
  return tensors;
}

void restore_parameters(ParameterStore& store, const std::vector<CheckpointTensor>& parameters,
                        const std::string& source, bool check_frozen) {
  std::unordered_map<std::string_view, const CheckpointTensor*> by_name;
  for (const CheckpointTensor& tensor : parameters) by_name[tensor.name] = &tensor;
  for (const ParameterInfo& info : store.infos()) {
    const auto found = by_name.find(info.name);
    if (found == by_name.end()) throw std::runtime_error(source + ": parameter '" + info.name + "' is missing");
    const CheckpointTensor& tensor = *found->second;
    if (tensor.shape != info.shape)
      throw std::runtime_error(source + ": parameter '" + info.name + "' has shape " + shape_string(tensor.shape) +
                               ", the model expects " + shape_string(info.shape));
    if (check_frozen && tensor.frozen != info.frozen)
      throw std::runtime_error(source + ": parameter '" + info.name + "' is stored " +
                               (tensor.frozen ? "frozen" : "trainable") + " but is " +
                               (info.frozen ? "frozen" : "trainable") + " in this phase");
    std::copy(tensor.values.begin(), tensor.values.end(), store.values().begin() + info.offset);
  }
}

}  // namespace up::storage
