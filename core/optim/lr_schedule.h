// MultiStepLR, as torch.optim.lr_scheduler.MultiStepLR: the learning rate of epoch e is
//   base_lr · γ^(number of milestones ≤ e)        (a repeated milestone counts twice)
#pragma once

#include <cstdint>
#include <vector>

namespace up {

class MultiStepLr {
 public:
  MultiStepLr(float base_lr, std::vector<int64_t> milestones, float gamma = 0.1f);
  float lr_at(int64_t epoch) const;

 private:
  float base_lr_;
  std::vector<int64_t> milestones_;  // sorted ascending
  float gamma_;
};

}  // namespace up
