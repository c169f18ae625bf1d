#include "tests/common/golden.h"

#include "storage/safetensors.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace up::testing {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPython = "/usr/bin/python3";  // Debian's interpreter, with python3-torch and -scipy

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Golden
// ------------------------------------------------------------------------------------------------

Golden Golden::load(const fs::path& path) {
  storage::SafetensorsFile file = storage::read_safetensors(path);
  Golden golden;
  golden.path_ = path;
  golden.tensors_ = std::move(file.tensors);
  golden.metadata_ = std::move(file.metadata);
  return golden;
}

const Tensor& Golden::tensor(const std::string& name) const {
  const auto it = tensors_.find(name);
  if (it == tensors_.end()) throw std::out_of_range(path_.string() + ": no tensor '" + name + "'");
  return it->second;
}

Mask Golden::input_mask(const std::string& name) const {
  const Tensor& values = input(name);
  Mask mask(values.shape());
  for (int64_t i = 0; i < values.numel(); ++i) mask.set(i, values[i] != 0.0f);
  return mask;
}

std::vector<int64_t> Golden::input_indices(const std::string& name) const {
  const Tensor& values = input(name);
  std::vector<int64_t> indices(static_cast<size_t>(values.numel()));
  for (int64_t i = 0; i < values.numel(); ++i) {
    if (values[i] != std::floor(values[i]))
      throw std::runtime_error(path_.string() + ": input." + name + "[" + std::to_string(i) +
                               "] = " + std::to_string(values[i]) + " is not an integer index");
    indices[static_cast<size_t>(i)] = static_cast<int64_t>(values[i]);
  }
  return indices;
}

const std::string& Golden::metadata(const std::string& key) const {
  const auto it = metadata_.find(key);
  if (it == metadata_.end()) throw std::out_of_range(path_.string() + ": no metadata key '" + key + "'");
  return it->second;
}

