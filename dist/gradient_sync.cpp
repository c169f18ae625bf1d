#include "dist/gradient_sync.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace up::dist {

namespace {
using Clock = std::chrono::steady_clock;

// Whether a float is Inf or NaN, from its exponent bits (all ones). ORing these flags over a loop
// vectorises; `finite &= std::isfinite(g)` did not, and cost 5-8 times as long here (0.8 ms
// against 0.1-0.15 ms for the GFTM's 857,328 gradients).
uint32_t non_finite_bit(float value) {
  constexpr uint32_t exponent_bits = 0x7f800000u;
  return (std::bit_cast<uint32_t>(value) & exponent_bits) == exponent_bits;
}

// values *= scale in place (no writes when scale is 1); returns whether every result is finite.
bool scale_and_check_finite(std::span<float> values, float scale) {
  uint32_t non_finite = 0;
  float* v = values.data();
  const size_t n = values.size();
  if (scale == 1.0f) {
    for (size_t i = 0; i < n; ++i) non_finite |= non_finite_bit(v[i]);
  } else {
    for (size_t i = 0; i < n; ++i) {
      v[i] *= scale;
      non_finite |= non_finite_bit(v[i]);
    }
  }
  return non_finite == 0;
}
}  // namespace

GradientSync::GradientSync(const Communicator& comm, ParameterStore& store, GradientSyncConfig config)
    : comm_(comm), store_(store), config_(config) {
  if (comm_.size() > 1) reducer_ = make_bucket_reducer(comm_, config_.engine, config_.progress_interval);
  store_.set_gradient_ready_callback([this](int id) { on_gradient_ready(id); });
}

GradientSync::~GradientSync() { store_.set_gradient_ready_callback(nullptr); }

// ---------------------------------------------------------------------------------------------
// Plan
// ---------------------------------------------------------------------------------------------
void GradientSync::rebuild_plan() {
  plan_ = plan_gradient_buckets(store_, config_.bucket_bytes);
  frozen_at_plan_.assign(static_cast<size_t>(store_.count()), false);
  for (int id = 0; id < store_.count(); ++id) frozen_at_plan_[static_cast<size_t>(id)] = store_.is_frozen(id);
  // Every rank must hold the same plan, or the bucket all-reduces would pair mismatched buffers.
  const uint64_t mine = layout_fingerprint(plan_);
  const uint64_t low = comm_.allreduce(mine, ReduceOp::kMin);
  const uint64_t high = comm_.allreduce(mine, ReduceOp::kMax);
  if (low != high)
    throw std::runtime_error(
        "GradientSync: ranks disagree on the gradient bucket layout (rank " + std::to_string(comm_.rank()) + " has " +
        std::to_string(plan_.buckets.size()) + " buckets, " + std::to_string(plan_.numel) +
        " trainable elements); every rank must declare the same parameters and freeze the same modules");
  state_ = std::vector<BucketState>(plan_.buckets.size());
  expected_arrivals_.assign(static_cast<size_t>(store_.count()), 0);
  learning_arrivals_ = true;
}

void GradientSync::begin_backward() {
  bool plan_is_current = static_cast<int>(frozen_at_plan_.size()) == store_.count();
  for (int id = 0; plan_is_current && id < store_.count(); ++id)
    plan_is_current = frozen_at_plan_[static_cast<size_t>(id)] == store_.is_frozen(id);
  if (!plan_is_current) rebuild_plan();
  reset_step_state();
  if (reducer_) helper_cpu_at_begin_ = reducer_->helper_cpu_seconds();
  in_backward_ = true;
}

void GradientSync::reset_step_state() {
  arrivals_.assign(static_cast<size_t>(store_.count()), 0);
  for (size_t b = 0; b < state_.size(); ++b) {
    BucketState& s = state_[b];
    s.started = s.late = false;
    // A parameter that never reported while learning may still be written without a report (a
    // layer that does not call gradient_ready): its bucket waits for finish(), never racing it.
    s.waiting = static_cast<int>(plan_.buckets[b].parameter_ids.size());
  }
  next_to_start_ = 0;
  local_gradient_finite_ = true;
  stats_ = GradientSyncStats();
  stats_.buckets = static_cast<int>(plan_.buckets.size());
}

// ---------------------------------------------------------------------------------------------
// During backward
// ---------------------------------------------------------------------------------------------
void GradientSync::on_gradient_ready(int id) {
  if (!in_backward_) return;      // a backward outside a synchronised step (e.g. a gradient check)
  if (comm_.size() == 1) return;  // nothing to overlap with
  const int b = plan_.bucket_of.at(static_cast<size_t>(id));
  if (b < 0) return;  // frozen
  int& arrived = arrivals_[static_cast<size_t>(id)];
  ++arrived;
  BucketState& s = state_[static_cast<size_t>(b)];
  if (s.started) {
    s.late = true;
  } else if (!learning_arrivals_ && arrived == expected_arrivals_[static_cast<size_t>(id)]) {
    --s.waiting;
  }
  if (config_.overlap && !learning_arrivals_) {
    const int before = next_to_start_;
    start_ready_buckets();
    stats_.started_during_backward += next_to_start_ - before;
  }
  reducer_->poll();
}

