#include "core/model/positional_encoding.h"

#include <cmath>
#include <stdexcept>

namespace up::model {

Tensor positional_encoding_table(int64_t points, int64_t d) {
  if (d % 2 != 0) throw std::invalid_argument("positional_encoding: d must be even, got " + std::to_string(d));
  Tensor table({points, d});
  // div_i = exp(2i · (−ln 10000 / d)), in float32 as the PyTorch buffer is built
  const float scale = static_cast<float>(-std::log(10000.0) / static_cast<double>(d));
  for (int64_t i = 0; i < d / 2; ++i) {
    const float div = std::exp(static_cast<float>(2 * i) * scale);
    for (int64_t p = 0; p < points; ++p) {
      const float angle = static_cast<float>(p) * div;
      table[p * d + 2 * i] = std::sin(angle);
      table[p * d + 2 * i + 1] = std::cos(angle);
    }
  }
  return table;
}

void add_positional_encoding(Tensor& x, const Tensor& table) {
  check_shape(x, {-1, -1, table.dim(0), table.dim(1)}, "positional_encoding", "x");
  const int64_t block = table.numel();
  const int64_t polylines = x.numel() / block;
  for (int64_t e = 0; e < polylines; ++e) {
    float* row = x.data() + e * block;
    for (int64_t j = 0; j < block; ++j) row[j] += table[j];
  }
}

}  // namespace up::model
