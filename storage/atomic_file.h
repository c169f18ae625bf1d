// Crash-safe file replacement: the bytes go to "<path>.tmp", which is fsynced, renamed over
// <path>, and then the directory is fsynced, so after a crash <path> holds either the old or the
// new content, never a mix (distributed.md §7.7). Throws std::runtime_error naming the path and
// the failing call.
#pragma once

#include <string>
#include <string_view>

namespace up::storage {

void write_file_atomically(const std::string& path, std::string_view bytes);

// Removes stale "*.tmp" files left in `directory` by an interrupted write; returns how many.
int remove_stale_temporaries(const std::string& directory);

}  // namespace up::storage
