#include "core/dictionary/binning.h"

#include "core/tensor/random.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace up {

BinKey compute_bin_key(const MotionFeatures& features, const BinResolution& resolution) {
  BinKey key{};
  for (int f = 0; f < kMotionFeatures; ++f) {
    if (!(resolution[f] > 0))
      throw std::invalid_argument("compute_bin_key: resolution[" + std::to_string(f) + "] must be > 0");
    if (!std::isfinite(features[f]))
      throw std::invalid_argument("compute_bin_key: feature " + std::to_string(f) + " is not finite");
    const double index = std::floor(static_cast<double>(features[f]) / resolution[f]);
    if (std::abs(index) > std::numeric_limits<int32_t>::max() / 2)
      throw std::invalid_argument("compute_bin_key: feature " + std::to_string(f) + " out of range");
    key[f] = static_cast<int32_t>(index);
  }
  return key;
}

uint64_t bin_key_hash(const BinKey& key) {
  uint64_t h = 0x5eed5eedULL;
  for (int32_t k : key) h = splitmix64(h ^ static_cast<uint32_t>(k));
  return h;
}

std::string bin_key_string(const BinKey& key) {
  std::string s = "(";
  for (int f = 0; f < kMotionFeatures; ++f) s += (f ? ", " : "") + std::to_string(key[f]);
  return s + ")";
}

}  // namespace up