// The last bucket (the first layers' gradients) is ready only at the very end of backward, so it
// is left to finish(): the training thread reduces it itself instead of handing it to the
// reduction thread and then waiting to be woken when it is done.
void GradientSync::start_ready_buckets() {
  const int last = static_cast<int>(state_.size()) - 1;
  while (next_to_start_ < last && state_[static_cast<size_t>(next_to_start_)].waiting == 0)
    start_bucket(next_to_start_++, /*caller_waits=*/false);
}

// The bucket's own values are scaled and checked just before MPI may touch them.
void GradientSync::start_bucket(int index, bool caller_waits) {
  BucketState& s = state_[static_cast<size_t>(index)];
  local_gradient_finite_ &= scale_and_check_finite(range(index), scale());
  if (caller_waits) reducer_->start_before_wait(range(index));
  else reducer_->start(range(index));
  s.started = true;
}

std::span<float> GradientSync::range(int index) {
  const GradientBucket& bucket = plan_.buckets[static_cast<size_t>(index)];
  return store_.grads().subspan(static_cast<size_t>(bucket.offset), static_cast<size_t>(bucket.numel));
}

// ---------------------------------------------------------------------------------------------
// After backward
// ---------------------------------------------------------------------------------------------
SyncAgreement GradientSync::finish(float local_loss) {
  if (!in_backward_) throw std::logic_error("GradientSync::finish called without begin_backward");
  in_backward_ = false;
  const auto t0 = Clock::now();
  if (comm_.size() == 1) return finish_alone(local_loss, t0);
  stats_.completed_before_finish = reducer_->completed();
  while (next_to_start_ < static_cast<int>(state_.size())) start_bucket(next_to_start_++, /*caller_waits=*/true);
  start_status_agreement(local_loss);                                        // every flag is known now
  reducer_->wait_all();                                                      // the buckets, then the status agreement
  stats_.reduced_bytes = plan_.numel * static_cast<int64_t>(sizeof(float));  // every bucket
  stats_.helper_cpu_seconds = reducer_->helper_cpu_seconds() - helper_cpu_at_begin_;

  if (learning_arrivals_) relearn_expected_arrivals();
  const size_t n_buckets = state_.size();
  if (std::any_of(status_.begin(), status_.begin() + static_cast<std::ptrdiff_t>(n_buckets),
                  [](float late) { return late > 0.0f; }))
    throw_late();  // the step's gradients are unusable: the caller skips it
  SyncAgreement agreement;
  const size_t world = static_cast<size_t>(comm_.size());
  for (size_t r = 0; r < world; ++r) {
    if (status_[n_buckets + r] > 0.0f) agreement.ranks_with_non_finite_loss.push_back(static_cast<int>(r));
    if (status_[n_buckets + world + r] > 0.0f) agreement.ranks_with_non_finite_gradient.push_back(static_cast<int>(r));
  }
  stats_.finish_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return agreement;
}

void GradientSync::throw_late() {
  relearn_expected_arrivals();  // the next step starts those buckets only after the last report
  std::string names;
  for (size_t b = 0; b < state_.size(); ++b) {
    if (status_[b] == 0.0f) continue;
    for (int id : plan_.buckets[b].parameter_ids) names += (names.empty() ? "'" : ", '") + store_.info(id).name + "'";
  }
  throw LateGradientError("GradientSync: a gradient was written after its bucket's all-reduce had started (bucket of " +
                          names +
                          "; the step's gradients are unusable, skip it). A layer must call gradient_ready "
                          "once per parameter, after its last accumulation in the step");
}

// A world of one: no copies and no reduction, only the finiteness checks and the scale.
SyncAgreement GradientSync::finish_alone(float local_loss, std::chrono::steady_clock::time_point t0) {
  SyncAgreement agreement;
  if (!std::isfinite(local_loss)) agreement.ranks_with_non_finite_loss.push_back(0);
  bool finite = true;
  for (size_t b = 0; b < plan_.buckets.size(); ++b)
    finite &= scale_and_check_finite(range(static_cast<int>(b)), scale());
  if (!finite) agreement.ranks_with_non_finite_gradient.push_back(0);
  stats_.finish_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return agreement;
}

float GradientSync::scale() const {
  return config_.scale > 0.0f ? config_.scale : 1.0f / static_cast<float>(comm_.size());
}

// status_ (buckets + 2 world), a SUM over ranks of 0/1 flags, so a value > 0 means "on some rank":
//   [b]                    bucket b was written after its start
//   [buckets + r]          rank r's loss is not finite
//   [buckets + world + r]  rank r's own gradient has a NaN or Inf (found by the scale pass)
// It is queued on the reducer behind the last bucket rather than sent as a collective of its own
// from this thread: one collective at a time per process, no contention inside MPI, and the
// step pays one small latency after the last bucket.
void GradientSync::start_status_agreement(float local_loss) {
  const size_t n_buckets = state_.size(), world = static_cast<size_t>(comm_.size());
  const size_t rank = static_cast<size_t>(comm_.rank());
  status_.assign(n_buckets + 2 * world, 0.0f);
  for (size_t b = 0; b < n_buckets; ++b) status_[b] = state_[b].late ? 1.0f : 0.0f;
  status_[n_buckets + rank] = std::isfinite(local_loss) ? 0.0f : 1.0f;
  status_[n_buckets + world + rank] = local_gradient_finite_ ? 0.0f : 1.0f;
  reducer_->start_before_wait(status_);
}

void GradientSync::relearn_expected_arrivals() {
  expected_arrivals_ = arrivals_;
  learning_arrivals_ = false;
}

}  // namespace up::dist
