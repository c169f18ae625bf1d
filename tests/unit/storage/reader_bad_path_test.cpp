// Every file reader of storage/ refuses what is not a regular file, quickly and naming the path:
// a directory named like a data file (a.npz made `eval`, `analyze` and `pack` ask for 9.2e18
// bytes) and /dev/zero (the dictionary reader grew to 4.6 GB reading it). Sizes come from the
// file system, and a file that shrinks while it is read is an error, not a short read.
#include "storage/atomic_file.h"
#include "storage/checkpoint.h"
#include "storage/dictionary_file.h"
#include "storage/file_bytes.h"
#include "storage/importers/tfrecord_reader.h"
#include "storage/npz.h"
#include "storage/safetensors.h"
#include "storage/shard.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

namespace up::storage {
namespace {

namespace fs = std::filesystem;

void expect_refused(const std::string& path, const std::function<void(const std::string&)>& read) {
  try {
    read(path);
    FAIL() << "read " << path << " as a file";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("not a regular file"), std::string::npos) << what;
  }
}

const std::vector<std::pair<std::string, std::function<void(const std::string&)>>>& readers() {
  static const std::vector<std::pair<std::string, std::function<void(const std::string&)>>> all = {
      {"read_file_bytes", [](const std::string& p) { read_file_bytes(p); }},
      {"read_npz", [](const std::string& p) { read_npz(p); }},
      {"read_checkpoint", [](const std::string& p) { read_checkpoint(p); }},
      {"read_dictionary_file", [](const std::string& p) { read_dictionary_file(p); }},
      {"read_safetensors", [](const std::string& p) { read_safetensors(p); }},
      {"ShardReader", [](const std::string& p) { ShardReader reader{fs::path(p)}; }},
      {"TfRecordReader", [](const std::string& p) { TfRecordReader reader{fs::path(p)}; }},
  };
  return all;
}

TEST(ReaderBadPath, EveryReaderRefusesADirectoryNamingIt) {
  const fs::path dir = fs::temp_directory_path() / ("uniplanner_bad_path_" + std::to_string(::getpid()));
  const fs::path a_directory = dir / "a.npz";
  fs::create_directories(a_directory);
  for (const auto& [name, read] : readers()) {
    SCOPED_TRACE(name);
    expect_refused(a_directory.string(), read);
  }
  fs::remove_all(dir);
}

TEST(ReaderBadPath, EveryReaderRefusesDevZeroInsteadOfReadingItForever) {
  if (!fs::exists("/dev/zero")) GTEST_SKIP() << "no /dev/zero here";
  for (const auto& [name, read] : readers()) {
    SCOPED_TRACE(name);
    expect_refused("/dev/zero", read);
  }
}

TEST(ReaderBadPath, AMissingFileIsAnErrorNamingIt) {
  const std::string missing = (fs::temp_directory_path() / "uniplanner_no_such_file.npz").string();
  for (const auto& [name, read] : readers()) {
    SCOPED_TRACE(name);
    try {
      read(missing);
      FAIL() << "read a missing file";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
    }
  }
}

TEST(ReaderBadPath, ReadsStayInsideTheSizeTheFileSystemGives) {
  const fs::path path = fs::temp_directory_path() / ("uniplanner_bounded_" + std::to_string(::getpid()));
  write_file_atomically(path, "12345678");
  const InputFile file(path);
  EXPECT_EQ(file.size(), 8u);
  char out[16];
  EXPECT_THROW(file.read_at(4, out, 8), std::runtime_error);  // past the end the file system gives
  fs::resize_file(path, 2);                                   // the file shrinks under the reader
  try {
    file.read_at(0, out, 8);
    FAIL() << "a short read was taken for the whole";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("shrank"), std::string::npos) << e.what();
  }
  fs::remove(path);
}

}  // namespace
}  // namespace up::storage
