#include "dist/gradient_sync.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace up::dist {

namespace {
using Clock = std::chrono::steady_clock;

bool all_finite(const float* values, int64_t n) {
  bool finite = true;
  for (int64_t i = 0; i < n; ++i) finite &= std::isfinite(values[i]);
  return finite;
}
}  // namespace

GradientSync::GradientSync(const Communicator& comm, ParameterStore& store, GradientSyncConfig config)
    : comm_(comm), store_(store), config_(config), progress_(comm, config.progress_interval) {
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
  for (size_t b = 0; b < state_.size(); ++b)
    state_[b].buffer.assign(static_cast<size_t>(plan_.buckets[b].numel), 0.0f);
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
    s.local_finite = true;
    s.waiting = 0;
    for (int id : plan_.buckets[b].parameter_ids)
      s.waiting += expected_arrivals_[static_cast<size_t>(id)] > 0 ? 1 : 0;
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
  test_outstanding();
}

void GradientSync::start_ready_buckets() {
  while (next_to_start_ < static_cast<int>(state_.size()) &&
         state_[static_cast<size_t>(next_to_start_)].waiting == 0)
    start_bucket(next_to_start_++);
}

void GradientSync::start_bucket(int index) {
  BucketState& s = state_[static_cast<size_t>(index)];
  pack(index);
  s.request = comm_.iallreduce(std::span<float>(s.buffer), ReduceOp::sum);
  s.started = true;
  progress_.set_active(true);
}

void GradientSync::pack(int index) {
  BucketState& s = state_[static_cast<size_t>(index)];
  float* out = s.buffer.data();
  for (int id : plan_.buckets[static_cast<size_t>(index)].parameter_ids) {
    const int64_t n = store_.info(id).numel;
    std::memcpy(out, store_.grad(id), static_cast<size_t>(n) * sizeof(float));
    out += n;
  }
  s.local_finite = all_finite(s.buffer.data(), static_cast<int64_t>(s.buffer.size()));
}

void GradientSync::test_outstanding() {
  // One MPI_Test drives Open MPI's progress engine for every pending collective; testing the
  // oldest unfinished request is enough and keeps the hook cheap.
  for (int b = 0; b < next_to_start_; ++b) {
    BucketState& s = state_[static_cast<size_t>(b)];
    if (s.request.done()) continue;
    s.request.test();
    return;
  }
}

// ---------------------------------------------------------------------------------------------
// After backward
// ---------------------------------------------------------------------------------------------
SyncAgreement GradientSync::finish(float local_loss, float scale) {
  if (!in_backward_) throw std::logic_error("GradientSync::finish called without begin_backward");
  in_backward_ = false;
  const auto t0 = Clock::now();
  if (comm_.size() == 1) return finish_alone(local_loss, scale, t0);
  for (int b = 0; b < next_to_start_; ++b)
    stats_.completed_before_finish += state_[static_cast<size_t>(b)].request.test() ? 1 : 0;
  while (next_to_start_ < static_cast<int>(state_.size())) start_bucket(next_to_start_++);
  for (BucketState& s : state_) s.request.wait();
  progress_.set_active(false);

  const std::vector<int32_t> status = agree_on_status(local_loss);
  const size_t n_buckets = state_.size();
  const int world = comm_.size();
  for (size_t b = 0; b < n_buckets; ++b) {
    if (status[b] == 0) continue;
    ++stats_.late_buckets;  // agreed by every rank, so every rank re-reduces it, in order
    pack(static_cast<int>(b));
    comm_.allreduce(std::span<float>(state_[b].buffer), ReduceOp::sum);
  }
  if (learning_arrivals_ || stats_.late_buckets > 0) relearn_expected_arrivals();

  if (scale <= 0.0f) scale = 1.0f / static_cast<float>(world);
  SyncAgreement agreement;
  for (size_t b = 0; b < n_buckets; ++b) {
    agreement.reduced_gradient_finite &= unpack(static_cast<int>(b), scale);
    stats_.reduced_bytes += static_cast<int64_t>(state_[b].buffer.size() * sizeof(float));
  }
  for (int r = 0; r < world; ++r) {
    if (status[n_buckets + static_cast<size_t>(r)]) agreement.ranks_with_non_finite_loss.push_back(r);
    if (status[n_buckets + static_cast<size_t>(world + r)])
      agreement.ranks_with_non_finite_gradient.push_back(r);
  }
  stats_.finish_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return agreement;
}

// A world of one: no copies and no reduction, only the finiteness checks and the scale.
SyncAgreement GradientSync::finish_alone(float local_loss, float scale,
                                         std::chrono::steady_clock::time_point t0) {
  SyncAgreement agreement;
  if (!std::isfinite(local_loss)) agreement.ranks_with_non_finite_loss.push_back(0);
  if (scale <= 0.0f) scale = 1.0f;
  bool finite = true;
  for (const GradientBucket& bucket : plan_.buckets) {
    for (int id : bucket.parameter_ids) {
      float* grad = store_.grad(id);
      const int64_t n = store_.info(id).numel;
      if (scale != 1.0f)
        for (int64_t i = 0; i < n; ++i) grad[i] *= scale;
      finite &= all_finite(grad, n);
    }
  }
  if (!finite) agreement.ranks_with_non_finite_gradient.push_back(0);
  agreement.reduced_gradient_finite = finite;
  stats_.finish_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return agreement;
}

// status (buckets + 2 * world), MAX over ranks:
//   [b]                 1 when bucket b was late on some rank
//   [buckets + r]       1 when rank r's loss is not finite
//   [buckets + world+r] 1 when rank r's local gradients were not finite
std::vector<int32_t> GradientSync::agree_on_status(float local_loss) {
  const size_t n_buckets = state_.size();
  const int world = comm_.size(), me = comm_.rank();
  std::vector<int32_t> status(n_buckets + 2 * static_cast<size_t>(world), 0);
  bool local_gradients_finite = true;
  for (size_t b = 0; b < n_buckets; ++b) {
    status[b] = state_[b].late ? 1 : 0;
    local_gradients_finite &= state_[b].local_finite;
  }
  status[n_buckets + static_cast<size_t>(me)] = std::isfinite(local_loss) ? 0 : 1;
  status[n_buckets + static_cast<size_t>(world + me)] = local_gradients_finite ? 0 : 1;
  comm_.allreduce(std::span<int32_t>(status), ReduceOp::max);
  return status;
}

void GradientSync::relearn_expected_arrivals() {
  expected_arrivals_ = arrivals_;
  learning_arrivals_ = false;
}

bool GradientSync::unpack(int index, float scale) {
  const std::vector<float>& buffer = state_[static_cast<size_t>(index)].buffer;
  const float* in = buffer.data();
  for (int id : plan_.buckets[static_cast<size_t>(index)].parameter_ids) {
    const int64_t n = store_.info(id).numel;
    float* grad = store_.grad(id);
    for (int64_t i = 0; i < n; ++i) grad[i] = scale * in[i];
    in += n;
  }
  return all_finite(buffer.data(), static_cast<int64_t>(buffer.size()));
}

}  // namespace up::dist
