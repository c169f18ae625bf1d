// Whole-file reads and atomic whole-file writes (write to "<path>.tmp", then rename), so that a
// crash mid-write never leaves a half-written data file under the final name.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace up {

std::vector<uint8_t> read_file_bytes(const std::filesystem::path& path);  // throws naming the path
void write_file_atomic(const std::filesystem::path& path, std::span<const uint8_t> bytes);

}  // namespace up
