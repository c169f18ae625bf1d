#include "phases/phase_runner.h"

#include "core/optim/adamw.h"
#include "core/optim/gradient_clipping.h"
#include "core/optim/lr_schedule.h"
#include "core/tensor/random.h"
#include "dist/agreed_step.h"
#include "phases/stop_signal.h"
#include "phases/test_fault_injection.h"
#include "phases/training_batches.h"
#include "storage/record_log.h"
#include "storage/sha256.h"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace up::phases {
namespace {

using Clock = std::chrono::steady_clock;

// The mutable state of a phase between steps: exactly what a checkpoint holds.
struct LoopState {
  int64_t epoch = 0;          // current epoch (completed epochs)
  int64_t position = 0;       // batches of the current epoch done
  int64_t step = 0;           // optimiser steps in the phase
  Rng step_seeds;             // draws each step's seed
  double epoch_loss_sum = 0;  // sum of the current epoch's step losses (applied steps only)
  int64_t epoch_applied = 0;  // steps of the current epoch whose update was applied
  int64_t skipped = 0;        // steps of the phase skipped on every rank (non-finite)
  double last_epoch_loss = std::numeric_limits<double>::quiet_NaN();
};

storage::CheckpointTensor moment_tensor(const char* name, std::span<const float> values) {
  return {name, {static_cast<int64_t>(values.size())}, false, std::vector<float>(values.begin(), values.end())};
}

storage::CheckpointState make_checkpoint(const PhaseRunSettings& settings, const ParameterStore& store, AdamW& adam,
                                         const LoopState& loop, float lr, int world_size, bool complete,
                                         const std::vector<storage::NamedValue>& metrics) {
  storage::CheckpointState s;
  s.config_text = settings.config_text;
  s.config_sha256 = storage::sha256_hex(settings.config_text);
  s.phase = std::string(phase_name(settings.phase));
  s.phase_fingerprint = settings.fingerprint;
  s.phase_complete = complete;
  s.epoch = loop.epoch;
  s.step = loop.step;
  s.sampler_epoch = loop.epoch;
  s.sampler_position = loop.position;
  s.world_size = world_size;
  s.rng_states = {{"step_seeds", loop.step_seeds.state()}};
  s.parameters = storage::snapshot_parameters(store);
  s.optimizer_step = adam.steps_taken();
  s.optimizer_tensors = {moment_tensor("exp_avg", adam.exp_avg()), moment_tensor("exp_avg_sq", adam.exp_avg_sq())};
  s.lr_schedule_epoch = loop.epoch;
  s.learning_rate = lr;
  s.metrics = metrics;
  s.metrics.push_back({"epoch_loss_sum", loop.epoch_loss_sum});
  s.metrics.push_back({"epoch_applied_steps", static_cast<double>(loop.epoch_applied)});
  s.metrics.push_back({"skipped_steps", static_cast<double>(loop.skipped)});
  s.metrics.push_back({"last_epoch_loss", loop.last_epoch_loss});
  return s;
}

void restore_loop(const storage::CheckpointState& s, const std::string& path, ParameterStore& store, AdamW& adam,
                  LoopState& loop, int world_size) {
  if (s.world_size != world_size)
    throw std::runtime_error(path + ": written by " + std::to_string(s.world_size) + " ranks, this run has " +
                             std::to_string(world_size) + " (exact resume needs the same number of ranks)");
  storage::restore_parameters(store, s.parameters, path, true);
  if (s.optimizer_tensors.size() != 2 || s.optimizer_tensors[0].values.size() != adam.exp_avg().size() ||
      s.optimizer_tensors[1].values.size() != adam.exp_avg_sq().size())
    throw std::runtime_error(path + ": optimizer moments do not match the model's " + std::to_string(store.numel()) +
                             " parameters");
  std::copy(s.optimizer_tensors[0].values.begin(), s.optimizer_tensors[0].values.end(), adam.exp_avg().begin());
  std::copy(s.optimizer_tensors[1].values.begin(), s.optimizer_tensors[1].values.end(), adam.exp_avg_sq().begin());
  adam.set_steps_taken(s.optimizer_step);
  loop.epoch = s.sampler_epoch;
  loop.position = s.sampler_position;
  loop.step = s.step;
  if (s.rng_states.size() != 1 || s.rng_states[0].name != "step_seeds")
    throw std::runtime_error(path + ": missing the step_seeds generator state");
  loop.step_seeds.set_state(s.rng_states[0].state);
  loop.epoch_loss_sum = metric_value(s.metrics, "epoch_loss_sum");
  const double applied = metric_value(s.metrics, "epoch_applied_steps");  // NaN in older checkpoints
  loop.epoch_applied = std::isnan(applied) ? loop.position : static_cast<int64_t>(applied);
  const double skipped = metric_value(s.metrics, "skipped_steps");
  loop.skipped = std::isnan(skipped) ? 0 : static_cast<int64_t>(skipped);
  loop.last_epoch_loss = metric_value(s.metrics, "last_epoch_loss");
}

// Everything that varies per step of the loop, kept in one place.
class PhaseLoop {
 public:
  PhaseLoop(PhaseModel& model, const PhaseRunSettings& settings, const RunDirectory& run_dir,
            const dist::Communicator& comm)
      : model_(model),
        settings_(settings),
        run_dir_(run_dir),
        comm_(comm),
        name_(phase_name(settings.phase)),
        adam_(model.store(), AdamWConfig{.lr = static_cast<float>(settings.schedule.lr),
                                         .weight_decay = static_cast<float>(settings.schedule.weight_decay)}),
        schedule_(static_cast<float>(settings.schedule.lr), settings.schedule.lr_milestones,
                  static_cast<float>(settings.schedule.lr_gamma)),
        batches_(model, settings.schedule.batch_size,
                 splitmix64(settings.seed ^ (static_cast<uint64_t>(settings.phase) + 1)), comm.rank(), comm.size()),
        steps_per_epoch_(batches_.steps_per_epoch()),
        data_parallel_(comm, model.store(), settings.data_parallel),
        fault_(TestFaultInjection::from_environment()) {
    loop_.step_seeds = Rng(settings.seed, 0x5eed0000u + static_cast<uint64_t>(settings.phase));
  }

