// libFuzzer target: arbitrary bytes as an .npz (zip + .npy members), then as a scene and a pair
// file. Any std::exception is a clean rejection; a crash, hang or sanitizer report is a bug.
#include "storage/pair_npz.h"
#include "storage/scene_npz.h"

#include <cstddef>
#include <cstdint>
#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const up::storage::NpzArchive archive = up::storage::parse_npz({data, size}, "fuzz.npz");
    try {
      (void)up::storage::scene_from_npz(archive);
    } catch (const std::exception&) {
    }
    try {
      (void)up::storage::pairs_from_npz(archive);
    } catch (const std::exception&) {
    }
  } catch (const std::exception&) {
  }
  try {
    (void)up::storage::parse_npy({data, size}, "fuzz.npy");
  } catch (const std::exception&) {
  }
  return 0;
}
