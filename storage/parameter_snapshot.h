// A parameter store's values as named tensors and back: what checkpoints store (and phases hand
// over) and what safetensors files export and import (storage/safetensors.h).
#pragma once

#include "core/tensor/parameter_store.h"
#include "storage/checkpoint.h"

#include <string>
#include <vector>

namespace up::storage {

// The store's parameters as checkpoint tensors (names, shapes, frozen flags, values).
std::vector<CheckpointTensor> snapshot_parameters(const ParameterStore& store);

// Copies the parameters into `store` by name. Every store parameter must be present with the same
// shape; with check_frozen the stored frozen flag must equal the store's. Tensors the store does
// not have are ignored. Throws std::runtime_error "<source>: parameter 'x' ..." naming what is wrong.
void restore_parameters(ParameterStore& store, const std::vector<CheckpointTensor>& parameters,
                        const std::string& source, bool check_frozen);

}  // namespace up::storage