  void resume_if_possible() {
    std::string path;
    auto state = newest_good_checkpoint(run_dir_.step_checkpoints(settings_.phase), settings_.fingerprint, &path);
    if (state) restore_loop(*state, path, model_.store(), adam_, loop_, comm_.size());
    data_parallel_.broadcast_parameters();  // every rank continues from rank 0's parameters
    if (state && comm_.is_root())
      spdlog::info("[{}] resuming from {} (epoch {}, step {})", name_, path, loop_.epoch, loop_.step);
  }

  // Returns false when a stop was requested (after checkpointing).
  bool train() {
    const int64_t total_steps = settings_.schedule.epochs * steps_per_epoch_;
    started_ = Clock::now();
    start_step_ = loop_.step;
    while (loop_.epoch < settings_.schedule.epochs) {
      batches_.start_epoch(loop_.epoch, loop_.position);
      const float lr = schedule_.lr_at(loop_.epoch);
      while (loop_.position < steps_per_epoch_) {
        if (stop_agreed()) return stop(lr);
        const double loss = train_step(lr);
        if (std::isnan(loss)) {
          ++loop_.skipped;
        } else {
          loop_.epoch_loss_sum += loss;
          ++loop_.epoch_applied;
        }
        ++loop_.position;
        ++loop_.step;
        log_progress(loss, total_steps);
        if (settings_.checkpoint.every_steps > 0 && loop_.step % settings_.checkpoint.every_steps == 0)
          write_step_checkpoint(lr);
      }
      finish_epoch(lr);
    }
    return true;  // a stop requested now is honoured at the next phase's first step
  }

