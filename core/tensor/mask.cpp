#include "core/tensor/mask.h"

#include <stdexcept>
#include <string>

namespace up {

void check_mask_shape(const Mask& mask, const Shape& expected, std::string_view where) {
  if (mask.shape != expected)
    throw std::invalid_argument(std::string(where) + ": expected mask of shape " + shape_string(expected) + ", got " +
                                shape_string(mask.shape));
}

}  // namespace up
