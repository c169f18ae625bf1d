// A zarr v2 one-dimensional structured array in a directory store (ref/datasets.md §3.1): DIR/.zarray
// (JSON metadata) and chunk files DIR/0, DIR/1, ...; chunk k holds records [k·C, (k+1)·C), every
// chunk (the last included) stored at full size C, compressed with blosc or not at all.
//
// Opening checks zarr_format 2, order C, filters null, 1-D shape and chunks, the compressor, and
// that dtype is exactly the expected record layout (field names, typestrs, sub-shapes, in order).
// Errors name the file and the key: "x.zarr/agents/.zarray: dtype: field 2 'yaw': expected <f4, got <f8".
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace up::storage {

struct ZarrField {
  std::string name;
  std::string typestr;         // numpy's, e.g. "<f8", "<U16"
  std::vector<int64_t> shape;  // sub-array shape, {} for a scalar
};

int64_t zarr_field_bytes(const ZarrField& field);  // throws on an unknown typestr

// What .zarray says, once checked against the expected record layout.
struct ZarrMetadata {
  int64_t size = 0;           // shape[0], records
  int64_t chunk_records = 0;  // chunks[0]
  int64_t record_bytes = 0;   // sum of the fields' sizes
  bool blosc = false;         // compressor blosc (else null: raw chunks)
};

// Parses and checks .zarray text; `where` (the file) starts every error message.
ZarrMetadata parse_zarr_metadata(std::string_view json_text, std::span<const ZarrField> expected_dtype,
                                 const std::string& where);

class ZarrArray {
 public:
  ZarrArray(const std::filesystem::path& dir, std::span<const ZarrField> expected_dtype);

  int64_t size() const { return meta_.size; }                  // records (shape[0])
  int64_t record_bytes() const { return meta_.record_bytes; }  // bytes per record
  const std::filesystem::path& dir() const { return dir_; }

  // Records [begin, end) as packed bytes, (end - begin) × record_bytes(). Decompresses the chunks
  // it needs and keeps the last one, so reading forwards decompresses each chunk once.
  std::vector<uint8_t> read(int64_t begin, int64_t end);

 private:
  const std::vector<uint8_t>& chunk(int64_t k);

  std::filesystem::path dir_;
  ZarrMetadata meta_;
  int64_t cached_chunk_ = -1;
  std::vector<uint8_t> cached_;  // chunk_records × record_bytes
};

}  // namespace up::storage
