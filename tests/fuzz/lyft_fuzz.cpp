// libFuzzer target for the Lyft reader's two input-facing parts: byte 0 picks
//   0: the rest is a .zarray text checked against the agents dtype;
//   1: the rest is a blosc chunk of agent records (uncompressed size as its header claims, up to
//      4 MiB), decompressed with the header checks and decoded as packed agent records.
// Every rejection must be a std::exception. Run by tests/fuzz/run_importer_fuzzers.sh.
#include "storage/importers/blosc_chunk.h"
#include "storage/importers/lyft_records.h"
#include "storage/importers/zarr_array.h"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::span<const uint8_t> rest(data + 1, size - 1);
  constexpr size_t kAgentBytes = 116, kMaxBytes = size_t{4} << 20;
  try {
    if (data[0] == 0) {
      up::storage::parse_zarr_metadata(std::string_view(reinterpret_cast<const char*>(rest.data()), rest.size()),
                                       up::storage::lyft_agent_dtype(), "fuzz/.zarray");
    } else if (rest.size() >= 16) {
      uint32_t claimed;
      std::memcpy(&claimed, rest.data() + 4, 4);
      const size_t expected = std::min<size_t>(claimed, kMaxBytes) / kAgentBytes * kAgentBytes;
      const std::vector<uint8_t> raw = up::storage::decompress_blosc_chunk(rest, expected, kAgentBytes, "fuzz/0");
      up::storage::decode_lyft_agents(raw);
    }
  } catch (const std::exception&) {
  }
  return 0;
}
