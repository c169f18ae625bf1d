// CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID): what a helper thread (the reduction
// thread, the progress thread) has taken from the cores the training threads compute on.
#pragma once

namespace up::dist {

double this_thread_cpu_seconds();

}  // namespace up::dist
