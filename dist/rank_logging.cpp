#include "dist/rank_logging.h"

#include <string>

namespace up::dist {

void configure_rank_logging(const Communicator& comm, spdlog::level::level_enum level_on_root) {
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [rank " + std::to_string(comm.rank()) + "] [%l] %v");
  spdlog::set_level(comm.is_root() ? level_on_root : spdlog::level::warn);
}

}  // namespace up::dist
