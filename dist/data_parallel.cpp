#include "dist/data_parallel.h"

#include <array>

namespace up::dist {

namespace {
std::string rank_list(const std::vector<int>& ranks) {
  std::string text;
  for (int r : ranks) text += (text.empty() ? "" : ", ") + std::to_string(r);
  return text;
}

std::string describe_non_finite(const SyncAgreement& agreement, int64_t step) {
  std::string text = "step " + std::to_string(step) + ":";
  if (!agreement.ranks_with_non_finite_loss.empty())
    text += " non-finite loss on rank(s) " + rank_list(agreement.ranks_with_non_finite_loss) + ";";
  if (!agreement.ranks_with_non_finite_gradient.empty())
    text += " non-finite gradient on rank(s) " + rank_list(agreement.ranks_with_non_finite_gradient) + ";";
  return text;
}
}  // namespace

DataParallel::DataParallel(const Communicator& comm, ParameterStore& store, DataParallelConfig config)
    : comm_(comm), store_(store), config_(config), sync_(comm, store, config.sync) {
  if (config_.step_timeout_seconds > 0.0)
    watchdog_ = std::make_unique<StepWatchdog>(comm_, config_.step_timeout_seconds);
}

void DataParallel::broadcast_parameters() { dist::broadcast_parameters(comm_, store_); }

void DataParallel::begin_step(int64_t step) {
  step_ = step;
  if (watchdog_) watchdog_->arm(step);
  store_.zero_grad();
  sync_.begin_backward();
}

StepOutcome DataParallel::finish_gradients(float local_loss) {
  if (watchdog_) watchdog_->set_phase("gradient all-reduce", true);
  StepOutcome outcome;
  try {
    const SyncAgreement agreement = sync_.finish(local_loss);
    outcome.sync = sync_.stats();
    if (agreement.all_finite()) {
      if (watchdog_) watchdog_->set_phase("optimizer", false);
      return outcome;
    }
    outcome.reason = describe_non_finite(agreement, step_);
    if (config_.on_non_finite == NonFinitePolicy::kStop)
      throw NonFiniteStepError(outcome.reason + " stopping (policy: stop)");
  } catch (const LateGradientError& e) {  // agreed by every rank, like a non-finite step
    outcome.reason = "step " + std::to_string(step_) + ": " + e.what() + ";";
  }
  if (watchdog_) watchdog_->set_phase("optimizer", false);
  outcome.apply = false;
  outcome.reason += " step skipped on every rank";
  ++skipped_steps_;
  store_.zero_grad();
  return outcome;
}

void DataParallel::end_step() {
  if (config_.checksum_every_steps > 0 && (step_ + 1) % config_.checksum_every_steps == 0) {
    if (watchdog_) watchdog_->set_phase("parameter checksum", true);
    check_parameters();
  }
  if (watchdog_) watchdog_->disarm();
}

void DataParallel::check_parameters() { check_parameters_agree(comm_, store_, step_); }

double DataParallel::mean_over_ranks(double local_sum, double local_count) const {
  std::array<double, 2> totals = {local_sum, local_count};
  comm_.allreduce(std::span<double>(totals), ReduceOp::kSum);
  return totals[1] > 0.0 ? totals[0] / totals[1] : 0.0;
}

}  // namespace up::dist
