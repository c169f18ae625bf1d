#include "dist/parameter_agreement.h"

#include "core/tensor/random.h"

#include <cstring>
#include <string>
#include <vector>

namespace up::dist {

uint64_t checksum_of(std::span<const float> values) {
  // Four independent lanes of a multiply-xor hash over the float bits, folded at the end.
  uint64_t lane[4] = {0x9e3779b97f4a7c15ULL, 0xbf58476d1ce4e5b9ULL, 0x94d049bb133111ebULL, 0x2545f4914f6cdd1dULL};
  const size_t n = values.size();
  for (size_t i = 0; i < n; ++i) {
    uint32_t bits;
    std::memcpy(&bits, &values[i], sizeof bits);
    uint64_t& h = lane[i & 3];
    h = (h ^ bits) * 0x100000001b3ULL;
  }
  uint64_t hash = splitmix64(n);
  for (uint64_t h : lane) hash = splitmix64(hash ^ h);
  return hash;
}

void broadcast_parameters(const Communicator& comm, ParameterStore& store) { comm.broadcast(store.values(), 0); }

namespace {
std::vector<uint64_t> gather(const Communicator& comm, uint64_t mine) {
  std::vector<uint64_t> all(static_cast<size_t>(comm.size()));
  comm.allgather(std::span<const uint64_t>(&mine, 1), std::span<uint64_t>(all));
  return all;
}

// Called on every rank once a mismatch is known: one allgather of per-parameter checksums.
std::string first_differing_parameter(const Communicator& comm, const ParameterStore& store) {
  const int count = store.count();
  std::vector<uint64_t> mine(static_cast<size_t>(count));
  for (int id = 0; id < count; ++id) {
    const ParameterInfo& info = store.info(id);
    mine[static_cast<size_t>(id)] =
        checksum_of(store.values().subspan(static_cast<size_t>(info.offset), static_cast<size_t>(info.numel)));
  }
  std::vector<uint64_t> all(mine.size() * static_cast<size_t>(comm.size()));
  comm.allgather(std::span<const uint64_t>(mine), std::span<uint64_t>(all));
  for (int id = 0; id < count; ++id)
    for (int r = 1; r < comm.size(); ++r)
      if (all[static_cast<size_t>(r * count + id)] != all[static_cast<size_t>(id)]) return store.info(id).name;
  return "(none: the blocks differ only in layout)";
}
}  // namespace

void check_parameters_agree(const Communicator& comm, const ParameterStore& store, int64_t step) {
  const std::vector<uint64_t> checksums = gather(comm, checksum_of(store.values()));
  std::string differing_ranks;
  for (int r = 1; r < comm.size(); ++r)
    if (checksums[static_cast<size_t>(r)] != checksums[0])
      differing_ranks += (differing_ranks.empty() ? "" : ", ") + std::to_string(r);
  if (differing_ranks.empty()) return;
  const std::string parameter = first_differing_parameter(comm, store);
  throw RanksDivergedError("parameters diverged across ranks at step " + std::to_string(step) + ": rank(s) " +
                           differing_ranks + " differ from rank 0, first in '" + parameter +
                           "'; stopping (resume from the last checkpoint)");
}

}  // namespace up::dist
