#include "phases/run_directory.h"

#include "storage/atomic_file.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace up::phases {
namespace fs = std::filesystem;

RunDirectory::RunDirectory(std::string root) : root_(std::move(root)) {}

void RunDirectory::create() const {
  fs::create_directories(root_ + "/checkpoints");
  fs::create_directories(root_ + "/metrics");
  const int stale =
      storage::remove_stale_temporaries(root_ + "/checkpoints") + storage::remove_stale_temporaries(root_);
  if (stale > 0) spdlog::info("removed {} unfinished temporary file(s) from an interrupted write in {}", stale, root_);
}

std::string RunDirectory::step_checkpoint(Phase phase, int64_t step) const {
  char number[32];
  std::snprintf(number, sizeof(number), "%09lld", static_cast<long long>(step));
  return root_ + "/checkpoints/" + std::string(phase_name(phase)) + "-step-" + number + ".ckpt";
}

std::string RunDirectory::final_checkpoint(Phase phase) const {
  return root_ + "/checkpoints/" + std::string(phase_name(phase)) + "-final.ckpt";
}

std::string RunDirectory::dictionary_next_to(const std::string& checkpoint) {
  fs::path dir = fs::path(checkpoint).parent_path();
  if (dir.filename() == "checkpoints") dir = dir.parent_path();
  return RunDirectory(dir.string()).dictionary();
}

std::string RunDirectory::metrics(Phase phase) const {
  return root_ + "/metrics/" + std::string(phase_name(phase)) + ".jsonl";
}

std::vector<std::string> RunDirectory::step_checkpoints(Phase phase) const {
  std::vector<std::string> paths;
  const std::string prefix = std::string(phase_name(phase)) + "-step-";
  if (!fs::is_directory(root_ + "/checkpoints")) return paths;
  for (const auto& entry : fs::directory_iterator(root_ + "/checkpoints")) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(prefix) && name.ends_with(".ckpt")) paths.push_back(entry.path().string());
  }
  std::sort(paths.rbegin(), paths.rend());  // zero-padded steps: lexical order is step order
  return paths;
}

void RunDirectory::prune_step_checkpoints(Phase phase, int64_t keep) const {
  const std::vector<std::string> paths = step_checkpoints(phase);
  for (size_t i = static_cast<size_t>(std::max<int64_t>(keep, 0)); i < paths.size(); ++i) fs::remove(paths[i]);
}

std::optional<storage::CheckpointState> newest_good_checkpoint(const std::vector<std::string>& candidates,
                                                               const std::string& fingerprint,
                                                               std::string* chosen_path) {
  for (const std::string& path : candidates) {
    try {
      storage::CheckpointState state = storage::read_checkpoint(path);
      if (state.phase_fingerprint != fingerprint) {
        spdlog::warn("{}: made with a different configuration of its phase; falling back to the previous checkpoint",
                     path);
        continue;
      }
      if (chosen_path) *chosen_path = path;
      return state;
    } catch (const storage::CheckpointError& e) {
      spdlog::warn("{}; falling back to the previous checkpoint", e.what());
    }
  }
  return std::nullopt;
}

}  // namespace up::phases
