// `uniplanner gen-closed-loop-data`: training scenes from the closed-loop world (the simulator's
// scenarios, observed through the simulator's ObservationBuilder, the expert's future as label)
// in the trainer's data.dir layout, with seeds disjoint from the synth-random/synth-hard splits.
#include "launch/command_registry.h"
#include "phases/closed_loop_training_data.h"

#include <iostream>

namespace up::launch {
namespace {

CommandRegistrar registrar(
    "gen-closed-loop-data", "Training scenes from the closed-loop scenarios (train with data.dir=DIR)",
    [](CLI::App& app) {
      auto o = std::make_shared<phases::ClosedLoopDataOptions>();
      app.add_option("--output", o->dir, "the trainer's data.dir")->required();
      app.add_option("--seed", o->seed, "training scenario stream")->capture_default_str();
      app.add_option("--train-per-type", o->train_per_type, "scenarios per type for scenes/train")
          ->capture_default_str();
      app.add_option("--heldout-per-type", o->heldout_per_type, "scenarios per type for scenes/heldout")
          ->capture_default_str();
      app.add_option("--samples", o->samples_per_scenario, "scenes per scenario")->capture_default_str();
      app.add_option("--pairs", o->pairs, "GFTM pairs (pairs/train)")->capture_default_str();
      app.add_option("--heldout-pairs", o->heldout_pairs, "GFTM pairs (pairs/heldout)")->capture_default_str();
      app.add_option("--avoid-seed", o->avoid.seed, "the evaluation splits' --seed")->capture_default_str();
      app.add_option("--avoid-per-type", o->avoid.per_type, "largest evaluation --per-type to avoid")
          ->capture_default_str();
      app.add_option("--avoid-hard-candidates", o->avoid.hard_candidates_per_type,
                     "largest evaluation --hard-candidates to avoid")
          ->capture_default_str();
      return CommandRunner([o] {
        const phases::TrainingSpecs specs = phases::write_closed_loop_training_data(*o);
        std::cout << "wrote " << specs.train.size() << " + " << specs.heldout.size() << " scenarios x "
                  << o->samples_per_scenario << " scenes to " << o->dir << " (" << specs.skipped
                  << " evaluation seeds skipped)\n";
        return 0;
      });
    });

}  // namespace
}  // namespace up::launch