  PhaseResult finish() {
    data_parallel_.check_parameters();  // throws naming the ranks that differ
    PhaseResult result;
    result.metrics = {{"final_loss", loop_.last_epoch_loss}, {"skipped_steps", static_cast<double>(loop_.skipped)}};
    for (const storage::NamedValue& metric : evaluate_heldout(model_, comm_)) result.metrics.push_back(metric);
    result.final_checkpoint = run_dir_.final_checkpoint(settings_.phase);
    dist::run_on_root_agreed(comm_, "writing the final checkpoint", [&] {
      storage::write_checkpoint(result.final_checkpoint,
                                make_checkpoint(settings_, model_.store(), adam_, loop_, schedule_.lr_at(loop_.epoch),
                                                comm_.size(), true, result.metrics));
      nlohmann::json line{{"event", "evaluation"}, {"phase", name_}, {"step", loop_.step}};
      for (const storage::NamedValue& metric : result.metrics) line[metric.name] = metric.value;
      storage::append_record(run_dir_.metrics(settings_.phase), line.dump());
      run_dir_.prune_step_checkpoints(settings_.phase, 0);  // the final one supersedes them
    });
    return result;
  }

 private:
  // One optimiser step on this rank's next batch through dist::DataParallel: the buckets of the
  // gradient block are summed over the ranks while backward runs (in the same order on every
  // rank, so a run is reproducible bit for bit) and scaled by 1 / world size. Returns the loss
  // averaged over the ranks, or NaN when every rank skipped the step (a non-finite loss or
  // gradient on some rank; with dist.non_finite=stop every rank throws instead).
  double train_step(float lr) {
    data_parallel_.begin_step(loop_.step);  // arms the watchdog, zeroes the gradients
    double local_loss = batches_.train_next(loop_.step_seeds.next_u64());
    local_loss = fault_.apply(name_, comm_.rank(), loop_.step, local_loss);
    const dist::StepOutcome outcome = data_parallel_.finish_gradients(static_cast<float>(local_loss));
    if (outcome.apply) {
      if (settings_.schedule.grad_clip > 0) clip_grad_norm(model_.store(), settings_.schedule.grad_clip);
      adam_.step(lr);
    } else {
      spdlog::warn("[{}] {}", name_, outcome.reason);
    }
    data_parallel_.end_step();  // the periodic checksum; disarms the watchdog
    if (!outcome.apply) return std::numeric_limits<double>::quiet_NaN();
    return data_parallel_.mean_over_ranks(local_loss, 1.0);
  }

  bool stop_agreed() const {
    const int32_t any = comm_.allreduce<int32_t>(stop_requested() ? 1 : 0, dist::ReduceOp::kMax);
    return any != 0;
  }

  bool stop(float lr) {
    write_step_checkpoint(lr);
    if (comm_.is_root())
      spdlog::warn("[{}] stop requested: checkpointed at epoch {}, step {}; exiting", name_, loop_.epoch, loop_.step);
    return false;
  }

  void write_step_checkpoint(float lr) {
    dist::run_on_root_agreed(comm_, "writing a step checkpoint", [&] {
      storage::write_checkpoint(run_dir_.step_checkpoint(settings_.phase, loop_.step),
                                make_checkpoint(settings_, model_.store(), adam_, loop_, lr, comm_.size(), false, {}));
      run_dir_.prune_step_checkpoints(settings_.phase, settings_.checkpoint.keep_last);
    });
  }

  void finish_epoch(float lr) {
    loop_.last_epoch_loss = loop_.epoch_loss_sum / static_cast<double>(loop_.epoch_applied);  // NaN if none
    loop_.epoch_loss_sum = 0;
    loop_.epoch_applied = 0;
    loop_.position = 0;
    ++loop_.epoch;
    dist::run_on_root_agreed(comm_, "writing the epoch's metrics", [&] {
      spdlog::info("[{}] epoch {}/{} done: train loss {:.5f}, lr {:.3g}", name_, loop_.epoch, settings_.schedule.epochs,
                   loop_.last_epoch_loss, lr);
      const nlohmann::json line = {{"event", "epoch"},
                                   {"phase", name_},
                                   {"epoch", loop_.epoch},
                                   {"step", loop_.step},
                                   {"train_loss", loop_.last_epoch_loss},
                                   {"lr", lr},
                                   {"world_size", comm_.size()},
                                   {"skipped_steps", loop_.skipped}};
      storage::append_record(run_dir_.metrics(settings_.phase), line.dump());
    });
  }

