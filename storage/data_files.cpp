#include "storage/data_files.h"

#include <algorithm>
#include <stdexcept>

namespace up::storage {

std::vector<std::filesystem::path> expand_data_files(const std::vector<std::string>& inputs,
                                                     const std::string& extension) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  for (const std::string& input : inputs) {
    if (fs::is_directory(input)) {
      std::vector<fs::path> found;
      for (const auto& entry : fs::directory_iterator(input))
        if (entry.path().extension() == extension) found.push_back(entry.path());
      if (found.empty()) throw std::runtime_error(input + ": directory holds no " + extension + " files");
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::exists(input)) {
      files.emplace_back(input);
    } else {
      throw std::runtime_error(input + ": no such file or directory");
    }
  }
  return files;
}

}  // namespace up::storage
