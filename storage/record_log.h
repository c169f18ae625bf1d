// Append-only record files (RUN_DIR/metrics/<phase>.jsonl): the one kind of file that grows in
// place instead of being replaced through storage/atomic_file.h, and the one way to write it.
//
// The rule: a record is one line. append_record opens the file with O_APPEND, hands the whole
// line (newline included) to a single write(2), and fsyncs before it returns (and the directory,
// when it created the file). A crash can therefore damage only the last line, which is then a
// torn record without its newline. Readers take complete lines only and skip a last line that
// has no newline; the next append_record starts on a fresh line, so a torn record never glues
// onto the next one.
#pragma once

#include <filesystem>
#include <string_view>

namespace up::storage {

// `record` must not contain a newline. Throws std::system_error naming the path.
void append_record(const std::filesystem::path& path, std::string_view record);

}  // namespace up::storage
