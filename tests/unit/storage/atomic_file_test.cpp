// The one crash-safe writer (storage/atomic_file.h) and the record appender
// (storage/record_log.h): the old file survives every failed write (a full disk included, on a
// 1 MiB tmpfs), temporaries are unique so two writers of one path never collide, and every error
// names the path and errno's text.
#include "storage/atomic_file.h"

#include "storage/checkpoint.h"
#include "storage/file_bytes.h"
#include "storage/record_log.h"

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

namespace up::storage {
namespace {

namespace fs = std::filesystem;

fs::path fresh_directory(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("uniplanner_atomic_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> leftovers(const fs::path& dir, const std::string& keep) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename() != keep) names.push_back(entry.path().filename().string());
  return names;
}

// A 1 MiB tmpfs mounted for one test, unmounted after it; empty when mounting is not permitted.
class SmallDisk {
 public:
  explicit SmallDisk(const std::string& name) : dir_(fresh_directory(name)) {
    mounted_ = ::mount("tmpfs", dir_.c_str(), "tmpfs", 0, "size=1m") == 0;
    if (!mounted_) error_ = std::strerror(errno);
  }
  ~SmallDisk() {
    if (mounted_) ::umount(dir_.c_str());
    fs::remove_all(dir_);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
  bool mounted_ = false;
  std::string error_;
};

#define REQUIRE_SMALL_DISK(disk)                                                                               \
  if (!(disk).mounted())                                                                                       \
  GTEST_SKIP() << "cannot mount a 1 MiB tmpfs here (" << (disk).error() << "); the full-disk case needs root " \
               << "and CAP_SYS_ADMIN"

TEST(AtomicFile, WritesAndReplacesAndLeavesNoTemporary) {
  const fs::path dir = fresh_directory("replace");
  const fs::path path = dir / "a.txt";
  write_file_atomically(path, "first");
  EXPECT_EQ(read_file_text(path), "first");
  write_file_atomically(path, std::string(3 << 20, 'x'));  // larger than the writer's buffer
  EXPECT_EQ(read_file_text(path), std::string(3 << 20, 'x'));
  EXPECT_TRUE(leftovers(dir, "a.txt").empty());
  fs::remove_all(dir);
}

TEST(AtomicFile, StreamingWriterFillsAHeaderLastAndAppearsOnlyAtCommit) {
  const fs::path dir = fresh_directory("stream");
  const fs::path path = dir / "s.bin";
  write_file_atomically(path, "old");
  {
    AtomicFileWriter out(path);
    out.write("....body");
    out.write_at(0, "HEAD", 4);
    EXPECT_EQ(out.size(), 8u);
    EXPECT_EQ(read_file_text(path), "old");  // not yet replaced
    EXPECT_TRUE(fs::exists(out.temporary()));
    out.commit();
  }
  EXPECT_EQ(read_file_text(path), "HEADbody");
  EXPECT_TRUE(leftovers(dir, "s.bin").empty());
  fs::remove_all(dir);
}

TEST(AtomicFile, AnAbandonedWriterRemovesItsTemporaryAndKeepsTheOldFile) {
  const fs::path dir = fresh_directory("abandon");
  const fs::path path = dir / "k.bin";
  write_file_atomically(path, "old");
  try {
    AtomicFileWriter out(path);
    out.write("half of the new");
    throw std::runtime_error("interrupted");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read_file_text(path), "old");
  EXPECT_TRUE(leftovers(dir, "k.bin").empty());
  fs::remove_all(dir);
}

TEST(AtomicFile, TwoWritersOfOnePathUseTwoTemporaries) {
  const fs::path dir = fresh_directory("unique");
  const fs::path path = dir / "shared.txt";
  AtomicFileWriter a(path), b(path);
  EXPECT_NE(a.temporary(), b.temporary());
  a.write("from a");
  b.write("from b");
  a.commit();
  EXPECT_EQ(read_file_text(path), "from a");
  b.commit();
  EXPECT_EQ(read_file_text(path), "from b");
  EXPECT_TRUE(leftovers(dir, "shared.txt").empty());
  fs::remove_all(dir);
}

TEST(AtomicFile, ConcurrentWritersNeverFailAndTheFileIsAlwaysOneWholeVersion) {
  const fs::path dir = fresh_directory("concurrent");
  const fs::path path = dir / "c.txt";
  auto content = [](int writer, int round) {
    return std::string(4096 + writer, static_cast<char>('a' + (round + writer) % 26));
  };
  std::vector<std::thread> writers;
  std::atomic<int> failures{0};
  for (int w = 0; w < 2; ++w)
    writers.emplace_back([&, w] {
      for (int round = 0; round < 50; ++round) try {
          write_file_atomically(path, content(w, round));
        } catch (const std::exception&) {
          ++failures;
        }
    });
  for (std::thread& t : writers) t.join();
  EXPECT_EQ(failures.load(), 0);
  const std::string last = read_file_text(path);
  ASSERT_TRUE(last.size() == 4096 || last.size() == 4097);
  EXPECT_EQ(last, std::string(last.size(), last[0]));
  EXPECT_TRUE(leftovers(dir, "c.txt").empty());
  fs::remove_all(dir);
}

TEST(AtomicFile, ErrorsNameThePathAndTheReason) {
  const fs::path path = fs::temp_directory_path() / "uniplanner_no_such_directory" / "x.txt";
  try {
    write_file_atomically(path, "x");
    FAIL() << "wrote into a missing directory";
  } catch (const std::system_error& e) {
    EXPECT_EQ(e.code().value(), ENOENT);
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOENT)), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, AFullDiskLeavesTheOldFileIntactAndNoTemporary) {
  SmallDisk disk("full");
  REQUIRE_SMALL_DISK(disk);
  const fs::path path = disk.dir() / "data.bin";
  write_file_atomically(path, std::string(300 << 10, 'o'));
  try {
    write_file_atomically(path, std::string(2 << 20, 'n'));  // twice the disk
    FAIL() << "a 2 MiB file fitted on a 1 MiB disk";
  } catch (const std::system_error& e) {
    EXPECT_EQ(e.code().value(), ENOSPC) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file_text(path), std::string(300 << 10, 'o'));
  EXPECT_TRUE(leftovers(disk.dir(), "data.bin").empty());
  write_file_atomically(path, std::string(500 << 10, 'm'));  // the space is free again
  EXPECT_EQ(read_file_text(path).size(), 500u << 10);
}

CheckpointState checkpoint_of(size_t values) {
  CheckpointState s;
  s.config_text = "seed=1\n";
  s.phase = "main";
  s.step = static_cast<int64_t>(values);
  s.parameters = {{"w", {static_cast<int64_t>(values)}, false, std::vector<float>(values, 0.5f)}};
  return s;
}

TEST(AtomicFile, AFullDiskDuringACheckpointLeavesThePreviousCheckpoint) {
  SmallDisk disk("checkpoint");
  REQUIRE_SMALL_DISK(disk);
  const std::string path = (disk.dir() / "latest.ckpt").string();
  write_checkpoint(path, checkpoint_of(1000));
  EXPECT_THROW(write_checkpoint(path, checkpoint_of(1 << 20)), std::system_error);  // 4 MiB of values
  const CheckpointState kept = read_checkpoint(path);
  EXPECT_EQ(kept.step, 1000);
  EXPECT_EQ(parameters_sha256(kept.parameters), parameters_sha256(checkpoint_of(1000).parameters));
  EXPECT_TRUE(leftovers(disk.dir(), "latest.ckpt").empty());
}

TEST(RecordLog, AppendsWholeLinesAndClosesOffATornLastRecord) {
  const fs::path dir = fresh_directory("records");
  const fs::path path = dir / "metrics.jsonl";
  append_record(path, R"({"epoch":1})");
  append_record(path, R"({"epoch":2})");
  EXPECT_EQ(read_file_text(path), "{\"epoch\":1}\n{\"epoch\":2}\n");
  write_file_atomically(path, read_file_text(path) + "{\"epo");  // a crash tore the third record
  append_record(path, R"({"epoch":3})");
  EXPECT_EQ(read_file_text(path), "{\"epoch\":1}\n{\"epoch\":2}\n{\"epo\n{\"epoch\":3}\n");
  EXPECT_THROW(append_record(path, "two\nlines"), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(RecordLog, AFullDiskIsAnErrorNamingTheFile) {
  SmallDisk disk("records");
  REQUIRE_SMALL_DISK(disk);
  write_file_atomically(disk.dir() / "filler", std::string((1 << 20) - 4096, 'f'));
  const fs::path path = disk.dir() / "m.jsonl";
  try {
    for (int i = 0; i < 1000; ++i) append_record(path, std::string(1000, 'r'));
    FAIL() << "1 MB of records fitted beside a full disk's filler";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace up::storage
