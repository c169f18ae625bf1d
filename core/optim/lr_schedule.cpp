#include "core/optim/lr_schedule.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace up {

MultiStepLr::MultiStepLr(float base_lr, std::vector<int64_t> milestones, float gamma)
    : base_lr_(base_lr), milestones_(std::move(milestones)), gamma_(gamma) {
  if (!(base_lr >= 0.0f) || !(gamma > 0.0f))
    throw std::invalid_argument("MultiStepLR: base_lr must be >= 0 and gamma > 0");
  std::sort(milestones_.begin(), milestones_.end());
}

float MultiStepLr::lr_at(int64_t epoch) const {
  const auto passed = std::upper_bound(milestones_.begin(), milestones_.end(), epoch) - milestones_.begin();
  return static_cast<float>(base_lr_ * std::pow(static_cast<double>(gamma_), static_cast<double>(passed)));
}

}  // namespace up
