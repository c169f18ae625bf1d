#include "core/data/trajectory_pair.h"

#include <stdexcept>

namespace up {

std::string_view pair_source_name(PairSource source) {
  switch (source) {
    case PairSource::kNuplan: return "nuplan";
    case PairSource::kWaymo: return "waymo";
    case PairSource::kLyft: return "lyft";
    case PairSource::kUnknown: break;
  }
  return "unknown";
}

PairSource pair_source_from_name(std::string_view name) {
  for (PairSource s : {PairSource::kUnknown, PairSource::kNuplan, PairSource::kWaymo, PairSource::kLyft})
    if (pair_source_name(s) == name) return s;
  throw std::invalid_argument("unknown pair source '" + std::string(name) +
                              "' (expected nuplan, waymo, lyft or unknown)");
}

}  // namespace up