namespace {

// Parses the whole text with parse (std::stoll / std::stod style) or throws naming file and key.
template <typename Number, typename Parse>
Number parse_metadata(const fs::path& path, const std::string& key, const std::string& text, Parse parse,
                      const char* kind) {
  size_t used = 0;
  Number value{};
  try {
    value = parse(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty())
    throw std::runtime_error(path.string() + ": metadata '" + key + "' = '" + text + "' is not " + kind);
  return value;
}

}  // namespace

int64_t Golden::metadata_int(const std::string& key) const {
  return parse_metadata<int64_t>(
      path_, key, metadata(key), [](const std::string& t, size_t* used) { return std::stoll(t, used); }, "an integer");
}

double Golden::metadata_double(const std::string& key) const {
  return parse_metadata<double>(
      path_, key, metadata(key), [](const std::string& t, size_t* used) { return std::stod(t, used); }, "a number");
}

void Golden::load_parameters(ParameterStore& store, const std::string& prefix) const {
  const std::string lead = prefix.empty() ? "" : prefix + ".";
  storage::TensorMap renamed;
  for (const auto& [name, tensor] : tensors_)
    if (name.rfind("param.", 0) == 0) renamed[lead + name.substr(6)] = tensor;
  // Only the parameters under prefix take part; each must be found once with its shape.
  for (const ParameterInfo& info : store.infos())
    if (prefix.empty() || name_is_under(info.name, prefix)) {
      const auto it = renamed.find(info.name);
      if (it == renamed.end())
        throw std::runtime_error(path_.string() + ": no tensor 'param." + info.name.substr(lead.size()) +
                                 "' for parameter " + info.name);
      if (it->second.shape() != info.shape)
        throw std::runtime_error(path_.string() + ": param." + info.name.substr(lead.size()) + " has shape " +
                                 shape_string(it->second.shape()) + ", parameter " + info.name + " has " +
                                 shape_string(info.shape));
      std::copy(it->second.data(), it->second.data() + it->second.numel(), store.value(store.find(info.name).id));
      renamed.erase(it);
    }
  if (!renamed.empty())
    throw std::runtime_error(path_.string() + ": param." + renamed.begin()->first.substr(lead.size()) +
                             " matches no parameter under '" + prefix + "'");
}

// ------------------------------------------------------------------------------------------------
// Comparison
// ------------------------------------------------------------------------------------------------

::testing::AssertionResult compare(const std::string& what, const Tensor& actual, const Tensor& expected, double rtol) {
  if (actual.shape() != expected.shape())
    return ::testing::AssertionFailure() << what << ": shape " << shape_string(actual.shape()) << ", expected "
                                         << shape_string(expected.shape());
  double max_abs = 0.0, scale = 0.0;
  int64_t worst = -1, compared = 0, undefined = 0;
  for (int64_t i = 0; i < expected.numel(); ++i) {
    if (std::isnan(expected[i])) {
      ++undefined;
      continue;
    }
    ++compared;
    scale = std::max(scale, std::abs(static_cast<double>(expected[i])));
    const double diff = std::abs(static_cast<double>(actual[i]) - expected[i]);
    if (!(diff <= max_abs)) {  // also catches a NaN in actual
      max_abs = std::isnan(diff) ? INFINITY : diff;
      worst = i;
    }
  }
  const double rel = scale > 0.0 ? max_abs / scale : max_abs;
  std::printf("  %s: max abs %.3g, rel %.3g over %lld elements (%lld undefined by the reference)\n", what.c_str(),
              max_abs, rel, static_cast<long long>(compared), static_cast<long long>(undefined));
  if (compared == 0) return ::testing::AssertionFailure() << what << ": the reference defines no element";
  if (!(rel <= rtol))
    return ::testing::AssertionFailure() << what << ": rel error " << rel << " > " << rtol << " (max abs " << max_abs
                                         << " at element " << worst << ": actual " << actual[worst] << ", expected "
                                         << expected[worst] << ")";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult compare_parameter_grads(const ParameterStore& store, const std::string& prefix,
                                                   const Golden& golden, double rtol) {
  const std::string lead = prefix.empty() ? "" : prefix + ".";
  int compared = 0;
  for (const ParameterInfo& info : store.infos()) {
    if (!(prefix.empty() || name_is_under(info.name, prefix))) continue;
    const std::string key = "grad_param." + info.name.substr(lead.size());
    Tensor grad(info.shape);
    std::copy(store.grads().begin() + info.offset, store.grads().begin() + info.offset + info.numel, grad.data());
    ::testing::AssertionResult result = compare(info.name + " grad", grad, golden.tensor(key), rtol);
    if (!result) return result;
    ++compared;
  }
  if (compared == 0)
    return ::testing::AssertionFailure() << golden.path() << ": no parameter under '" << prefix << "' to compare";
  return ::testing::AssertionSuccess();
}

fs::path committed_golden_dir(const std::string& suite) {
  return fs::path(UNIPLANNER_SOURCE_DIR) / "tests" / "reference" / "golden" / suite;
}

// ------------------------------------------------------------------------------------------------
// Live parity
// ------------------------------------------------------------------------------------------------

bool python_module_importable(const std::string& module) {
  const std::string command = std::string(kPython) + " -c 'import " + module + "' > /dev/null 2>&1";
  return std::system(command.c_str()) == 0;
}

bool torch_importable() { return python_module_importable("torch"); }

void run_live_parity(const std::string& script, const std::vector<ParityCase>& cases, const std::string& module) {
  if (!python_module_importable(module)) GTEST_SKIP() << kPython << " cannot import " << module;
  const fs::path script_path = fs::path(UNIPLANNER_SOURCE_DIR) / "tests" / "reference" / script;
  const fs::path dir = fs::temp_directory_path() /
                       ("uniplanner_live_" + fs::path(script).stem().string() + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path log = dir / "script.log";
  const std::string command = std::string(kPython) + " '" + script_path.string() + "' --out '" + dir.string() +
                              "' > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  if (status != 0) {
    ADD_FAILURE() << command << " exited with " << status << ":\n" << read_text(log);
  } else {
    for (const ParityCase& c : cases) {
      SCOPED_TRACE("live case " + c.name);
      std::printf("live case %s\n", c.name.c_str());
      c.check(dir);
    }
  }
  fs::remove_all(dir);
}

}  // namespace up::testing
