// Expands command-line data arguments into files: a directory stands for its files with the given
// extension (sorted, so runs are reproducible); an empty directory or a missing path is an error
// naming it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace up::storage {

std::vector<std::filesystem::path> expand_data_files(const std::vector<std::string>& inputs,
                                                     const std::string& extension);

}  // namespace up::storage
