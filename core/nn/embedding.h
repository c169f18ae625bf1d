// Embedding table, as torch.nn.Embedding(num_embeddings, dim) (weight (V, D) ~ N(0, 1)).
//
//   indices (N...) integers in [0, V)  ->  y (N..., D), y[n] = weight[indices[n]]
//
// Backward scatter-adds dy rows into dweight (skipped when frozen); indices have no gradient.
#pragma once

#include "core/tensor/parameter_store.h"
#include "core/tensor/random.h"
#include "core/tensor/tensor.h"

#include <string>
#include <vector>

namespace up {

struct EmbeddingConfig {
  int64_t num_embeddings = 0;  // V
  int64_t dim = 0;             // D
};

struct EmbeddingCache {
  std::vector<int64_t> indices;  // (N...) flattened
};

class Embedding {
 public:
  Embedding() = default;
  Embedding(ParameterStore& store, const std::string& prefix, EmbeddingConfig config, Rng& rng);

  // indices has numel(index_shape) entries; throws naming the layer and the first bad index.
  Tensor forward(const std::vector<int64_t>& indices, const Shape& index_shape, EmbeddingCache* cache) const;
  // dy (N..., D): accumulates into dweight.
  void backward(const Tensor& dy, const EmbeddingCache& cache) const;

  const EmbeddingConfig& config() const { return config_; }

 private:
  std::string name_;
  EmbeddingConfig config_;
  ParamRef weight_;  // (V, D)
};

}  // namespace up
