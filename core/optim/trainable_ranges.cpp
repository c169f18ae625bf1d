#include "core/optim/trainable_ranges.h"

namespace up {

std::vector<ElementRange> trainable_ranges(const ParameterStore& store) {
  std::vector<ElementRange> ranges;
  for (const ParameterInfo& info : store.infos()) {
    if (info.frozen || info.numel == 0) continue;
    if (!ranges.empty() && ranges.back().end == info.offset) ranges.back().end += info.numel;
    else ranges.push_back({info.offset, info.offset + info.numel});
  }
  return ranges;
}

}  // namespace up
