#include "core/model/vector_map_encoder.h"

#include "core/model/positional_encoding.h"

namespace up::model {

VectorMapEncoder::VectorMapEncoder(ParameterStore& store, const std::string& prefix, int64_t map_dim, int64_t points,
                                   const UniPlannerConfig& config, Rng& rng)
    : name_(prefix),
      map_dim_(map_dim),
      points_(points),
      segment_(config.segment),
      d_(config.d),
      linear_0_(store, prefix + ".point_net.0", {.in_features = map_dim, .out_features = config.d / 4}, rng),
      linear_2_(store, prefix + ".point_net.2", {.in_features = config.d / 4, .out_features = config.d / 2}, rng),
      linear_4_(store, prefix + ".point_net.4", {.in_features = config.d / 2, .out_features = config.d}, rng),
      positional_table_(positional_encoding_table(points, config.d)),
      dropout_(prefix + ".position_encode.dropout", {.p = config.dropout}) {}

MapTokens VectorMapEncoder::forward(const Tensor& polylines, const DropoutStep& step,
                                    VectorMapEncoderCache* cache) const {
  check_shape(polylines, {-1, -1, points_, map_dim_}, name_, "polylines");
  const int64_t B = polylines.dim(0), E = polylines.dim(1);
  const int64_t segments = points_ / segment_;
  const bool keep = cache != nullptr;
  Tensor h = linear_0_.forward(polylines, keep ? &cache->linear_0 : nullptr);
  h = activation_forward(Activation::kRelu, std::move(h), keep ? &cache->relu_1 : nullptr);
  h = linear_2_.forward(std::move(h), keep ? &cache->linear_2 : nullptr);
  h = activation_forward(Activation::kRelu, std::move(h), keep ? &cache->relu_3 : nullptr);
  h = linear_4_.forward(std::move(h), keep ? &cache->linear_4 : nullptr);  // (B, E, P, d)
  add_positional_encoding(h, positional_table_);
  dropout_.forward_inplace(h, step, keep ? &cache->dropout : nullptr);
  // (B, E, P, d) viewed as (B·E·P/S, S, d), max over the S points of each segment
  Tensor segmented = std::move(h).reshaped({B * E * segments, segment_, d_});
  Tensor tokens = max_pool_forward(segmented, 1, Mask(), keep ? &cache->segment_max : nullptr);
  MapTokens out{std::move(tokens).reshaped({B, E * segments, d_}), Mask({B, E * segments})};
  for (int64_t token = 0; token < B * E * segments; ++token) {
    const float* first_point = polylines.data() + token * segment_ * map_dim_;
    bool padded = false;
    for (int64_t p = 0; p < segment_; ++p) padded = padded || first_point[p * map_dim_] == 0.0f;
    out.mask.set(token, padded);
  }
  if (keep) cache->polyline_shape = polylines.shape();
  return out;
}

void VectorMapEncoder::backward(const Tensor& dtokens, const VectorMapEncoderCache& cache) const {
  const int64_t B = cache.polyline_shape[0], E = cache.polyline_shape[1];
  const int64_t segments = points_ / segment_;
  check_shape(dtokens, {B, E * segments, d_}, name_, "dtokens");
  Tensor dh = max_pool_backward(dtokens.reshaped({B * E * segments, d_}), cache.segment_max);
  dh = std::move(dh).reshaped({B, E, points_, d_});
  dropout_.backward_inplace(dh, cache.dropout);
  dh = linear_4_.backward(dh, cache.linear_4, true);
  dh = activation_backward(Activation::kRelu, dh, cache.relu_3);
  dh = linear_2_.backward(dh, cache.linear_2, true);
  dh = activation_backward(Activation::kRelu, dh, cache.relu_1);
  linear_0_.backward(dh, cache.linear_0, false);
}

}  // namespace up::model
