#include "core/nn/embedding.h"

#include <stdexcept>

namespace up {

Embedding::Embedding(ParameterStore& store, const std::string& prefix, EmbeddingConfig config, Rng& rng)
    : name_(prefix), config_(config) {
  weight_ = store.declare(prefix + ".weight", {config.num_embeddings, config.dim});
  for (float& w : weight_.value_vector()) w = rng.normal();
}

Tensor Embedding::forward(const std::vector<int64_t>& indices, const Shape& index_shape, EmbeddingCache* cache) const {
  if (static_cast<int64_t>(indices.size()) != shape_numel(index_shape))
    throw std::invalid_argument(name_ + ": " + std::to_string(indices.size()) + " indices for index shape " +
                                shape_string(index_shape));
  Shape out_shape = index_shape;
  out_shape.push_back(config_.dim);
  Tensor y(out_shape);
  MatrixMap out = y.matrix();                      // (N, D)
  const MatrixMap table = weight_.value_matrix();  // (V, D)
  for (size_t n = 0; n < indices.size(); ++n) {
    const int64_t index = indices[n];
    if (index < 0 || index >= config_.num_embeddings)
      throw std::out_of_range(name_ + ": index " + std::to_string(index) + " at position " + std::to_string(n) +
                              " is outside [0, " + std::to_string(config_.num_embeddings) + ")");
    out.row(static_cast<Eigen::Index>(n)) = table.row(index);
  }
  if (cache) cache->indices = indices;
  return y;
}

void Embedding::backward(const Tensor& dy, const EmbeddingCache& cache) const {
  check_last_dim(dy, config_.dim, name_, "dy");
  if (dy.numel() / config_.dim != static_cast<int64_t>(cache.indices.size()))
    throw std::invalid_argument(name_ + ": dy " + shape_string(dy.shape()) + " does not match " +
                                std::to_string(cache.indices.size()) + " cached indices");
  if (!weight_.requires_grad()) return;
  // dweight[indices[n]] += dy[n]
  const ConstMatrixMap g = dy.matrix();
  MatrixMap grad = weight_.grad_matrix();
  for (size_t n = 0; n < cache.indices.size(); ++n) grad.row(cache.indices[n]) += g.row(static_cast<Eigen::Index>(n));
  weight_.gradient_ready();
}

}  // namespace up
