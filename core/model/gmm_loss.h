// GameFormer's per-level imitation loss (GameFormer/train_utils.py imitation_loss, reference
// ref/gameformer.md §3.1): the Gaussian NLL of each agent's best mode plus the score cross-entropy.
//
// Dimensions: B batch, N agents, M modes, T future steps, C ≥ 2 ground-truth columns (x, y, ...).
//   gmm    (B, N, M, T, 4)  [mu_x, mu_y, log_sigma_x, log_sigma_y], already masked by the caller
//                           (GameFormer zeroes invalid neighbour steps before this loss)
//   scores (B, N, M)        mode logits
//   gt     (B, N, T, C)     ground truth; columns 0, 1 are used
//
//   best[b, n] = argmin_m mean_t ||mu[b,n,m,t] − gt[b,n,t,:2]||_2       (first minimum, no gradient)
//   s = clamp(log_sigma of the best mode, −2, 2),  d = gt_xy − mu_best
//   L_gmm   = mean_{b,n,t} [ s_x + s_y + ½ (d_x² e^{−2 s_x} + d_y² e^{−2 s_y}) ]
//   L_score = mean_{b,n} [gt[b,n,0,0] ≠ 0] · CE(scores[b,n], best[b,n], label_smoothing ε = 0.2)
//             with CE = −(1 − ε) log p_best − (ε / M) Σ_m log p_m
//   loss = L_gmm + L_score
// The clamp passes gradient for s inside [−2, 2] inclusive (torch.clamp), none outside.
#pragma once

#include "core/tensor/tensor.h"

#include <cstdint>
#include <vector>

namespace up {

struct GmmLossConfig {
  float label_smoothing = 0.2f;
  float log_sigma_min = -2.0f;
  float log_sigma_max = 2.0f;
};

struct GmmLossResult {
  float loss = 0.0f;  // gmm_nll + score_ce
  float gmm_nll = 0.0f;
  float score_ce = 0.0f;
  std::vector<int64_t> best_mode;  // (B, N)
  Tensor best_mode_mu;             // (B, N, T, 2)
};

struct GmmLossCache {
  Shape gmm_shape;                  // (B, N, M, T, 4)
  std::vector<int64_t> best_mode;   // (B, N)
  Tensor best;                      // (B, N, 1, T, 4) the best mode's rows of gmm
  Tensor gt_xy;                     // (B, N, T, 2)
  Tensor probabilities;             // (B, N, M) softmax(scores)
  std::vector<float> score_weight;  // (B, N) 1 when gt[b,n,0,0] ≠ 0
  GmmLossConfig config;
};

struct GmmLossGrads {
  Tensor gmm;     // (B, N, M, T, 4), zero outside the best modes
  Tensor scores;  // (B, N, M)
};

GmmLossResult gmm_loss_forward(const Tensor& gmm, const Tensor& scores, const Tensor& gt, const GmmLossConfig& config,
                               GmmLossCache* cache);
// d_loss is the gradient of the total with respect to `loss` (1 for a plain sum of losses).
GmmLossGrads gmm_loss_backward(float d_loss, const GmmLossCache& cache);

}  // namespace up
