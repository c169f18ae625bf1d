// Logging for a data-parallel job: progress from rank 0, warnings and errors from any rank.
//
// configure_rank_logging() sets spdlog's default logger so that every line carries the rank
// ("[rank 1] [warning] ..."), rank 0 logs from `level_on_root` up and the other ranks from
// warning up. Call it once, after the Communicator exists.
#pragma once

#include "dist/communicator.h"

#include <spdlog/spdlog.h>

namespace up::dist {

void configure_rank_logging(const Communicator& comm, spdlog::level::level_enum level_on_root = spdlog::level::info);

}  // namespace up::dist
