// GameFormer's sinusoidal positional encoding over a polyline's point index (ref/gameformer.md §2.1):
//   pe[p, 2i] = sin(p / 10000^(2i/d)),  pe[p, 2i+1] = cos(p / 10000^(2i/d))
// A fixed buffer (no parameters, not in the state_dict), added to every polyline's point features.
#pragma once

#include "core/tensor/tensor.h"

namespace up::model {

// (points, d) table; d must be even.
Tensor positional_encoding_table(int64_t points, int64_t d);

// x (B, E, P, d) += pe (P, d), in place, broadcast over B and E. Its backward is the identity.
void add_positional_encoding(Tensor& x, const Tensor& table);

}  // namespace up::model
