#include "core/data/pair_batch.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace up {

PairBatch stack_pairs(std::span<const TrajectoryPair> pairs) {
  const auto n = static_cast<int64_t>(pairs.size());
  PairBatch batch{Tensor({n, kHistorySteps, kHistoryFeatures}), Tensor({n, kFutureSteps, kFutureFeatures}), {}};
  batch.source.reserve(pairs.size());
  for (int64_t i = 0; i < n; ++i) {
    const TrajectoryPair& p = pairs[static_cast<size_t>(i)];
    std::copy(p.history.begin(), p.history.end(), batch.history.data() + i * p.history.size());
    std::copy(p.future.begin(), p.future.end(), batch.future.data() + i * p.future.size());
    batch.source.push_back(p.source);
  }
  return batch;
}

TrajectoryPair pair_from_batch(const PairBatch& batch, int64_t i) {
  if (i < 0 || i >= batch.size())
    throw std::out_of_range("pair_from_batch: pair " + std::to_string(i) + " of " + std::to_string(batch.size()));
  TrajectoryPair p;
  const float* h = batch.history.data() + i * static_cast<int64_t>(p.history.size());
  const float* f = batch.future.data() + i * static_cast<int64_t>(p.future.size());
  std::copy(h, h + p.history.size(), p.history.begin());
  std::copy(f, f + p.future.size(), p.future.begin());
  p.source = batch.source[static_cast<size_t>(i)];
  return p;
}

void validate_pair(const TrajectoryPair& pair, std::string_view where) {
  auto check = [&](const float* begin, const float* end, const char* name) {
    const float* bad = std::find_if(begin, end, [](float v) { return !std::isfinite(v); });
    if (bad != end)
      throw std::invalid_argument(std::string(where) + ": " + name + " non-finite at flat index " +
                                  std::to_string(bad - begin));
  };
  check(pair.history.data(), pair.history.data() + pair.history.size(), "history");
  check(pair.future.data(), pair.future.data() + pair.future.size(), "future");
}

}  // namespace up
