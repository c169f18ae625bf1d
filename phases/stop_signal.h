// SIGTERM and SIGUSR1 (what Slurm sends before preemption or at the time limit) request a
// checkpoint-and-exit: the handler only sets a flag; the phase runner checks it at every step
// boundary, agrees on it across ranks, writes a checkpoint and returns.
#pragma once

namespace up::phases {

void install_stop_signal_handlers();  // SIGTERM, SIGUSR1
bool stop_requested();
void request_stop();  // what the handlers call; tests call it directly
void clear_stop_request();

}  // namespace up::phases
