// Trajectory binning (paper Algorithm 1 "Trajectory Binning"): b = floor(F ⊘ r) per feature.
//
// A bin key is five integers, ordered lexicographically; that order is the dictionary's order.
// Features are divided in double, so a feature exactly on a boundary lands in the upper bin.
#pragma once

#include "core/dictionary/motion_features.h"

#include <array>
#include <cstdint>
#include <string>

namespace up {

using BinKey = std::array<int32_t, kMotionFeatures>;

// r: the bin width of each feature, default [2.0, 1.0, 0.02, 0.1, 0.1] (ā, v̄, κ̄, ω̄, ᾱ).
using BinResolution = std::array<double, kMotionFeatures>;
inline constexpr BinResolution kPaperBinResolution = {2.0, 1.0, 0.02, 0.1, 0.1};

// The key order and equality, inlined: std::array's operators go through memcmp, a library call
// per comparison in the build's sorts and bin walks.
inline bool same_bin(const BinKey& a, const BinKey& b) {
  bool same = true;
  for (int f = 0; f < kMotionFeatures; ++f) same &= a[f] == b[f];
  return same;
}
inline bool bin_key_less(const BinKey& a, const BinKey& b) {
  for (int f = 0; f < kMotionFeatures; ++f)
    if (a[f] != b[f]) return a[f] < b[f];
  return false;
}

// Throws std::invalid_argument when a resolution is not positive or a feature is not finite.
BinKey compute_bin_key(const MotionFeatures& features, const BinResolution& resolution);

// A 64-bit hash of the key (splitmix64 chain): seeds a bin's k-means and picks its owning rank.
uint64_t bin_key_hash(const BinKey& key);

std::string bin_key_string(const BinKey& key);  // "(-1, 3, 0, 2, 0)"

}  // namespace up
