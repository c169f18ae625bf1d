// `uniplanner bench main`: one phase-II training step of the UniPlanner network (frozen GFTM
// prior, S2D mask, encoder, level-k decoder, planner head, L_Main, full backward, AdamW update of
// the trainable parameters; the PyTorch side runs torch.optim.AdamW) on a random scene
// batch at the chosen preset's sizes, timed after a warm-up step. Dropout is on, as in training.
// Prints the configuration, the parameter count, seconds per step, the peak memory per sample
// (peak resident set growth over the step, divided by the batch), the CPU-time rate
// cpu_samples_per_s= (steadier on a shared machine) and the wall-clock samples_per_s= last.
// tests/bench/main_vs_torch.sh runs it beside tests/reference/uniplanner_reference.py bench.
// The preset comes from core/model/uniplanner_config.h (the coordinator's YAML is not read here).
#include "core/model/uniplanner_model.h"
#include "core/optim/adamw.h"
#include "launch/bench_registry.h"

#include <Eigen/Core>
#include <malloc.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

namespace up::launch {
namespace {

struct MainBenchOptions {
  std::string config = "paper";
  int64_t batch = 32;
  int64_t steps = 3;
  int threads = 1;
};

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

Tensor uniform(Shape shape, Rng& rng, float scale) {
  Tensor t(std::move(shape));
  for (int64_t k = 0; k < t.numel(); ++k) t[k] = rng.uniform(-scale, scale);
  return t;
}

// A batch with every token valid: the cost of a full scene (padding only shortens nothing here,
// attention runs over all tokens either way).
SceneBatch random_scene(const model::UniPlannerConfig& c, int64_t B, Rng& rng) {
  SceneBatch s;
  s.ego_agent_past = uniform({B, c.history, 7}, rng, 2.0f);
  s.neighbor_agents_past = uniform({B, c.neighbors, c.history, 11}, rng, 5.0f);
  s.lanes = uniform({B, c.lanes, c.lane_points, 7}, rng, 20.0f);
  s.crosswalks = uniform({B, c.crosswalks, c.crosswalk_points, 3}, rng, 20.0f);
  s.route_lanes = uniform({B, c.route_lanes, c.route_points, 3}, rng, 20.0f);
  s.ego_agent_future = uniform({B, c.future, 3}, rng, 3.0f);
  s.neighbor_agents_future = uniform({B, c.neighbors, c.future, 3}, rng, 5.0f);
  for (int64_t b = 0; b < B; ++b) {  // the ego is at the origin at t0, moving
    float* now = s.ego_agent_past.data() + (b * c.history + c.history - 1) * 7;
    now[0] = now[1] = now[2] = 0.0f;
    now[3] = 3.0f;
  }
  return s;
}

int run_main_bench(const MainBenchOptions& o) {
  Eigen::setNbThreads(o.threads);
  // Activations are large (MBs) and short-lived: by default glibc maps and unmaps each one, and
  // the page faults cost more than the arithmetic (perf: ~20 % of a step in the kernel's fault
  // path). Keeping freed blocks in the heap lets the next step reuse them.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, -1);
  const model::UniPlannerConfig config = model::config_preset(o.config);
  model::UniPlannerModel net(config, 42);
  net.set_mode(model::Mode::kMain);
  AdamW optimizer(net.parameters(), AdamWConfig{});
  Rng rng(7);
  const SceneBatch scene = random_scene(config, o.batch, rng);
  const model::ModelInputs inputs{&scene, nullptr};
  const double rss_before = peak_rss_mb();
  using Clock = std::chrono::steady_clock;
  Clock::time_point start = Clock::now();
  std::clock_t cpu_start = std::clock();
  float loss = 0.0f, masked_share = 0.0f;
  for (int64_t step = 0; step < 1 + o.steps; ++step) {  // step 0 is the warm-up
    if (step == 1) {
      start = Clock::now();
      cpu_start = std::clock();
    }
    net.parameters().zero_grad();
    const model::StepResult r =
        net.train_step(inputs, DropoutStep{.seed = 1, .step = static_cast<uint64_t>(step), .training = true});
    loss = r.loss;
    masked_share = r.s2d_masked_share;
    optimizer.step();
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count() / static_cast<double>(o.steps);
  const double cpu_seconds =
      static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC / static_cast<double>(o.steps);
  const double rss_peak = peak_rss_mb();
  std::printf("bench=main config=%s batch=%lld steps=%lld threads=%d eigen_threads=%d\n", o.config.c_str(),
              static_cast<long long>(o.batch), static_cast<long long>(o.steps), o.threads, Eigen::nbThreads());
  std::printf("parameters=%lld\n", static_cast<long long>(net.parameter_count()));
  std::printf("last_loss=%.6f s2d_masked_share=%.3f\n", static_cast<double>(loss), static_cast<double>(masked_share));
  std::printf("peak_rss_mb=%.1f\n", rss_peak);
  std::printf("memory_per_sample_mb=%.2f\n", (rss_peak - rss_before) / static_cast<double>(o.batch));
  std::printf("seconds_per_step=%.4f cpu_seconds_per_step=%.4f\n", seconds, cpu_seconds);
  // CPU time is the steadier figure on a shared machine (1 thread: CPU time ≈ time on a free core).
  std::printf("cpu_samples_per_s=%.3f\n", static_cast<double>(o.batch) / cpu_seconds);
  std::printf("samples_per_s=%.3f\n", static_cast<double>(o.batch) / seconds);
  return 0;
}

BenchRegistrar registrar("main", "UniPlanner phase-II training step: forward, L_Main, backward", [](CLI::App& app) {
  auto o = std::make_shared<MainBenchOptions>();
  app.add_option("--config", o->config, "model preset: paper or tiny");
  app.add_option("--batch", o->batch, "samples per step")->check(CLI::PositiveNumber);
  app.add_option("--steps", o->steps, "timed steps (after one warm-up step)")->check(CLI::PositiveNumber);
  app.add_option("--threads", o->threads, "Eigen threads")->check(CLI::PositiveNumber);
  return CommandRunner([o] { return run_main_bench(*o); });
});

}  // namespace
}  // namespace up::launch
