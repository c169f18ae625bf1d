#include "dist/gradient_sync.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace up::dist {

namespace {
using Clock = std::chrono::steady_clock;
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
  const uint64_t low = comm_.allreduce(mine, ReduceOp::min);
  const uint64_t high = comm_.allreduce(mine, ReduceOp::max);
  if (low != high)
    throw std::runtime_error(
        "GradientSync: ranks disagree on the gradient bucket layout (rank " +
        std::to_string(comm_.rank()) + " has " + std::to_string(plan_.buckets.size()) +
        " buckets, " + std::to_string(plan_.numel) +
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
  stats_ = GradientSyncStats();
  stats_.buckets = static_cast<int>(plan_.buckets.size());
}

// ---------------------------------------------------------------------------------------------
// During backward
// ---------------------------------------------------------------------------------------------
void GradientSync::on_gradient_ready(int id) {
  if (!in_backward_) return;  // a backward outside a synchronised step (e.g. a gradient check)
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

void GradientSync::start_ready_buckets() {
  while (next_to_start_ < static_cast<int>(state_.size()) &&
         state_[static_cast<size_t>(next_to_start_)].waiting == 0)
    start_bucket(next_to_start_++);
}

void GradientSync::start_bucket(int index) {
  BucketState& s = state_[static_cast<size_t>(index)];
  reducer_->start(range(index));
  s.started = true;
}

std::span<float> GradientSync::range(int index) {
  const GradientBucket& bucket = plan_.buckets[static_cast<size_t>(index)];
  return store_.grads().subspan(static_cast<size_t>(bucket.offset), static_cast<size_t>(bucket.numel));
}

// ---------------------------------------------------------------------------------------------
// After backward
// ---------------------------------------------------------------------------------------------
SyncAgreement GradientSync::finish(float local_loss, float scale) {
  if (!in_backward_) throw std::logic_error("GradientSync::finish called without begin_backward");
  in_backward_ = false;
  const auto t0 = Clock::now();
  if (comm_.size() == 1) return finish_alone(local_loss, scale, t0);
  stats_.completed_before_finish = reducer_->completed();
  while (next_to_start_ < static_cast<int>(state_.size())) start_bucket(next_to_start_++);
  // Every status flag is known now: agree on them while the last buckets are still reducing
  // (the engines reduce on their own communicator), so the step pays one latency, not two.
  const std::vector<int32_t> status = agree_on_status(local_loss);

  // Each bucket is scaled (and checked) as soon as it is reduced, while the reducer is still
  // summing the buckets after it: only the last bucket's pass is exposed.
  const size_t n_buckets = state_.size();
  if (scale <= 0.0f) scale = 1.0f / static_cast<float>(comm_.size());
  SyncAgreement agreement;
  for (size_t b = 0; b < n_buckets; ++b) {
    reducer_->wait_for(static_cast<int>(b) + 1);
    agreement.reduced_gradient_finite &= scale_in_place(static_cast<int>(b), scale);
    stats_.reduced_bytes += plan_.buckets[b].numel * static_cast<int64_t>(sizeof(float));
  }
  reducer_->wait_all();

  if (learning_arrivals_) relearn_expected_arrivals();
  if (std::any_of(status.begin(), status.begin() + static_cast<std::ptrdiff_t>(n_buckets),
                  [](int32_t late) { return late != 0; }))
    throw_late(status);  // the step's (scaled) gradients are unusable: the caller skips it
  for (int r = 0; r < comm_.size(); ++r)
    if (status[n_buckets + static_cast<size_t>(r)]) agreement.ranks_with_non_finite_loss.push_back(r);
  stats_.finish_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return agreement;
}

void GradientSync::throw_late(const std::vector<int32_t>& status) {
  relearn_expected_arrivals();  // the next step starts those buckets only after the last report
  std::string names;
  for (size_t b = 0; b < state_.size(); ++b) {
    if (status[b] == 0) continue;
    for (int id : plan_.buckets[b].parameter_ids)
      names += (names.empty() ? "'" : ", '") + store_.info(id).name + "'";
  }
  throw LateGradientError(
      "GradientSync: a gradient was written after its bucket's all-reduce had started (bucket of " +
      names + "; the step's gradients are unusable, skip it). A layer must call gradient_ready "
      "once per parameter, after its last accumulation in the step");
}

// A world of one: no copies and no reduction, only the finiteness checks and the scale.
SyncAgreement GradientSync::finish_alone(float local_loss, float scale,
                                         std::chrono::steady_clock::time_point t0) {
  SyncAgreement agreement;
  if (!std::isfinite(local_loss)) agreement.ranks_with_non_finite_loss.push_back(0);
  if (scale <= 0.0f) scale = 1.0f;
  for (size_t b = 0; b < plan_.buckets.size(); ++b)
    agreement.reduced_gradient_finite &= scale_in_place(static_cast<int>(b), scale);
  stats_.finish_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return agreement;
}

// status (buckets + world), MAX over ranks:
//   [b]            1 when bucket b was written after its start on some rank
//   [buckets + r]  1 when rank r's loss is not finite
std::vector<int32_t> GradientSync::agree_on_status(float local_loss) {
  const size_t n_buckets = state_.size();
  std::vector<int32_t> status(n_buckets + static_cast<size_t>(comm_.size()), 0);
  for (size_t b = 0; b < n_buckets; ++b) status[b] = state_[b].late ? 1 : 0;
  status[n_buckets + static_cast<size_t>(comm_.rank())] = std::isfinite(local_loss) ? 0 : 1;
  comm_.allreduce(std::span<int32_t>(status), ReduceOp::max);
  return status;
}

void GradientSync::relearn_expected_arrivals() {
  expected_arrivals_ = arrivals_;
  learning_arrivals_ = false;
}

bool GradientSync::scale_in_place(int index, float scale) {
  const std::span<float> grads = range(index);
  bool finite = true;
  if (scale == 1.0f) {
    for (float g : grads) finite &= std::isfinite(g);
  } else {
    for (float& g : grads) {
      g *= scale;
      finite &= std::isfinite(g);
    }
  }
  return finite;
}

}  // namespace up::dist