  void log_progress(double loss, int64_t total_steps) {
    if (!comm_.is_root() || loop_.step % settings_.progress_every_steps != 0) return;
    const double seconds = std::chrono::duration<double>(Clock::now() - started_).count();
    const double steps_per_second = static_cast<double>(loop_.step - start_step_) / std::max(seconds, 1e-9);
    const double samples_per_second = steps_per_second * static_cast<double>(settings_.schedule.batch_size);
    const double eta = static_cast<double>(total_steps - loop_.step) / std::max(steps_per_second, 1e-9);
    spdlog::info("[{}] epoch {}/{} step {}/{} loss {:.5f} {:.1f} samples/s ETA {:.0f}s", name_, loop_.epoch + 1,
                 settings_.schedule.epochs, loop_.step, total_steps, loss, samples_per_second, eta);
  }

  PhaseModel& model_;
  const PhaseRunSettings& settings_;
  const RunDirectory& run_dir_;
  const dist::Communicator& comm_;
  std::string_view name_;
  AdamW adam_;
  MultiStepLr schedule_;
  TrainingBatches batches_;  // this rank's batches, from shards or from memory
  int64_t steps_per_epoch_;  // full batches only: every step sees the same number of examples
  dist::DataParallel data_parallel_;
  TestFaultInjection fault_;
  LoopState loop_;
  Clock::time_point started_;
  int64_t start_step_ = 0;
};

}  // namespace

std::vector<storage::NamedValue> evaluate_heldout(PhaseModel& model, const dist::Communicator& comm) {
  std::vector<int64_t> indices;
  for (int64_t i = comm.rank(); i < model.heldout_size(); i += comm.size()) indices.push_back(i);
  return reduce_metric_sums(model.evaluate(indices), comm);
}

// reduced (names x 2 + 1): [sums..., denominators..., count], summed over the ranks.
std::vector<storage::NamedValue> reduce_metric_sums(const MetricSums& sums, const dist::Communicator& comm) {
  const size_t n = sums.names.size();
  std::vector<double> reduced = sums.sums;
  for (size_t i = 0; i < n; ++i)
    reduced.push_back(sums.weights.empty() ? static_cast<double>(sums.count) : sums.weights[i]);
  reduced.push_back(static_cast<double>(sums.count));
  comm.allreduce(std::span<double>(reduced), dist::ReduceOp::kSum);
  std::vector<storage::NamedValue> metrics;
  for (size_t i = 0; i < n; ++i)
    metrics.push_back({"heldout_" + sums.names[i], reduced[n + i] > 0 ? reduced[i] / reduced[n + i] : std::nan("")});
  metrics.push_back({"heldout_examples", reduced.back()});
  return metrics;
}

double metric_value(const std::vector<storage::NamedValue>& metrics, std::string_view name) {
  for (const storage::NamedValue& metric : metrics)
    if (metric.name == name) return metric.value;
  return std::nan("");
}

PhaseResult run_phase(PhaseModel& model, const PhaseRunSettings& settings, const RunDirectory& run_dir,
                      const dist::Communicator& comm) {
  const std::string_view name = phase_name(settings.phase);
  std::string final_path = run_dir.final_checkpoint(settings.phase);
  std::optional<storage::CheckpointState> done;
  if (std::filesystem::exists(final_path)) done = newest_good_checkpoint({final_path}, settings.fingerprint);
  if (done) {
    if (done->world_size != comm.size() && comm.is_root())
      spdlog::info("[{}] (its result was trained on {} ranks)", name, done->world_size);
    storage::restore_parameters(model.store(), done->parameters, final_path, true);
    if (comm.is_root()) spdlog::info("[{}] already done with this configuration: skipped ({})", name, final_path);
    PhaseResult result{PhaseOutcome::kSkipped, {}, final_path};
    for (const storage::NamedValue& metric : done->metrics)
      if (metric.name == "final_loss" || metric.name.starts_with("heldout_")) result.metrics.push_back(metric);
    return result;
  }
  PhaseLoop loop(model, settings, run_dir, comm);
  loop.resume_if_possible();
  if (!loop.train()) return {PhaseOutcome::kStopped, {}, ""};
  return loop.finish();
}

}  // namespace up::phases
