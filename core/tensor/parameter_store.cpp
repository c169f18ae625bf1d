#include "core/tensor/parameter_store.h"

#include <algorithm>
#include <stdexcept>

namespace up {

bool name_is_under(std::string_view name, std::string_view prefix) {
  if (prefix.empty()) return true;
  if (name.size() < prefix.size() || name.substr(0, prefix.size()) != prefix) return false;
  return name.size() == prefix.size() || name[prefix.size()] == '.';
}

ParamRef ParameterStore::declare(std::string name, Shape shape) {
  if (name.empty()) throw std::invalid_argument("ParameterStore::declare: empty parameter name");
  if (index_by_name_.count(name))
    throw std::invalid_argument("ParameterStore::declare: parameter '" + name + "' declared twice");
  ParameterInfo info;
  info.name = std::move(name);
  info.numel = shape_numel(shape);
  info.shape = std::move(shape);
  info.offset = numel();
  values_.resize(static_cast<size_t>(info.offset + info.numel), 0.0f);
  grads_.resize(values_.size(), 0.0f);
  const int id = count();
  index_by_name_.emplace(info.name, id);
  infos_.push_back(std::move(info));
  return ParamRef{this, id};
}

ParamRef ParameterStore::find(std::string_view name) {
  auto it = index_by_name_.find(std::string(name));
  if (it == index_by_name_.end())
    throw std::out_of_range("ParameterStore: no parameter named '" + std::string(name) + "'");
  return ParamRef{this, it->second};
}

void ParameterStore::zero_grad() { std::fill(grads_.begin(), grads_.end(), 0.0f); }

int ParameterStore::set_frozen(std::string_view prefix, bool frozen) {
  int changed = 0;
  for (ParameterInfo& info : infos_) {
    if (name_is_under(info.name, prefix) && info.frozen != frozen) {
      info.frozen = frozen;
      ++changed;
    }
  }
  return changed;
}

bool ParameterStore::any_trainable(std::string_view prefix) const {
  return std::any_of(infos_.begin(), infos_.end(),
                     [&](const ParameterInfo& info) { return !info.frozen && name_is_under(info.name, prefix); });
}

int64_t ParameterStore::trainable_numel() const {
  int64_t n = 0;
  for (const ParameterInfo& info : infos_)
    if (!info.frozen) n += info.numel;
  return n;
}

// ---------------------------------------------------------------------------------------------
// ParamRef
// ---------------------------------------------------------------------------------------------
namespace {
int64_t leading_rows(const ParameterInfo& info) { return info.shape.empty() ? 1 : info.shape.front(); }
}  // namespace

float* ParamRef::value() const { return store->value(id); }
float* ParamRef::grad() const { return store->grad(id); }
const ParameterInfo& ParamRef::info() const { return store->info(id); }
bool ParamRef::requires_grad() const { return !store->is_frozen(id); }
void ParamRef::gradient_ready() const { store->gradient_ready(id); }

MatrixMap ParamRef::value_matrix() const {
  const ParameterInfo& i = info();
  const int64_t rows = leading_rows(i);
  return MatrixMap(value(), rows, rows == 0 ? 0 : i.numel / rows);
}

MatrixMap ParamRef::grad_matrix() const {
  const ParameterInfo& i = info();
  const int64_t rows = leading_rows(i);
  return MatrixMap(grad(), rows, rows == 0 ? 0 : i.numel / rows);
}

VectorMap ParamRef::value_vector() const { return VectorMap(value(), info().numel); }
VectorMap ParamRef::grad_vector() const { return VectorMap(grad(), info().numel); }

}  // namespace up
