// The trajectory dictionary file: everything retrieval and the Table 1 report need, in one file.
//
//   offset  size  field
//   0       8     magic "UPDICT\r\n" (the CR LF catches text-mode mangling)
//   8       4     format version, uint32 little-endian (kDictionaryFormatVersion)
//   12      8     payload size in bytes, uint64 little-endian
//   20      32    SHA-256 of the payload
//   52      ...   payload: a Cereal portable binary archive of the TrajectoryDictionary
//                 (build configuration, entries' histories, futures, features, bin keys, pair
//                 indices, sources, standardisation statistics, input and bin counts, and the
//                 motion-type counts of the input pairs per source and of the entries)
//
// The header is storage/framed_file.h's, without the reserved word. The same dictionary always
// gives the same bytes (no time stamps, no rank count, no paths). Reading checks that the path is a
// regular file, then magic, version, size against the file's size and checksum before parsing,
// and every field's size after; each failure is a FileFormatError naming the file and what is
// wrong (opening and reading errors are std::runtime_errors naming it too).
#pragma once

#include "core/dictionary/trajectory_dictionary.h"

#include <cstdint>
#include <string>
#include <vector>

namespace up::storage {

inline constexpr uint32_t kDictionaryFormatVersion = 1;

std::vector<uint8_t> encode_dictionary_file(const TrajectoryDictionary& dictionary);
TrajectoryDictionary decode_dictionary_file(const std::vector<uint8_t>& bytes, const std::string& name);

// Written crash-safely (storage/atomic_file.h).
void write_dictionary_file(const std::string& path, const TrajectoryDictionary& dictionary);
TrajectoryDictionary read_dictionary_file(const std::string& path);

}  // namespace up::storage
