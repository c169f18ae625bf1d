#include "phases/closed_loop_training_data.h"

#include "core/simulation/expert_scenes.h"
#include "core/simulation/scenario/scenario_catalog.h"
#include "core/tensor/random.h"
#include "phases/synthetic_data.h"
#include "storage/atomic_file.h"
#include "storage/scene_npz.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace up::phases {
namespace fs = std::filesystem;
namespace {

constexpr uint64_t kTrainingStream = 0x545241494E494E47ull;  // "TRAINING": apart from the splits' streams

// Scenes of `specs`, `samples` per scenario, as DIR/scene_000000.npz, ... in spec order.
int write_scenes(const fs::path& directory, const std::vector<ScenarioSpec>& specs, int samples) {
  fs::create_directories(directory);
  int written = 0;
  for (const ScenarioSpec& spec : specs)
    for (const Scene& scene : sim::expert_scenes(sim::make_scenario(spec.type, spec.seed), samples)) {
      char name[32];
      std::snprintf(name, sizeof(name), "scene_%06d.npz", written++);
      storage::write_scene_npz(directory / name, scene);
    }
  return written;
}

std::string description(const ClosedLoopDataOptions& o, const TrainingSpecs& specs) {
  std::ostringstream out;
  out << "closed-loop training scenes (uniplanner gen-closed-loop-data)\nseed=" << o.seed
      << " train_per_type=" << o.train_per_type << " heldout_per_type=" << o.heldout_per_type
      << " samples_per_scenario=" << o.samples_per_scenario << " pairs=" << o.pairs
      << " heldout_pairs=" << o.heldout_pairs << "\navoided evaluation splits: seed=" << o.avoid.seed
      << " per_type<=" << o.avoid.per_type << " hard_candidates<=" << o.avoid.hard_candidates_per_type << " ("
      << specs.skipped << " stream seeds skipped)\n";
  for (const auto* split : {&specs.train, &specs.heldout})
    for (const ScenarioSpec& s : *split)
      out << (split == &specs.train ? "train " : "heldout ") << sim::scenario_name(s.type, s.seed) << "\n";
  return out.str();
}

}  // namespace

std::set<std::pair<std::string, uint64_t>> evaluation_scenarios(const SplitOptions& avoid) {
  std::set<std::pair<std::string, uint64_t>> seen;
  for (const ScenarioSpec& s : evaluation_candidate_specs(avoid)) seen.emplace(s.type, s.seed);
  return seen;
}

TrainingSpecs training_specs(uint64_t seed, int train_per_type, int heldout_per_type,
                             const std::set<std::pair<std::string, uint64_t>>& avoid) {
  if (train_per_type < 1 || heldout_per_type < 1)
    throw std::invalid_argument("closed-loop data: train and heldout scenarios per type must be >= 1, got " +
                                std::to_string(train_per_type) + " and " + std::to_string(heldout_per_type));
  const uint64_t stream = splitmix64(seed ^ kTrainingStream);
  const auto& types = sim::scenario_types();
  TrainingSpecs specs;
  for (size_t t = 0; t < types.size(); ++t)
    for (int i = 0, taken = 0; taken < train_per_type + heldout_per_type; ++i) {
      const ScenarioSpec spec{types[t], sim::sample_seed(stream, t, i)};
      if (avoid.contains({spec.type, spec.seed})) {
        ++specs.skipped;
        continue;
      }
      (taken++ < train_per_type ? specs.train : specs.heldout).push_back(spec);
    }
  return specs;
}

TrainingSpecs write_closed_loop_training_data(const ClosedLoopDataOptions& options) {
  if (options.dir.empty()) throw std::invalid_argument("closed-loop data: no output directory");
  const TrainingSpecs specs = training_specs(options.seed, options.train_per_type, options.heldout_per_type,
                                             evaluation_scenarios(options.avoid));
  const fs::path root(options.dir);
  for (const char* sub : {"scenes", "pairs"}) fs::remove_all(root / sub);
  fs::remove(root / "SYNTHETIC");  // else the trainer would regenerate synthetic data over ours
  const int train = write_scenes(root / "scenes" / "train", specs.train, options.samples_per_scenario);
  const int heldout = write_scenes(root / "scenes" / "heldout", specs.heldout, options.samples_per_scenario);
  write_pairs(root / "pairs" / "train", options.seed, options.pairs);
  write_pairs(root / "pairs" / "heldout", options.seed + 1, options.heldout_pairs);
  storage::write_file_atomically((root / "closed_loop_data.txt").string(), description(options, specs));
  spdlog::info("closed-loop data in {}: {} + {} scenes from {} + {} scenarios, {} + {} pairs", options.dir, train,
               heldout, specs.train.size(), specs.heldout.size(), options.pairs, options.heldout_pairs);
  return specs;
}

}  // namespace up::phases
