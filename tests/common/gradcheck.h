// One generic finite-difference gradient checker for every layer, loss and model.
//
// The checked function maps inputs (and the parameters in a ParameterStore) to one output tensor.
// The checker contracts the output with a fixed random probe P, L = sum(P ⊙ y), and compares
//   analytic: backward(P) -> d inputs, and the accumulated parameter gradients
//   numeric:  (L(θ + ε) − L(θ − ε)) / 2ε, per element, accumulated in double
// on every element (or an evenly spread subset of at most max_elements per tensor).
// A pass needs |analytic − numeric| ≤ atol + rtol · max(|analytic|, |numeric|) everywhere.
// Float32 layers with ε = 1e-3 give numeric errors around 1e-4; a wrong sign or a missing term is
// orders of magnitude larger, so the default tolerances still catch them.
#pragma once

#include "core/tensor/parameter_store.h"
#include "core/tensor/tensor.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

namespace up::testing {

struct GradcheckOptions {
  double epsilon = 1e-3;
  double rtol = 1e-2;
  double atol = 1e-3;
  int max_elements = 256;  // per tensor; spread evenly over the tensor
  uint64_t probe_seed = 1234;
};

struct GradcheckCase {
  std::string name;                 // printed in failures
  std::vector<Tensor*> inputs;      // perturbed in place by the checker
  ParameterStore* store = nullptr;  // optional: its trainable parameters are checked too
  std::function<Tensor()> forward;  // runs the function on *inputs and the store
  // Runs backward with output gradient dy; returns the gradients of *inputs, in order (an empty
  // tensor for an input that is not differentiable: it is then skipped). Accumulates into store.
  std::function<std::vector<Tensor>(const Tensor& dy)> backward;
};

::testing::AssertionResult check_gradients(GradcheckCase& c, const GradcheckOptions& options = {});

// Fills a tensor with deterministic uniform values in [low, high).
Tensor random_tensor(Shape shape, uint64_t seed, float low = -1.0f, float high = 1.0f);

}  // namespace up::testing
