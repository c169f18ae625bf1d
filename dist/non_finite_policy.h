// What every rank does when a step's loss or gradient is non-finite on any rank
// (dist/data_parallel.h): skip the step alike, or stop the job. Set by the dist.non_finite key.
#pragma once

namespace up::dist {

enum class NonFinitePolicy { kSkipStep, kStop };

}  // namespace up::dist
