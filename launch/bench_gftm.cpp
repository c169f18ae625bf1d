// `uniplanner bench gftm`: the GFTM pre-training step (LSTM + GRU over 20 steps, max over time,
// fusion, head, L_Plan, backward, AdamW) on random data, timed after warm-up steps.
// --threads T splits each batch over T threads (core/gftm_pretraining.h); each runs Eigen on one
// core. Prints the configuration, seconds per step, GFLOP/s (core/gftm_pretraining.h's count) and
// samples_per_s= last. tests/bench/gftm_vs_torch.sh runs it beside the same step in PyTorch.
#include <Eigen/Core>
#include <chrono>
#include <cstdio>
#include <memory>

#include "core/adamw.h"
#include "core/allocation_policy.h"
#include "core/gftm_pretraining.h"
#include "launch/bench_registry.h"

namespace up::launch {
namespace {

struct GftmBenchOptions {
  int64_t batch = 1000;
  int64_t hidden = 256;
  int64_t steps = 5;
  int64_t warmup = 1;
  int threads = 1;
};

Tensor random_normal(Shape shape, Rng& rng, float scale) {
  Tensor t(std::move(shape));
  for (int64_t k = 0; k < t.numel(); ++k) t[k] = rng.normal() * scale;
  return t;
}

int run_gftm_bench(const GftmBenchOptions& o) {
  keep_freed_memory_for_reuse();  // per-step tensors reuse warm pages (core/allocation_policy.h)
  const GftmConfig config{.hidden = o.hidden};
  ParameterStore store;
  Rng rng(42);
  ThreadedGftmPretraining model(store, config, rng, o.threads);  // one batch shard per thread
  AdamW adamw(store, {.lr = 2e-3f});
  const Tensor history = random_normal({o.batch, 20, config.history_features}, rng, 1.0f);
  const Tensor future = random_normal({o.batch, config.future_steps, config.future_features}, rng, 2.0f);
  using Clock = std::chrono::steady_clock;
  Clock::time_point start = Clock::now();
  float loss = 0.0f;
  for (int64_t step = 0; step < o.warmup + o.steps; ++step) {
    if (step == o.warmup) start = Clock::now();
    store.zero_grad();
    loss = model.forward_backward(history, future, step);
    adamw.step();
  }
  const double seconds =
      std::chrono::duration<double>(Clock::now() - start).count() / static_cast<double>(o.steps);
  const double flops = gftm_step_flops(config, o.batch, 20);
  std::printf("bench=gftm batch=%lld hidden=%lld steps=%lld threads=%d parameters=%lld simd=%s\n",
              static_cast<long long>(o.batch), static_cast<long long>(o.hidden),
              static_cast<long long>(o.steps), model.threads(), static_cast<long long>(store.numel()),
              Eigen::SimdInstructionSetsInUse());
  std::printf("last_loss=%.6f\n", static_cast<double>(loss));
  std::printf("seconds_per_step=%.6f\n", seconds);
  std::printf("gflop_per_step=%.3f\n", flops * 1e-9);
  std::printf("gflops=%.2f\n", flops * 1e-9 / seconds);
  std::printf("samples_per_s=%.1f\n", static_cast<double>(o.batch) / seconds);
  return 0;
}

BenchRegistrar registrar(
    "gftm", "GFTM pre-training step: LSTM+GRU, fusion, head, L_Plan, backward, AdamW", [](CLI::App& app) {
      auto o = std::make_shared<GftmBenchOptions>();
      app.add_option("--batch", o->batch, "samples per step")->check(CLI::PositiveNumber);
      app.add_option("--hidden", o->hidden, "d, the GFTM width")->check(CLI::PositiveNumber);
      app.add_option("--steps", o->steps, "timed steps")->check(CLI::PositiveNumber);
      app.add_option("--warmup", o->warmup, "untimed steps first")->check(CLI::NonNegativeNumber);
      app.add_option("--threads", o->threads, "threads, each running one shard of the batch")
          ->check(CLI::PositiveNumber);
      return CommandRunner([o] { return run_gftm_bench(*o); });
    });

}  // namespace
}  // namespace up::launch
