// `uniplanner bench gftm`: the GFTM pre-training step that `train`'s phase I runs
// (GftmPretrainingModel::forward_backward of core/model/gftm_pretraining.h: LSTM + GRU over 20
// steps, max over time, fusion, head, L_Plan, backward; then dist::DataParallel's gradient sync and
// AdamW, as phases/phase_runner.cpp's step) on random data, one thread per rank as in training,
// timed after warm-up steps. Prints the configuration, seconds per step, GFLOP/s
// (gftm_step_flops) and samples_per_s= last. tests/bench/gftm_vs_torch.sh runs it beside the same
// step in PyTorch.
//
// Under mpirun it is data-parallel (dist/data_parallel.h): every rank trains on its own --batch
// samples, the gradients are all-reduced in buckets overlapped with backward, and samples_per_s
// is the GLOBAL rate (world x batch / the slowest rank's seconds per step). It then also prints
// exposed_comm_fraction= (time a step waited in the gradient sync / step time, mean over ranks)
// and allreduce_efficiency= (launch/sync_benchmark.h). tests/bench/scaling.sh compares 1 and 2 ranks.
// With --split-wait a timed barrier before the sync first absorbs the ranks' compute imbalance
// (imbalance_fraction=), so exposed_comm_fraction= is then the communication alone.
// Every run also prints, per rank, the mean seconds per timed step of each part of the step:
//   step_parts rank=R forward=F backward=B sync=S optimizer=O step=T reducer_cpu=C
// (sync = DataParallel::finish_gradients, the whole sync a step waits for, scaling included;
// step = the wall time of the step, so step - the parts is begin_step, end_step and the barrier;
// reducer_cpu = the CPU time the reduction thread used in the step, taken from the compute cores).
#include "core/model/gftm_pretraining.h"
#include "core/optim/adamw.h"
#include "dist/data_parallel.h"
#include "launch/bench_registry.h"
#include "launch/sync_benchmark.h"

#include <Eigen/Core>

