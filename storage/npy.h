// The .npy array format as numpy writes it (format versions 1, 2 and 3), for little-endian or
// byte-order-free dtypes in C order: float32/float64, int8..int64, uint8..uint64, bool, and
// fixed-width strings (<U, |S) for the scene's map_name/token. Object (pickled) arrays are refused.
//
// Parsing works on a byte buffer, never a file, so fuzzers and the npz reader share it. Every
// error is a std::runtime_error that starts with `where` (e.g. "scene.npz: lanes.npy").
#pragma once

#include "core/tensor/tensor.h"

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace up::storage {

enum class NpyKind : uint8_t { kFloat, kSignedInt, kUnsignedInt, kBool, kUnicode, kBytes };

struct NpyDtype {
  NpyKind kind = NpyKind::kFloat;
  int item_size = 4;          // bytes per element (a <U8 string is 32 bytes)
  std::string descr() const;  // numpy's dtype string, e.g. "<f4", "|b1", "<U8"
};

struct NpyArray {
  NpyDtype dtype;
  Shape shape;                 // () for a 0-d array
  std::vector<uint8_t> bytes;  // shape_numel(shape) * item_size bytes, little-endian, C order

  int64_t numel() const { return shape_numel(shape); }
};

NpyArray parse_npy(std::span<const uint8_t> bytes, std::string_view where);
// The same, taking over `bytes` as the array's data (a member of several GiB is not copied).
NpyArray parse_npy(std::vector<uint8_t>&& bytes, std::string_view where);
// Writes format version 1.0 (2.0 when the header would exceed 65535 bytes), as numpy does.
std::vector<uint8_t> serialize_npy(const NpyArray& array);

// Typed construction and extraction. Conversions to float32 accept any numeric dtype (f4, f8,
// integers, bool) and check finiteness; the error names `where` and the first bad flat index.
NpyArray npy_from_tensor(const Tensor& tensor);                            // <f4
NpyArray npy_from_int32(const std::vector<int32_t>& values, Shape shape);  // <i4
NpyArray npy_from_string(std::string_view text);                           // 0-d <U, as np.array("..")
Tensor npy_to_tensor(const NpyArray& array, std::string_view where);
std::vector<int64_t> npy_to_int64(const NpyArray& array, std::string_view where);  // integer/bool
std::string npy_to_string(const NpyArray& array, std::string_view where);          // 0-d or 1-element U/S

}  // namespace up::storage
