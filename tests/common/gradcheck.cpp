#include "tests/common/gradcheck.h"

#include "core/tensor/random.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace up::testing {

Tensor random_tensor(Shape shape, uint64_t seed, float low, float high) {
  Tensor t(std::move(shape));
  Rng rng(seed);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = rng.uniform(low, high);
  return t;
}

namespace {

double contract(const Tensor& y, const Tensor& probe) {
  double sum = 0.0;
  for (int64_t i = 0; i < y.numel(); ++i) sum += static_cast<double>(y[i]) * probe[i];
  return sum;
}

std::vector<int64_t> chosen_elements(int64_t numel, int max_elements) {
  std::vector<int64_t> chosen;
  if (numel <= max_elements) {
    for (int64_t i = 0; i < numel; ++i) chosen.push_back(i);
  } else {
    const double stride = static_cast<double>(numel) / max_elements;
    for (int k = 0; k < max_elements; ++k) chosen.push_back(static_cast<int64_t>(k * stride));
  }
  return chosen;
}

struct Mismatches {
  int checked = 0;
  int failed = 0;
  double worst = 0.0;
  std::ostringstream log;
};

// Compares the analytic gradient of one flat buffer against central differences.
void check_buffer(const std::string& what, float* values, const float* analytic, int64_t numel, GradcheckCase& c,
                  const Tensor& probe, const GradcheckOptions& o, Mismatches& m) {
  for (int64_t i : chosen_elements(numel, o.max_elements)) {
    const float saved = values[i];
    values[i] = static_cast<float>(saved + o.epsilon);
    const double plus = contract(c.forward(), probe);
    values[i] = static_cast<float>(saved - o.epsilon);
    const double minus = contract(c.forward(), probe);
    values[i] = saved;
    const double numeric = (plus - minus) / (2.0 * o.epsilon);
    const double a = analytic[i];
    const double error = std::abs(a - numeric);
    const double allowed = o.atol + o.rtol * std::max(std::abs(a), std::abs(numeric));
    ++m.checked;
    m.worst = std::max(m.worst, error / allowed);
    if (error > allowed && m.failed++ < 12)
      m.log << "  " << what << "[" << i << "]: analytic " << a << ", numeric " << numeric << "\n";
  }
}

}  // namespace

::testing::AssertionResult check_gradients(GradcheckCase& c, const GradcheckOptions& o) {
  const Tensor y0 = c.forward();
  Tensor probe(y0.shape());
  {
    Rng rng(o.probe_seed);
    for (int64_t i = 0; i < probe.numel(); ++i) probe[i] = rng.uniform(-1.0f, 1.0f);
  }
  if (c.store) c.store->zero_grad();
  c.forward();  // a fresh forward right before backward, so the caches belong to this point
  const std::vector<Tensor> input_grads = c.backward(probe);
  if (input_grads.size() != c.inputs.size())
    return ::testing::AssertionFailure() << c.name << ": backward returned " << input_grads.size() << " gradients for "
                                         << c.inputs.size() << " inputs";
  // Copy the analytic parameter gradients: the checker's forwards must not disturb them.
  std::vector<float> param_grads;
  if (c.store) param_grads.assign(c.store->grads().begin(), c.store->grads().end());

  Mismatches m;
  for (size_t k = 0; k < c.inputs.size(); ++k) {
    if (input_grads[k].empty()) continue;
    if (input_grads[k].shape() != c.inputs[k]->shape())
      return ::testing::AssertionFailure()
             << c.name << ": gradient of input " << k << " has shape " << shape_string(input_grads[k].shape())
             << ", input has " << shape_string(c.inputs[k]->shape());
    check_buffer("input" + std::to_string(k), c.inputs[k]->data(), input_grads[k].data(), c.inputs[k]->numel(), c,
                 probe, o, m);
  }
  if (c.store) {
    for (const ParameterInfo& info : c.store->infos()) {
      if (info.frozen) continue;
      check_buffer(info.name, c.store->values().data() + info.offset, param_grads.data() + info.offset, info.numel, c,
                   probe, o, m);
    }
  }
  if (m.checked == 0) return ::testing::AssertionFailure() << c.name << ": nothing was checked";
  if (m.failed > 0)
    return ::testing::AssertionFailure() << c.name << ": " << m.failed << " of " << m.checked
                                         << " gradient elements disagree (worst error/allowed " << m.worst << ")\n"
                                         << m.log.str();
  return ::testing::AssertionSuccess() << c.name << ": " << m.checked << " elements agree";
}

}  // namespace up::testing
