#include "phases/ablation.h"

#include "dist/agreed_step.h"
#include "phases/closed_loop_learned_planner.h"
#include "phases/coordinator.h"
#include "phases/run_directory.h"
#include "phases/uniplanner_pipeline.h"
#include "storage/atomic_file.h"

#include <spdlog/spdlog.h>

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

std::vector<MainNetwork> main_networks(const RunConfig& base) {
  return {main_network(base, "baseline", false, false), main_network(base, "gftm_s2d", true, true),
          main_network(base, "gftm", true, false), main_network(base, "s2d", false, true)};
}

void copy_into(const std::string& from, const std::string& to) {
  std::filesystem::create_directories(std::filesystem::path(to).parent_path());
  storage::copy_file_atomically(from, to);
  spdlog::info("[ablation] {} shared from {}", to, from);
}

// Copies into `next`'s run directory the GFTM pre-training and the dictionary that an earlier run
// already made with the same stage fingerprint, so that the coordinator skips those stages.
void share_finished_stages(std::span<const MainNetwork> earlier, const MainNetwork& next) {
  const RunDirectory to(next.config.run_dir);
  for (const MainNetwork& done : earlier) {
    const RunDirectory from(done.config.run_dir);
    if (next.config.ablation.gftm && done.config.ablation.gftm &&
        stage_fingerprint(done.config, Stage::kGftm) == stage_fingerprint(next.config, Stage::kGftm) &&
        std::filesystem::exists(from.final_checkpoint(Phase::kGftm)))
      copy_into(from.final_checkpoint(Phase::kGftm), to.final_checkpoint(Phase::kGftm));
    if (stage_fingerprint(done.config, Stage::kDictionary) == stage_fingerprint(next.config, Stage::kDictionary) &&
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
  const ClosedLoopResult result = run_closed_loop(
      split, [&] { return planner.make_planner(kind); }, config, comm);
  return 100.0 * sim::aggregate_scores(result.metrics).overall;
}

const char* check(bool on) { return on ? "✓" : " "; }

}  // namespace

const std::vector<AblationSwitches>& paper_ablation_rows() {
  static const std::vector<AblationSwitches> rows{{false, false, false}, {true, false, false}, {false, true, false},
                                                  {false, false, true},  {true, true, false},  {true, false, true},
                                                  {false, true, true},   {true, true, true}};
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
    AblationRowResult scores{row, row.hftdn ? run_dir.run_final_checkpoint() : run_dir.final_checkpoint(Phase::kMain)};
    const LoadedLearnedPlanner planner(scores.checkpoint);
    for (int s = 0; s < 2; ++s) {
      using enum sim::AgentMode;
      scores.nr_cls[s] = overall_score(planner, LearnedPlannerKind::kStack, splits[s], kNonReactive, comm);
      scores.r_cls[s] = overall_score(planner, LearnedPlannerKind::kStack, splits[s], kReactive, comm);
      scores.raw_nr_cls[s] = overall_score(planner, LearnedPlannerKind::kRaw, splits[s], kNonReactive, comm);
      scores.raw_r_cls[s] = overall_score(planner, LearnedPlannerKind::kRaw, splits[s], kReactive, comm);
    }
    if (comm.is_root())
      spdlog::info(
          "[ablation] HFTDN {} GFTM {} S2D {}: NR-CLS {:.2f} / {:.2f}, R-CLS {:.2f} / {:.2f}; raw NR-CLS "
          "{:.2f} / {:.2f}, R-CLS {:.2f} / {:.2f} ({})",
          row.hftdn, row.gftm, row.s2d, scores.nr_cls[0], scores.nr_cls[1], scores.r_cls[0], scores.r_cls[1],
          scores.raw_nr_cls[0], scores.raw_nr_cls[1], scores.raw_r_cls[0], scores.raw_r_cls[1], scores.checkpoint);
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
