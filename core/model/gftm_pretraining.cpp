#include "core/model/gftm_pretraining.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace up {

GftmPretrainingModel::GftmPretrainingModel(ParameterStore& store, GftmConfig config, Rng& rng)
    : gftm_(store, config, rng), head_(store, config, rng) {}

float GftmPretrainingModel::forward_backward(const Tensor& history, const Tensor& future, int64_t step) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const Tensor predicted = head_.forward(gftm_.forward(history, &gftm_cache_), &head_cache_);
  const float loss = plan_loss_forward(predicted, future, &loss_cache_);
  const Clock::time_point forward_done = Clock::now();
  if (!std::isfinite(loss))
    throw std::runtime_error("GFTM pre-training step " + std::to_string(step) + ": L_Plan is not finite (" +
                             std::to_string(loss) + ")");
  gftm_.backward(head_.backward(plan_loss_backward(1.0f, loss_cache_), head_cache_), gftm_cache_);
  times_ = {.forward_seconds = std::chrono::duration<double>(forward_done - start).count(),
            .backward_seconds = std::chrono::duration<double>(Clock::now() - forward_done).count()};
  return loss;
}

Tensor GftmPretrainingModel::predict(const Tensor& history) const {
  return head_.forward(gftm_.forward(history, nullptr), nullptr);
}

// ---------------------------------------------------------------------------------------------
// Threaded step
// ---------------------------------------------------------------------------------------------
namespace {
// Rows [begin, end) of a (N, ...) tensor.
Tensor leading_rows(const Tensor& x, int64_t begin, int64_t end) {
  Shape shape = x.shape();
  const int64_t row = x.numel() / shape[0];
  shape[0] = end - begin;
  return Tensor(shape, std::vector<float>(x.data() + begin * row, x.data() + end * row));
}
}  // namespace

struct ThreadedGftmPretraining::Replica {
  ParameterStore store;
  std::unique_ptr<GftmPretrainingModel> model;
  float loss = 0.0f;
  std::exception_ptr failure;  // set by the replica's thread, read after the join
};

ThreadedGftmPretraining::ThreadedGftmPretraining(ParameterStore& store, GftmConfig config, Rng& rng,
                                                 int threads)
    : store_(store), model_(store, config, rng) {
  if (threads < 1) throw std::invalid_argument("ThreadedGftmPretraining: threads must be >= 1");
  for (int r = 1; r < threads; ++r) {
    auto replica = std::make_unique<Replica>();
    Rng unused(0);
    replica->model = std::make_unique<GftmPretrainingModel>(replica->store, config, unused);
    replicas_.push_back(std::move(replica));
  }
}

ThreadedGftmPretraining::~ThreadedGftmPretraining() = default;

float ThreadedGftmPretraining::forward_backward(const Tensor& history, const Tensor& future, int64_t step) {
  if (replicas_.empty()) return model_.forward_backward(history, future, step);
  const int64_t batch = history.dim(0), shards = threads();
  if (batch < shards)
    throw std::invalid_argument("ThreadedGftmPretraining: batch " + std::to_string(batch) +
                                " is smaller than " + std::to_string(shards) + " threads");
  auto shard_begin = [&](int64_t r) { return r * batch / shards; };
  std::vector<std::thread> workers;
  for (size_t r = 0; r < replicas_.size(); ++r) {
    Replica& replica = *replicas_[r];
    std::copy(store_.values().begin(), store_.values().end(), replica.store.values().begin());
    for (const ParameterInfo& info : store_.infos()) replica.store.set_frozen(info.name, info.frozen);
    replica.store.zero_grad();
    const int64_t begin = shard_begin(static_cast<int64_t>(r) + 1),
                  end = shard_begin(static_cast<int64_t>(r) + 2);
    replica.failure = nullptr;
    workers.emplace_back([&replica, &history, &future, begin, end, step] {
      try {
        replica.loss = replica.model->forward_backward(leading_rows(history, begin, end),
                                                       leading_rows(future, begin, end), step);
      } catch (...) {
        replica.failure = std::current_exception();
      }
    });
  }
  // Shard 0 on this thread, into a zeroed copy of the gradients so that the weighting is uniform.
  const std::vector<float> accumulated(store_.grads().begin(), store_.grads().end());
  store_.zero_grad();
  float loss0 = 0.0f;
  std::exception_ptr failure;
  try {
    loss0 = model_.forward_backward(leading_rows(history, 0, shard_begin(1)),
                                    leading_rows(future, 0, shard_begin(1)), step);
  } catch (...) {
    failure = std::current_exception();
  }
  for (std::thread& w : workers) w.join();
  for (const auto& replica : replicas_)
    if (!failure) failure = replica->failure;
  if (failure) std::rethrow_exception(failure);
  // store grads = accumulated + Σ_r (n_r / B) g_r
  const float w0 = static_cast<float>(shard_begin(1)) / static_cast<float>(batch);
  float* grad = store_.grads().data();
  for (size_t k = 0; k < accumulated.size(); ++k) grad[k] = accumulated[k] + w0 * grad[k];
  float loss = w0 * loss0;
  for (size_t r = 0; r < replicas_.size(); ++r) {
    const int64_t n = shard_begin(static_cast<int64_t>(r) + 2) - shard_begin(static_cast<int64_t>(r) + 1);
    const float w = static_cast<float>(n) / static_cast<float>(batch);
    const float* g = replicas_[r]->store.grads().data();
    for (size_t k = 0; k < accumulated.size(); ++k) grad[k] += w * g[k];
    loss += w * replicas_[r]->loss;
  }
  return loss;
}

double gftm_step_flops(const GftmConfig& config, int64_t batch, int64_t history_steps) {
  const double B = static_cast<double>(batch), T = static_cast<double>(history_steps);
  const double I = static_cast<double>(config.history_features), H = static_cast<double>(config.hidden);
  const double out = static_cast<double>(config.future_steps * config.future_features);
  // Recurrent branches (G gates): forward x W_ih^T and h W_hh^T over T steps; backward
  // dh = da W_hh, dW_hh and dW_ih (no dx: the history is data).
  auto branch = [&](double G) { return 2.0 * B * T * G * H * (I + H) + 2.0 * B * T * G * H * (2.0 * H + I); };
  // Linear layers: forward, dW and dx each one GEMM of the same size.
  const double linear = 3.0 * 2.0 * B * (2.0 * H * H + H * 2.0 * H + 2.0 * H * out);
  return branch(4.0) + branch(3.0) + linear;
}

}  // namespace up
