#include "core/model/gmm_loss.h"

#include "core/nn/softmax.h"
#include "core/tensor/tensor_ops.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace up {

namespace {

constexpr const char* kName = "gmm_loss";

// argmin_m mean_t ||mu[b,n,m,t] − gt[b,n,t,:2]|| for every (b, n).
std::vector<int64_t> best_modes(const Tensor& gmm, const Tensor& gt) {
  const int64_t agents = gmm.dim(0) * gmm.dim(1), modes = gmm.dim(2), steps = gmm.dim(3);
  const int64_t columns = gt.dim(3);
  std::vector<int64_t> best(static_cast<size_t>(agents));
  for (int64_t a = 0; a < agents; ++a) {
    double best_distance = INFINITY;
    for (int64_t m = 0; m < modes; ++m) {
      double distance = 0.0;
      for (int64_t t = 0; t < steps; ++t) {
        const float* mu = gmm.data() + ((a * modes + m) * steps + t) * 4;
        const float* truth = gt.data() + (a * steps + t) * columns;
        distance += std::hypot(mu[0] - truth[0], mu[1] - truth[1]);
      }
      if (distance < best_distance) {  // strict: the first minimum wins, as torch.argmin
        best_distance = distance;
        best[static_cast<size_t>(a)] = m;
      }
    }
  }
  return best;
}

float clamp_log_sigma(float s, const GmmLossConfig& c) { return std::clamp(s, c.log_sigma_min, c.log_sigma_max); }

}  // namespace

GmmLossResult gmm_loss_forward(const Tensor& gmm, const Tensor& scores, const Tensor& gt, const GmmLossConfig& config,
                               GmmLossCache* cache) {
  check_shape(gmm, {-1, -1, -1, -1, 4}, kName, "gmm");
  const int64_t batch = gmm.dim(0), agents = gmm.dim(1), modes = gmm.dim(2), steps = gmm.dim(3);
  check_shape(scores, {batch, agents, modes}, kName, "scores");
  check_shape(gt, {batch, agents, steps, -1}, kName, "gt");
  if (gt.dim(3) < 2) check_shape(gt, {batch, agents, steps, 2}, kName, "gt");

  GmmLossResult result;
  result.best_mode = best_modes(gmm, gt);
  Tensor best = gather(gmm, 2, result.best_mode);  // (B, N, 1, T, 4)
  Tensor gt_xy = slice(gt, 3, 0, 2);               // (B, N, T, 2)
  result.best_mode_mu = slice(best, 4, 0, 2).reshaped({batch, agents, steps, 2});

  // L_gmm
  double nll = 0.0;
  for (int64_t i = 0; i < batch * agents * steps; ++i) {
    const float* row = best.data() + i * 4;
    const float* truth = gt_xy.data() + i * 2;
    for (int axis = 0; axis < 2; ++axis) {
      const float s = clamp_log_sigma(row[2 + axis], config);
      const float d = truth[axis] - row[axis];
      nll += s + 0.5 * d * d * std::exp(-2.0f * s);
    }
  }
  result.gmm_nll = static_cast<float>(nll / static_cast<double>(batch * agents * steps));

  // L_score
  Tensor log_p = scores;
  log_softmax_rows_inplace(log_p.matrix());  // (B·N, M)
  std::vector<float> weight(static_cast<size_t>(batch * agents));
  const float eps = config.label_smoothing;
  double ce = 0.0;
  for (int64_t a = 0; a < batch * agents; ++a) {
    weight[static_cast<size_t>(a)] = gt[a * steps * gt.dim(3)] != 0.0f ? 1.0f : 0.0f;
    const float* lp = log_p.data() + a * modes;
    double sum_log_p = 0.0;
    for (int64_t m = 0; m < modes; ++m) sum_log_p += lp[m];
    const double loss =
        -(1.0 - eps) * lp[result.best_mode[static_cast<size_t>(a)]] - eps / static_cast<double>(modes) * sum_log_p;
    ce += weight[static_cast<size_t>(a)] * loss;
  }
  result.score_ce = static_cast<float>(ce / static_cast<double>(batch * agents));
  result.loss = result.gmm_nll + result.score_ce;

  if (cache) {
    log_p.matrix() = log_p.matrix().array().exp().matrix();
    *cache = GmmLossCache{gmm.shape(),      result.best_mode,  std::move(best), std::move(gt_xy),
                          std::move(log_p), std::move(weight), config};
  }
  return result;
}

GmmLossGrads gmm_loss_backward(float d_loss, const GmmLossCache& cache) {
  const int64_t batch = cache.gmm_shape[0], agents = cache.gmm_shape[1];
  const int64_t modes = cache.gmm_shape[2], steps = cache.gmm_shape[3];
  const GmmLossConfig& config = cache.config;

  // L_gmm: dmu = −d e^{−2s} ; ds = 1 − d² e^{−2s} inside the clamp, 0 outside
  Tensor d_best(cache.best.shape());  // (B, N, 1, T, 4)
  const float nll_scale = d_loss / static_cast<float>(batch * agents * steps);
  for (int64_t i = 0; i < batch * agents * steps; ++i) {
    const float* row = cache.best.data() + i * 4;
    const float* truth = cache.gt_xy.data() + i * 2;
    float* grad = d_best.data() + i * 4;
    for (int axis = 0; axis < 2; ++axis) {
      const float raw = row[2 + axis];
      const float s = clamp_log_sigma(raw, config);
      const float d = truth[axis] - row[axis];
      const float inv_var = std::exp(-2.0f * s);
      grad[axis] = -nll_scale * d * inv_var;
      const bool inside = raw >= config.log_sigma_min && raw <= config.log_sigma_max;
      grad[2 + axis] = inside ? nll_scale * (1.0f - d * d * inv_var) : 0.0f;
    }
  }
  GmmLossGrads grads;
  grads.gmm = gather_backward(d_best, cache.gmm_shape, 2, cache.best_mode);

  // L_score: dscores = w (p − target) / (B N), target = (1 − ε) onehot(best) + ε / M
  grads.scores = Tensor({batch, agents, modes});
  const float eps = config.label_smoothing;
  const float ce_scale = d_loss / static_cast<float>(batch * agents);
  for (int64_t a = 0; a < batch * agents; ++a) {
    const float w = cache.score_weight[static_cast<size_t>(a)] * ce_scale;
    const int64_t best = cache.best_mode[static_cast<size_t>(a)];
    for (int64_t m = 0; m < modes; ++m) {
      const float target = (m == best ? 1.0f - eps : 0.0f) + eps / static_cast<float>(modes);
      grads.scores[a * modes + m] = w * (cache.probabilities[a * modes + m] - target);
    }
  }
  return grads;
}

}  // namespace up
