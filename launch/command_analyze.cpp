// `uniplanner analyze DATA... --out DIR`: the paper's motion analysis (Fig. 1, Fig. 2, Table 1)
// per dataset. DATA are .npz files or directories of them: pair files (keys history, future,
// source; grouped by each pair's source) or GameFormer scene files (the ego's pair, as nuplan).
// Writes motion_report.md, motion_distribution.csv, motion_transitions.csv,
// motion_distribution.svg and transitions_<dataset>.svg.
#include "core/data/motion_report.h"
#include "core/data/scene_ego_pair.h"
#include "launch/command_registry.h"
#include "storage/atomic_file.h"
#include "storage/data_files.h"
#include "storage/pair_npz.h"
#include "storage/scene_npz.h"

#include <filesystem>
#include <iostream>
#include <map>

namespace up::launch {
namespace {

namespace fs = std::filesystem;

struct AnalyzeOptions {
  std::vector<std::string> inputs;
  std::string out = "analysis";
  MotionThresholds thresholds;
};

int run_analyze(const AnalyzeOptions& o) {
  std::map<std::string, MotionStatistics> by_dataset;
  auto add = [&](const TrajectoryPair& pair) {
    MotionStatistics& s = by_dataset[std::string(pair_source_name(pair.source))];
    s.dataset = pair_source_name(pair.source);
    s.add(pair, o.thresholds);
  };
  for (const fs::path& file : storage::expand_data_files(o.inputs, ".npz")) {
    const storage::NpzArchive archive = storage::read_npz(file);
    if (archive.contains("history")) {
      for (const TrajectoryPair& pair : storage::pairs_from_npz(archive)) add(pair);
    } else {
      add(ego_pair_from_scene(storage::scene_from_npz(archive)));
    }
  }
  std::vector<MotionStatistics> datasets;
  for (auto& [name, stats] : by_dataset) datasets.push_back(stats);
  fs::create_directories(o.out);
  const fs::path out(o.out);
  const std::string report = motion_report_markdown(datasets, o.thresholds);
  storage::write_file_atomically(out / "motion_report.md", report);
  storage::write_file_atomically(out / "motion_distribution.csv", motion_distribution_csv(datasets));
  storage::write_file_atomically(out / "motion_transitions.csv", motion_transitions_csv(datasets));
  storage::write_file_atomically(out / "motion_distribution.svg", motion_distribution_svg(datasets));
  for (const MotionStatistics& s : datasets)
    storage::write_file_atomically(out / ("transitions_" + s.dataset + ".svg"), motion_transition_heatmap_svg(s));
  std::cout << report;
  return 0;
}

CommandRegistrar registrar(
    "analyze", "Motion-type distribution and transitions per dataset (Markdown, CSV, SVG)", [](CLI::App& app) {
      auto o = std::make_shared<AnalyzeOptions>();
      app.add_option("data", o->inputs, "pair or scene .npz files, or directories of them")->required();
      app.add_option("--out", o->out, "output directory");
      app.add_option("--stationary-speed", o->thresholds.stationary_speed, "m/s");
      app.add_option("--turn-heading", o->thresholds.turn_heading, "rad");
      app.add_option("--turn-yaw-rate", o->thresholds.turn_yaw_rate, "rad/s");
      app.add_option("--turn-curvature", o->thresholds.turn_curvature, "1/m");
      return CommandRunner([o] { return run_analyze(*o); });
    });

}  // namespace
}  // namespace up::launch
