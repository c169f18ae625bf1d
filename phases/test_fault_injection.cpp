#include "phases/test_fault_injection.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace up::phases {
namespace {

constexpr const char* kVariable = "UNIPLANNER_TEST_FAULT";

[[noreturn]] void malformed(const std::string& value) {
  throw std::invalid_argument(std::string(kVariable) + "='" + value +
                              "': expected KIND:PHASE:RANK:STEP with KIND nan_loss, stall, kill or error");
}

}  // namespace

TestFaultInjection TestFaultInjection::from_environment() {
  TestFaultInjection fault;
  const char* text = std::getenv(kVariable);
  if (text == nullptr || *text == '\0') return fault;
  const std::string value(text);
  std::vector<std::string> parts;
  std::stringstream stream(value);
  for (std::string part; std::getline(stream, part, ':');) parts.push_back(part);
  if (parts.size() != 4) malformed(value);
  if (parts[0] == "nan_loss") fault.kind_ = Kind::kNanLoss;
  else if (parts[0] == "stall") fault.kind_ = Kind::kStall;
  else if (parts[0] == "kill") fault.kind_ = Kind::kKill;
  else if (parts[0] == "error") fault.kind_ = Kind::kError;
  else malformed(value);
  fault.phase_ = parts[1];
  try {
    fault.rank_ = std::stoi(parts[2]);
    fault.step_ = std::stoll(parts[3]);
  } catch (const std::exception&) {
    malformed(value);
  }
  return fault;
}

double TestFaultInjection::apply(std::string_view phase, int rank, int64_t step, double loss) const {
  if (kind_ == Kind::kNone || phase != phase_ || rank != rank_ || step != step_) return loss;
  spdlog::warn("{}: injecting a fault in phase {} step {}", kVariable, phase, step);
  switch (kind_) {
    case Kind::kNanLoss: return std::numeric_limits<double>::quiet_NaN();
    case Kind::kStall: std::this_thread::sleep_for(std::chrono::hours(1)); break;
    case Kind::kKill: std::raise(SIGKILL); break;
    case Kind::kError:
      throw std::runtime_error(std::string(kVariable) + ": an error on rank " + std::to_string(rank) + " in phase " +
                               std::string(phase) + " step " + std::to_string(step));
    case Kind::kNone: break;
  }
  return loss;
}

}  // namespace up::phases
