// GameFormer's GMMPredictor (ref/gameformer.md §2.1): per (agent, mode) content -> a Gaussian
// trajectory and a mode logit.
//
//   x (R..., d) -> trajectory (R..., F·4) [mu_x, mu_y, log_sigma_x, log_sigma_y per step]
//                  score      (R..., 1)
//   gaussian = Linear(d, 2d) - ELU - Dropout - Linear(2d, F·4)   (<prefix>.gaussian.0 / .3)
//   score    = Linear(d, d/4) - ELU - Linear(d/4, 1)             (<prefix>.score.0 / .2)
#pragma once

#include "core/model/uniplanner_config.h"
#include "core/nn/activations.h"
#include "core/nn/dropout.h"
#include "core/nn/linear.h"

#include <string>

namespace up::model {

struct GmmPredictorCache {
  LinearCache gaussian_0, gaussian_3, score_0, score_2;
  ActivationCache gaussian_elu, score_elu;
  DropoutCache dropout;
};

struct GmmPrediction {
  Tensor trajectory;  // (R..., F·4)
  Tensor score;       // (R..., 1)
};

class GmmPredictor {
 public:
  GmmPredictor() = default;
  GmmPredictor(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng);
  GmmPrediction forward(const Tensor& x, const DropoutStep& step, GmmPredictorCache* cache) const;
  // -> dx (R..., d)
  Tensor backward(const Tensor& dtrajectory, const Tensor& dscore, const GmmPredictorCache& cache) const;

 private:
  Linear gaussian_0_, gaussian_3_, score_0_, score_2_;
  Dropout dropout_;
};

}  // namespace up::model
