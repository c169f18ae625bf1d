// `uniplanner checkpoint inspect PATH`: verifies a checkpoint and prints its metadata; the last
// line is always `params_sha256=<hex>` (the kill-and-resume test compares it between runs).
#include "launch/command_registry.h"
#include "storage/checkpoint.h"

#include <iostream>
#include <memory>

namespace up::launch {
namespace {

int inspect(const std::string& path, bool show_config) {
  const storage::CheckpointState s = storage::read_checkpoint(path);
  int64_t numel = 0, frozen_numel = 0;
  for (const storage::CheckpointTensor& t : s.parameters) {
    numel += static_cast<int64_t>(t.values.size());
    if (t.frozen) frozen_numel += static_cast<int64_t>(t.values.size());
  }
  std::cout << "file=" << path << "\n"
            << "format_version=" << storage::kCheckpointFormatVersion << "\n"
            << "phase=" << s.phase << "\n"
            << "phase_complete=" << (s.phase_complete ? "true" : "false") << "\n"
            << "phase_fingerprint=" << s.phase_fingerprint << "\n"
            << "config_sha256=" << s.config_sha256 << "\n"
            << "epoch=" << s.epoch << "\n"
            << "step=" << s.step << "\n"
            << "sampler=epoch " << s.sampler_epoch << ", batch " << s.sampler_position << "\n"
            << "world_size=" << s.world_size << "\n"
            << "learning_rate=" << s.learning_rate << " (schedule epoch " << s.lr_schedule_epoch << ")\n"
            << "optimizer_step=" << s.optimizer_step << "\n"
            << "parameters=" << s.parameters.size() << " tensors, " << numel << " values, " << frozen_numel
            << " frozen\n";
  for (const storage::RngStateRecord& rng : s.rng_states)
    std::cout << "rng." << rng.name << "=" << rng.state[0] << "," << rng.state[1] << "\n";
  for (const storage::NamedValue& metric : s.metrics)
    std::cout << "metric." << metric.name << "=" << metric.value << "\n";
  if (show_config) std::cout << "--- configuration\n" << s.config_text << "---\n";
  std::cout << "params_sha256=" << storage::parameters_sha256(s.parameters) << "\n";
  return 0;
}

CommandRegistrar registrar("checkpoint", "Inspect a training checkpoint", [](CLI::App& app) {
  app.require_subcommand(1);
  CLI::App* sub =
      app.add_subcommand("inspect", "Verify a checkpoint and print its metadata; last line params_sha256=<hex>");
  auto path = std::make_shared<std::string>();
  auto show_config = std::make_shared<bool>(false);
  sub->add_option("path", *path, "checkpoint file")->required();
  sub->add_flag("--config", *show_config, "also print the stored configuration");
  return CommandRunner([path, show_config] { return inspect(*path, *show_config); });
});

}  // namespace
}  // namespace up::launch
