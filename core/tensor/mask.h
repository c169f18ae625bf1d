// A boolean mask over the leading axes of a tensor, with PyTorch's key_padding_mask meaning:
// true = IGNORE this position (a padded key, an invalid time step, an absent agent).
//
// Attention takes a (B, S) mask over keys; pooling takes a mask over the axes up to and including
// the pooled one. Masks are built by the caller (e.g. from a scene's "x == 0" rule) and never
// owned by a layer.
#pragma once

#include "core/tensor/tensor.h"

#include <cstdint>
#include <vector>

namespace up {

struct Mask {
  Shape shape;                  // e.g. (B, S)
  std::vector<uint8_t> ignore;  // (numel(shape)) 1 = ignore, 0 = use

  Mask() = default;
  explicit Mask(Shape mask_shape, bool fill = false)
      : shape(std::move(mask_shape)), ignore(static_cast<size_t>(shape_numel(shape)), fill ? 1 : 0) {}

  bool empty() const { return ignore.empty(); }
  int64_t numel() const { return static_cast<int64_t>(ignore.size()); }
  bool ignored(int64_t i) const { return ignore[static_cast<size_t>(i)] != 0; }
  void set(int64_t i, bool value) { ignore[static_cast<size_t>(i)] = value ? 1 : 0; }
};

// Throws std::invalid_argument "<where>: expected mask of shape (..), got (..)" on mismatch.
void check_mask_shape(const Mask& mask, const Shape& expected, std::string_view where);

}  // namespace up
