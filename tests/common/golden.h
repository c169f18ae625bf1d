// Golden-file parity with a Python reference (PyTorch, numpy, scikit-learn), generic over layers,
// models and optimisers: engine-layers, engine-recurrent and model all use it the same way.
//
// THE FORMAT. A reference script tests/reference/<name>_reference.py, run as
//     /usr/bin/python3 tests/reference/<name>_reference.py --out DIR
// writes one safetensors file per case into DIR (storage/safetensors.h; tests/reference/
// safetensors_io.py on the Python side). The committed copies live in
// tests/reference/golden/<suite>/<case>.safetensors. Tensor names follow one convention:
//     param.<state_dict name>       weights (PyTorch names, so a ParameterStore maps one-to-one)
//     input.<name>                  inputs; masks as 1.0 = ignore, integer indices as floats
//     output.<name>                 forward outputs
//     grad_output.<name>            the upstream gradient the reference fed to backward
//     grad_input.<name>             gradients of the inputs
//     grad_param.<state_dict name>  gradients of the weights
//     (anything else a suite needs, e.g. step.<k>.param.<name> for optimiser trajectories)
// and the file's __metadata__ holds the configuration (integers, floats as strings).
// NaN in a reference tensor means "the reference leaves this undefined" (e.g. a fully masked
// attention row): the comparison skips those elements and counts them.
//
// THE TOLERANCE. compare() measures the infinity-norm relative error
//     rel = max_i |actual_i − expected_i| / max_i |expected_i|
// (per tensor, so an element near zero produced by cancellation does not dominate) and prints
// max abs and rel diff for every tensor it compares. Defaults: rel ≤ 1e-5 for outputs
// (kOutputTolerance), ≤ 1e-4 for gradients (kGradientTolerance); a looser bound needs a comment.
//
// THE TESTS. Write one check function per case, taking the golden directory:
//     void check_linear(const std::filesystem::path& dir) {
//       const Golden golden = Golden::load(dir / "linear.safetensors");
//       ... build the layer, golden.load_parameters(store, "fc"), forward, backward ...
//       EXPECT_TRUE(compare("y", y, golden.output("y"), kOutputTolerance));
//     }
// list them as ParityCase{name, check}, run each on committed_golden_dir("<suite>") (one gtest
// per case, TEST_P), and add ONE live test calling run_live_parity("<name>_reference.py", cases):
// it re-runs the script into a temporary directory (skipping when its package, torch by default, is
// not importable) and runs every check on the fresh files, so a change on either side is caught.
#pragma once

#include "core/tensor/mask.h"
#include "core/tensor/parameter_store.h"
#include "core/tensor/tensor.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace up::testing {

inline constexpr double kOutputTolerance = 1e-5;
inline constexpr double kGradientTolerance = 1e-4;

class Golden {
 public:
  // Throws std::runtime_error naming the file (missing, unreadable or malformed).
  static Golden load(const std::filesystem::path& path);

  // Throws std::out_of_range "<file>: no tensor '<name>'" when absent.
  const Tensor& tensor(const std::string& name) const;
  bool contains(const std::string& name) const { return tensors_.count(name) != 0; }
  const Tensor& input(const std::string& name) const { return tensor("input." + name); }
  const Tensor& output(const std::string& name) const { return tensor("output." + name); }
  const Tensor& grad_output(const std::string& name) const { return tensor("grad_output." + name); }
  const Tensor& grad_input(const std::string& name) const { return tensor("grad_input." + name); }

  // input.<name> as a mask (non-zero = ignore) or as integer indices (exact small integers).
  Mask input_mask(const std::string& name) const;
  std::vector<int64_t> input_indices(const std::string& name) const;

  // Metadata values; throw naming the file and key when absent or not a number.
  const std::string& metadata(const std::string& key) const;
  int64_t metadata_int(const std::string& key) const;
  double metadata_double(const std::string& key) const;

  // Copies every param.<name> into the store parameter "<prefix>.<name>" (prefix may be empty).
  // Every store parameter under the prefix must be in the file with its shape and vice versa.
  void load_parameters(ParameterStore& store, const std::string& prefix) const;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::map<std::string, Tensor> tensors_;
  std::map<std::string, std::string> metadata_;
};

// Compares tensor by tensor (shape, then values; NaN in expected = skipped), printing
// "<what>: max abs <a>, rel <r> over <n> elements".
::testing::AssertionResult compare(const std::string& what, const Tensor& actual, const Tensor& expected, double rtol);
// Every grad_param.<name> in the golden against the store gradient of "<prefix>.<name>".
::testing::AssertionResult compare_parameter_grads(const ParameterStore& store, const std::string& prefix,
                                                   const Golden& golden, double rtol = kGradientTolerance);

// tests/reference/golden/<suite> in the source tree.
std::filesystem::path committed_golden_dir(const std::string& suite);

struct ParityCase {
  std::string name;                                             // the gtest parameter name
  std::function<void(const std::filesystem::path& dir)> check;  // EXPECTs against dir's files
};
// gtest prints a test parameter with PrintTo: show the case's name, not its bytes.
inline void PrintTo(const ParityCase& c, std::ostream* os) { *os << c.name; }

// True when /usr/bin/python3 can import `module` (torch, scipy, ...).
bool python_module_importable(const std::string& module);
bool torch_importable();  // python_module_importable("torch")
// Runs tests/reference/<script> --out <temporary dir>, then every case's check on that directory
// (with a SCOPED_TRACE per case). GTEST_SKIPs when the script's reference package (`module`) is
// not importable; fails with the script's output when it exits non-zero. The directory is
// removed afterwards.
void run_live_parity(const std::string& script, const std::vector<ParityCase>& cases,
                     const std::string& module = "torch");

}  // namespace up::testing