#include <array>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace up::launch {
namespace {

struct GftmBenchOptions {
  int64_t batch = 1000;
  int64_t hidden = 256;
  int64_t steps = 5;
  int64_t warmup = 1;
  double bucket_mb = 1.0;         // gradient bucket size
  bool no_overlap = false;        // start every bucket after backward (the no-overlap baseline)
  std::string engine = "thread";  // dist/bucket_reducer.h: thread | nonblocking
  int64_t progress_us = 100;
  int sync_rounds = 20;     // rounds of the allreduce-efficiency measurement
  bool split_wait = false;  // time a barrier before the sync: imbalance apart from communication
};

Tensor random_normal(Shape shape, Rng& rng, float scale) {
  Tensor t(std::move(shape));
  for (int64_t k = 0; k < t.numel(); ++k) t[k] = rng.normal() * scale;
  return t;
}

dist::DataParallelConfig data_parallel_config(const GftmBenchOptions& o) {
  dist::DataParallelConfig config;
  config.sync = {.bucket_bytes = static_cast<int64_t>(o.bucket_mb * 1024.0 * 1024.0),
                 .overlap = !o.no_overlap,
                 .engine = o.engine == "nonblocking" ? dist::ReductionEngine::kNonblocking
                                                     : dist::ReductionEngine::kReductionThread,
                 .progress_interval = std::chrono::microseconds(o.progress_us)};
  return config;
}

// Seconds summed over the timed steps of one rank.
struct StepParts {
  double forward = 0.0, backward = 0.0, sync = 0.0, optimizer = 0.0, step = 0.0;
  double reducer_cpu = 0.0;  // CPU time of the reduction (or progress) thread
};

// One `step_parts` line per rank, printed by rank 0 (means per timed step).
void print_step_parts(const dist::Communicator& comm, const StepParts& mine, int64_t steps) {
  const std::array<double, 6> local = {mine.forward,   mine.backward, mine.sync,
                                       mine.optimizer, mine.step,     mine.reducer_cpu};
  std::vector<double> all(local.size() * static_cast<size_t>(comm.size()));  // (world, 6)
  comm.allgather(std::span<const double>(local), std::span<double>(all));
  if (!comm.is_root()) return;
  const double n = static_cast<double>(steps);
  for (int r = 0; r < comm.size(); ++r) {
    const double* p = all.data() + static_cast<size_t>(r) * local.size();
    std::printf(
        "step_parts rank=%d forward=%.6f backward=%.6f sync=%.6f optimizer=%.6f step=%.6f "
        "reducer_cpu=%.6f\n",
        r, p[0] / n, p[1] / n, p[2] / n, p[3] / n, p[4] / n, p[5] / n);
  }
}

// The figures only a data-parallel run has: bucket layout, exposed communication, efficiency.
void print_sync_figures(const dist::Communicator& comm, ParameterStore& store, const GftmBenchOptions& o,
                        double sync_seconds, double imbalance_seconds, double step_seconds) {
  const auto mean_fraction = [&](double seconds) {
    return comm.allreduce(seconds / step_seconds, dist::ReduceOp::kSum) / comm.size();
  };
  const double exposed = mean_fraction(sync_seconds);
  const double imbalance = mean_fraction(imbalance_seconds);
  const SyncBandwidth bandwidth = measure_sync_bandwidth(comm, store, data_parallel_config(o).sync, o.sync_rounds);
  if (!comm.is_root()) return;
  std::printf("buckets=%d gradient_bytes=%lld overlap=%d engine=%s\n", bandwidth.buckets,
              static_cast<long long>(bandwidth.bytes), o.no_overlap ? 0 : 1, o.engine.c_str());
  std::printf("sync_seconds=%.6f raw_allreduce_seconds=%.6f (median of %d rounds each, side by side)\n",
              bandwidth.trainer_seconds, bandwidth.raw_seconds, o.sync_rounds);
  if (o.split_wait) std::printf("imbalance_fraction=%.4f\n", imbalance);
  std::printf("exposed_comm_fraction=%.4f\n", exposed);
  std::printf("allreduce_efficiency=%.3f\n", bandwidth.efficiency());
}

int run_gftm_bench(const GftmBenchOptions& o) {
  dist::Communicator comm;
  const GftmConfig config{.hidden = o.hidden};
  ParameterStore store;
  Rng rng(42);
  GftmPretrainingModel model(store, config, rng);
  AdamW adamw(store, {.lr = 2e-3f});
  Rng data_rng(43, static_cast<uint64_t>(comm.rank()));  // every rank its own samples
  const Tensor history = random_normal({o.batch, 20, config.history_features}, data_rng, 1.0f);
  const Tensor future = random_normal({o.batch, config.future_steps, config.future_features}, data_rng, 2.0f);
  dist::DataParallel dp(comm, store, data_parallel_config(o));
  dp.broadcast_parameters();
  using Clock = std::chrono::steady_clock;
  Clock::time_point start = Clock::now();
  float loss = 0.0f;
  double sync_seconds = 0.0;       // time the timed steps waited in finish_gradients
  double imbalance_seconds = 0.0;  // --split-wait: time in the barrier before it
  StepParts parts;
  const auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  for (int64_t step = 0; step < o.warmup + o.steps; ++step) {
    if (step == o.warmup) {
      comm.barrier();
      start = Clock::now();
      sync_seconds = imbalance_seconds = 0.0;
      parts = StepParts();
    }
    const Clock::time_point step_start = Clock::now();
    dp.begin_step(step);
    loss = model.forward_backward(history, future);
    parts.forward += model.last_step_times().forward_seconds;
    parts.backward += model.last_step_times().backward_seconds;
    if (o.split_wait) {
      const Clock::time_point arrived = Clock::now();
      comm.barrier();
      imbalance_seconds += seconds_since(arrived);
    }
    Clock::time_point part_start = Clock::now();
    const dist::StepOutcome outcome = dp.finish_gradients(loss);
    parts.sync += seconds_since(part_start);
    sync_seconds += outcome.sync.finish_seconds;
    parts.reducer_cpu += outcome.sync.helper_cpu_seconds;
    part_start = Clock::now();
    if (outcome.apply) adamw.step();
    parts.optimizer += seconds_since(part_start);
    dp.end_step();
    parts.step += seconds_since(step_start);
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  const double seconds = comm.allreduce(elapsed, dist::ReduceOp::kMax) / static_cast<double>(o.steps);
  const double global_batch = static_cast<double>(o.batch * comm.size());
  print_step_parts(comm, parts, o.steps);
  if (comm.size() > 1) print_sync_figures(comm, store, o, sync_seconds, imbalance_seconds, elapsed);
  if (!comm.is_root()) return 0;
  const double flops = gftm_step_flops(config, o.batch, 20);
  std::printf("bench=gftm batch=%lld hidden=%lld steps=%lld parameters=%lld simd=%s\n", static_cast<long long>(o.batch),
              static_cast<long long>(o.hidden), static_cast<long long>(o.steps), static_cast<long long>(store.numel()),
              Eigen::SimdInstructionSetsInUse());
  std::printf("world_size=%d global_batch=%.0f\n", comm.size(), global_batch);
  std::printf("last_loss=%.6f\n", static_cast<double>(loss));
  std::printf("seconds_per_step=%.6f\n", seconds);
  std::printf("gflop_per_step=%.3f\n", flops * 1e-9);
  std::printf("gflops=%.2f\n", flops * 1e-9 / seconds);  // per rank
  std::printf("samples_per_s=%.1f\n", global_batch / seconds);
  return 0;
}

BenchRegistrar registrar(
    "gftm", "GFTM pre-training step: LSTM+GRU, fusion, head, L_Plan, backward, AdamW", [](CLI::App& app) {
      auto o = std::make_shared<GftmBenchOptions>();
      app.add_option("--batch", o->batch, "samples per step (per rank under mpirun)")->check(CLI::PositiveNumber);
      app.add_option("--hidden", o->hidden, "d, the GFTM width")->check(CLI::PositiveNumber);
      app.add_option("--steps", o->steps, "timed steps")->check(CLI::PositiveNumber);
      app.add_option("--warmup", o->warmup, "untimed steps first")->check(CLI::NonNegativeNumber);
      app.add_option("--bucket-mb", o->bucket_mb, "data-parallel gradient bucket size (MiB)")
          ->check(CLI::PositiveNumber);
      app.add_flag("--no-overlap", o->no_overlap, "all-reduce only after backward (baseline)");
      app.add_option("--engine", o->engine, "gradient reduction engine")
          ->check(CLI::IsMember({"thread", "nonblocking"}));
      app.add_option("--progress-us", o->progress_us, "nonblocking engine: progress-thread interval, 0 = off")
          ->check(CLI::NonNegativeNumber);
      app.add_flag("--split-wait", o->split_wait,
                   "barrier before the sync: report compute imbalance apart from communication");
      app.add_option("--sync-rounds", o->sync_rounds, "rounds of the allreduce-efficiency measurement")
          ->check(CLI::PositiveNumber);
      return CommandRunner([o] { return run_gftm_bench(*o); });
    });

}  // namespace
}  // namespace up::launch
