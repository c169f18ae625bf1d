#include "phases/ablation.h"

#include "core/model/uniplanner_model.h"
#include "dist/agreed_step.h"
#include "phases/closed_loop_learned_planner.h"
#include "phases/coordinator.h"
#include "phases/phase_runner.h"
#include "phases/run_directory.h"
#include "phases/uniplanner_pipeline.h"
#include "storage/atomic_file.h"
#include "storage/checkpoint.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <span>

namespace up::phases {
namespace {

// One training run: a main network and the HFTDN trained on top of it.
struct MainNetwork {
  std::string name;  // its run directory under the base run_dir
  bool gftm = false, s2d = false;
  RunConfig config;
};

MainNetwork main_network(const RunConfig& base, const std::string& name, bool gftm, bool s2d) {
  MainNetwork network{name, gftm, s2d, base};
  RunConfig& c = network.config;
  c.run_dir = base.run_dir + "/" + name;
  c.ablation.hftdn = true;
  c.ablation.s2d = s2d;
  c.ablation.gftm = gftm || s2d;  // S2D without GFTM: the prior of an untrained GFTM (see the header)
  if (s2d && !gftm) {
    c.gftm.epochs = 0;
    c.gftm.lr_milestones.clear();
  }
  validate_config(c);
  return network;
}

// gftm_s2d before gftm: its GFTM checkpoint also holds the S2D parameters, so it restores into the
// network without S2D (restoring takes the parameters a network has), not the other way round.
std::vector<MainNetwork> main_networks(const RunConfig& base) {
  return {main_network(base, "baseline", false, false), main_network(base, "gftm_s2d", true, true),
          main_network(base, "gftm", true, false), main_network(base, "s2d", false, true)};
}

void copy_into(const std::string& from, const std::string& to) {
  std::filesystem::create_directories(std::filesystem::path(to).parent_path());
  storage::copy_file_atomically(from, to);
  spdlog::info("[ablation] {} shared from {}", to, from);
}

// The GFTM pre-training checkpoint `from` as the GFTM phase of `to_config`'s network holds it: the
// parameters phase I trained (GFTM and its head) from `from`, every parameter it keeps frozen at
// `to_config`'s fresh initialisation (a network with S2D initialises the later modules from a
// different random stream, and the coordinator checks that frozen parameters are untouched).
void write_shared_gftm(const std::string& from, const RunConfig& to_config, const std::string& to) {
  storage::CheckpointState state = storage::read_checkpoint(from);
  model::UniPlannerModel network(network_config(to_config), to_config.seed);
  network.set_phase(model::Phase::kGftmPretrain);
  std::vector<storage::CheckpointTensor> parameters = snapshot_parameters(network.parameters());
  for (storage::CheckpointTensor& tensor : parameters) {
    if (tensor.frozen) continue;
    const auto trained = std::find_if(state.parameters.begin(), state.parameters.end(),
                                      [&](const storage::CheckpointTensor& t) { return t.name == tensor.name; });
    if (trained == state.parameters.end() || trained->frozen || trained->shape != tensor.shape)
      throw std::runtime_error(from + ": no trained parameter '" + tensor.name + "' of the shape the GFTM phase of " +
                               to_config.run_dir + " trains");
    tensor.values = trained->values;
  }
  state.parameters = std::move(parameters);
  state.optimizer_tensors.clear();  // the moments were those of the other network; a final checkpoint is never resumed
  std::filesystem::create_directories(std::filesystem::path(to).parent_path());
  storage::write_checkpoint(to, state);
  spdlog::info("[ablation] {}: the GFTM pre-training of {}", to, from);
}

// Copies into `next`'s run directory the GFTM pre-training and the dictionary that an earlier run
// already made with the same stage fingerprint, so that the coordinator skips those stages.
void share_finished_stages(std::span<const MainNetwork> earlier, const MainNetwork& next) {
  const RunDirectory to(next.config.run_dir);
  for (const MainNetwork& done : earlier) {
    const RunDirectory from(done.config.run_dir);
    if (next.config.ablation.gftm && done.config.ablation.gftm &&
        stage_fingerprint(done.config, "gftm") == stage_fingerprint(next.config, "gftm") &&
        std::filesystem::exists(from.final_checkpoint("gftm")))
      write_shared_gftm(from.final_checkpoint("gftm"), next.config, to.final_checkpoint("gftm"));
    if (stage_fingerprint(done.config, "dictionary") == stage_fingerprint(next.config, "dictionary") &&
        std::filesystem::exists(from.dictionary_fingerprint())) {
      copy_into(from.dictionary(), to.dictionary());
      copy_into(from.dictionary_fingerprint(), to.dictionary_fingerprint());
    }
  }
}

const MainNetwork& network_of(const std::vector<MainNetwork>& networks, const AblationSwitches& row) {
  for (const MainNetwork& network : networks)
    if (network.gftm == row.gftm && network.s2d == row.s2d) return network;
  throw std::logic_error("ablation: no main network for the row");
}

// Overall CLS x100 of the checkpoint's planner (with the stack or raw) on `split`.
double overall_score(const LoadedLearnedPlanner& planner, LearnedPlannerKind kind,
                     const std::vector<ScenarioSpec>& split, sim::AgentMode agents, const dist::Communicator& comm) {
  sim::SimulationConfig config;
  config.agents = agents;
  const ClosedLoopResult result = run_closed_loop(split, [&] { return planner.make_planner(kind); }, config, comm);
  return 100.0 * sim::aggregate_scores(result.metrics).overall;
}

const char* check(bool on) { return on ? "✓" : " "; }

}  // namespace

const std::vector<AblationSwitches>& paper_ablation_rows() {
  static const std::vector<AblationSwitches> rows{
      {false, false, false}, {true, false, false}, {false, true, false}, {false, false, true},
      {true, true, false},   {true, false, true},  {false, true, true},  {true, true, true}};
  return rows;
}

AblationResult run_ablation(const RunConfig& base, const SplitOptions& split, PipelineSteps& steps,
                            const dist::Communicator& comm) {
  AblationResult result;
  const std::vector<MainNetwork> networks = main_networks(base);
  for (size_t i = 0; i < networks.size(); ++i) {
    dist::run_on_root_agreed(comm, "sharing finished stages", [&] {
      spdlog::info("[ablation] training run {}/{}: {}", i + 1, networks.size(), networks[i].config.run_dir);
      share_finished_stages(std::span(networks).first(i), networks[i]);
    });
    if (!run_pipeline(networks[i].config, steps, comm).finished) return result;
  }

  SplitOptions random = split, hard = split;
  random.name = "synth-random";
  hard.name = "synth-hard";
  const std::vector<ScenarioSpec> splits[2] = {build_split(random, comm), build_split(hard, comm)};
  for (int s = 0; s < 2; ++s) result.scenarios[s] = static_cast<int>(splits[s].size());
  for (const AblationSwitches& row : paper_ablation_rows()) {
    const RunDirectory run_dir(network_of(networks, row).config.run_dir);
    AblationRowResult scores{row, row.hftdn ? run_dir.run_final_checkpoint() : run_dir.final_checkpoint("main")};
    const LoadedLearnedPlanner planner(scores.checkpoint);
    for (int s = 0; s < 2; ++s) {
      using enum sim::AgentMode;
      scores.nr_cls[s] = overall_score(planner, LearnedPlannerKind::kStack, splits[s], non_reactive, comm);
      scores.r_cls[s] = overall_score(planner, LearnedPlannerKind::kStack, splits[s], reactive, comm);
      scores.raw_nr_cls[s] = overall_score(planner, LearnedPlannerKind::kRaw, splits[s], non_reactive, comm);
      scores.raw_r_cls[s] = overall_score(planner, LearnedPlannerKind::kRaw, splits[s], reactive, comm);
    }
    if (comm.is_root())
      spdlog::info("[ablation] HFTDN {} GFTM {} S2D {}: NR-CLS {:.2f} / {:.2f}, R-CLS {:.2f} / {:.2f}; raw NR-CLS "
                   "{:.2f} / {:.2f}, R-CLS {:.2f} / {:.2f} ({})",
                   row.hftdn, row.gftm, row.s2d, scores.nr_cls[0], scores.nr_cls[1], scores.r_cls[0], scores.r_cls[1],
                   scores.raw_nr_cls[0], scores.raw_nr_cls[1], scores.raw_r_cls[0], scores.raw_r_cls[1],
                   scores.checkpoint);
    result.rows.push_back(scores);
  }
  result.finished = true;
  return result;
}

std::string ablation_markdown(const AblationResult& result) {
  static const char* titles[2] = {"Ablation on synth-random (paper Table 4)", "Ablation on synth-hard (paper Table 5)"};
  std::string out;
  for (int s = 0; s < 2; ++s) {
    out += std::string(s == 0 ? "" : "\n") + titles[s] + ", " + std::to_string(result.scenarios[s]) +
           " scenarios; NR-CLS and R-CLS with the planning stack, then the raw network's\n\n"
           "| HFTDN | GFTM | S2D | NR-CLS | R-CLS | raw NR-CLS | raw R-CLS |\n|:-:|:-:|:-:|---:|---:|---:|---:|\n";
    for (const AblationRowResult& row : result.rows) {
      char line[128];
      std::snprintf(line, sizeof line, "| %s | %s | %s | %.2f | %.2f | %.2f | %.2f |\n", check(row.switches.hftdn),
                    check(row.switches.gftm), check(row.switches.s2d), row.nr_cls[s], row.r_cls[s], row.raw_nr_cls[s],
                    row.raw_r_cls[s]);
      out += line;
    }
  }
  return out;
}

std::string ablation_csv(const AblationResult& result) {
  static const char* names[2] = {"synth-random", "synth-hard"};
  std::string out = "split,hftdn,gftm,s2d,nr_cls,r_cls,raw_nr_cls,raw_r_cls,checkpoint\n";
  for (int s = 0; s < 2; ++s)
    for (const AblationRowResult& row : result.rows) {
      char line[128];
      std::snprintf(line, sizeof line, "%s,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,", names[s], row.switches.hftdn,
                    row.switches.gftm, row.switches.s2d, row.nr_cls[s], row.r_cls[s], row.raw_nr_cls[s],
                    row.raw_r_cls[s]);
      out += line + row.checkpoint + "\n";
    }
  return out;
}

}  // namespace up::phases
