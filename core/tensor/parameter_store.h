// The parameter store: every parameter of a model in one contiguous float block and every
// gradient in a second block of the same layout (one memset to zero, one all-reduce, one
// checkpoint blob, one optimiser loop).
//
// Parameters carry PyTorch state_dict names ("gftm.lstm.weight_ih_l0"); the module of a parameter
// is its name without the last component ("gftm.lstm"). Modules are frozen or trainable by name
// prefix. A layer must not compute weight gradients for a frozen parameter (requires_grad()).
//
// Gradient contract (docs/layers.md): backward ACCUMULATES into the gradient block, zero_grad()
// clears it once per step; when a layer has finished a parameter's gradient for this step it
// calls gradient_ready(id), which lets dist/ start reducing that parameter's bucket early.
//
// Declaration appends to the blocks, so raw pointers and maps are valid only until the next
// declare(): layers hold a ParamRef (store + id) and ask for views when they run.
#pragma once

#include "core/tensor/tensor.h"

#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace up {

struct ParameterInfo {
  std::string name;    // full state_dict name, e.g. "encoder.layers.0.self_attn.in_proj_weight"
  Shape shape;         // PyTorch shape, e.g. (3*D, D)
  int64_t offset = 0;  // first element in the value and gradient blocks
  int64_t numel = 0;
  bool frozen = false;
};

class ParameterStore;

// A handle to one parameter. value()/grad() views are (shape[0], numel/shape[0]) row-major,
// which is the PyTorch layout of a weight matrix (out, in); a bias is one column.
struct ParamRef {
  ParameterStore* store = nullptr;
  int id = -1;

  bool valid() const { return store != nullptr && id >= 0; }
  float* value() const;
  float* grad() const;
  MatrixMap value_matrix() const;
  MatrixMap grad_matrix() const;
  VectorMap value_vector() const;
  VectorMap grad_vector() const;
  const ParameterInfo& info() const;
  bool requires_grad() const;   // false when the parameter's module is frozen
  void gradient_ready() const;  // forwards to ParameterStore::gradient_ready(id)
};

class ParameterStore {
 public:
  // Appends a zero-filled parameter; names are unique. Returns its handle.
  ParamRef declare(std::string name, Shape shape);

  int64_t numel() const { return static_cast<int64_t>(values_.size()); }
  int count() const { return static_cast<int>(infos_.size()); }
  const std::vector<ParameterInfo>& infos() const { return infos_; }
  const ParameterInfo& info(int id) const { return infos_.at(static_cast<size_t>(id)); }
  ParamRef ref(int id) { return ParamRef{this, id}; }
  ParamRef find(std::string_view name);  // throws std::out_of_range naming the parameter

  std::span<float> values() { return values_; }
  std::span<const float> values() const { return values_; }
  std::span<float> grads() { return grads_; }
  std::span<const float> grads() const { return grads_; }
  float* value(int id) { return values_.data() + info(id).offset; }
  float* grad(int id) { return grads_.data() + info(id).offset; }

  void zero_grad();

  // Freezes (or unfreezes) every parameter whose name is `prefix` or starts with `prefix.`;
  // returns how many parameters changed state. An empty prefix means every parameter.
  int set_frozen(std::string_view prefix, bool frozen);
  bool is_frozen(int id) const { return info(id).frozen; }
  // True when some parameter under `prefix` is trainable (a module that needs a backward pass).
  bool any_trainable(std::string_view prefix) const;
  int64_t trainable_numel() const;

  // Called by dist/ to learn when a parameter's gradient for this step is final.
  using ReadyCallback = std::function<void(int id)>;
  void set_gradient_ready_callback(ReadyCallback callback) { ready_callback_ = std::move(callback); }
  void gradient_ready(int id) const {
    if (ready_callback_) ready_callback_(id);
  }

 private:
  std::vector<ParameterInfo> infos_;
  std::unordered_map<std::string, int> index_by_name_;
  AlignedFloats values_;  // (numel) every parameter, in declaration order (aligned: core/tensor/tensor.h)
  AlignedFloats grads_;   // (numel) same layout as values_
  ReadyCallback ready_callback_;
};

// True when `name` is `prefix` or lies below it ("a.b" is under "a" but not under "a.bc").
bool name_is_under(std::string_view name, std::string_view prefix);

}  // namespace up
