#include "tests/common/toy_pipeline.h"

#include "core/tensor/random.h"
#include "phases/stop_signal.h"
#include "storage/atomic_file.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace up::testing {
namespace {

constexpr int kInputs = 4, kHidden = 3;

struct Example {
  float x[kInputs];
  float target = 0;
};

Example make_example(uint64_t seed, int64_t index) {
  Example e;
  Rng rng(seed, static_cast<uint64_t>(index));
  for (int j = 0; j < kInputs; ++j) {
    e.x[j] = rng.normal();
    e.target += e.x[j] * static_cast<float>(j + 1) / 4.0f;
  }
  return e;
}

class ToyModel : public phases::PhaseModel {
 public:
  ToyModel(phases::Phase phase, const phases::RunConfig& config, const ToyPipelineOptions& options, int64_t& calls)
      : phase_(phase), options_(options), calls_(calls), seed_(config.seed) {
    Rng rng(config.seed, 1);
    auto declare = [&](const std::string& name, Shape shape, float scale) {
      ParamRef ref = store_.declare(name, shape);
      for (int64_t i = 0; i < ref.info().numel; ++i) ref.value()[i] = scale * rng.uniform(-1.0f, 1.0f);
      return ref;
    };
    w_ = declare("gftm.w", {kHidden, kInputs}, 0.5f);
    if (phase == phases::Phase::kGftm) {
      a_ = declare("gftm_head.a", {kHidden}, 0.5f);
    } else {
      b_ = declare("main.b", {kHidden}, 0.5f);
      c_ = declare("main.c", {kInputs}, 0.5f);
      store_.set_frozen("gftm", true);
    }
    if (phase == phases::Phase::kHftdn) {
      d_ = declare("hftdn.d", {kInputs}, 0.0f);
      store_.set_frozen("main", true);
    }
  }

  ParameterStore& store() override { return store_; }
  int64_t train_size() const override { return options_.train_examples; }
  int64_t heldout_size() const override { return options_.heldout_examples; }

  double train_batch(std::span<const int64_t> indices, uint64_t) override {
    if (++calls_ == options_.stop_after_calls) phases::request_stop();
    double loss = 0;
    const float scale = 2.0f / static_cast<float>(indices.size());
    for (int64_t index : indices) {
      const Example e = make_example(seed_, index);
      float h[kHidden];
      const float error = predict(e, h) - e.target;
      loss += error * error;
      backward(e, h, scale * error);
    }
    return loss / static_cast<double>(indices.size());
  }

  phases::MetricSums evaluate(std::span<const int64_t> indices) override {
    phases::MetricSums sums{
        {"loss", "ade", "fde", "ahe", "fhe"}, std::vector<double>(5, 0.0), static_cast<int64_t>(indices.size()), {}};
    for (int64_t index : indices) {
      const Example e = make_example(seed_ + 1000, index);
      float h[kHidden];
      const double error = predict(e, h) - e.target;
      sums.sums[0] += error * error;
      for (int m = 1; m < 5; ++m) sums.sums[static_cast<size_t>(m)] += std::abs(error) * m;
    }
    return sums;
  }

 private:
  float predict(const Example& e, float* h) const {
    for (int i = 0; i < kHidden; ++i) {
      h[i] = 0;
      for (int j = 0; j < kInputs; ++j) h[i] += w_.value()[i * kInputs + j] * e.x[j];
    }
    float y = 0;
    const ParamRef& head = phase_ == phases::Phase::kGftm ? a_ : b_;
    for (int i = 0; i < kHidden; ++i) y += head.value()[i] * h[i];
    for (const ParamRef* linear : {&c_, &d_})
      if (linear->valid())
        for (int j = 0; j < kInputs; ++j) y += linear->value()[j] * e.x[j];
    return y;
  }

  // dy = dL/dŷ of this example; accumulates into every trainable parameter.
  void backward(const Example& e, const float* h, float dy) {
    const ParamRef& head = phase_ == phases::Phase::kGftm ? a_ : b_;
    if (head.requires_grad())
      for (int i = 0; i < kHidden; ++i) head.grad()[i] += dy * h[i];
    if (w_.requires_grad())
      for (int i = 0; i < kHidden; ++i)
        for (int j = 0; j < kInputs; ++j) w_.grad()[i * kInputs + j] += dy * head.value()[i] * e.x[j];
    for (const ParamRef* linear : {&c_, &d_})
      if (linear->valid() && linear->requires_grad())
        for (int j = 0; j < kInputs; ++j) linear->grad()[j] += dy * e.x[j];
  }

  phases::Phase phase_;
  ToyPipelineOptions options_;
  int64_t& calls_;
  uint64_t seed_;
  ParameterStore store_;
  ParamRef w_, a_, b_, c_, d_;
};

}  // namespace

std::unique_ptr<phases::PhaseModel> ToyPipeline::make_model(phases::Phase phase, const phases::RunConfig& config,
                                                            const std::string& dictionary_path) {
  if (phase == phases::Phase::kHftdn && !std::filesystem::exists(dictionary_path))
    throw std::runtime_error("toy HFTDN: no dictionary at " + dictionary_path);
  return std::make_unique<ToyModel>(phase, config, options_, train_calls);
}

void ToyPipeline::build_dictionary(const phases::RunConfig&, const std::string& path, const dist::Communicator& comm) {
  if (comm.is_root()) storage::write_file_atomically(path, "toy dictionary\n");
}

}  // namespace up::testing
