// A deflated .npz member of 4 GiB or more (what np.savez_compressed writes for a Table 1-sized pair
// set) reads: zlib is fed in pieces below its 32-bit counters, the member is allocated once at its
// checked size, and values past the 4 GiB mark land where numpy put them. The file is made by
// numpy from zeros (a few MB on disk); the test needs about 4.3 GB of memory.
#include "storage/atomic_file.h"
#include "storage/npz.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

namespace up::storage {
namespace {

namespace fs = std::filesystem;

constexpr int64_t kElements = (int64_t{1} << 30) + 16;  // float32: 4 GiB + 64 bytes

float element(const NpyArray& array, int64_t index) {
  float value;
  std::memcpy(&value, array.bytes.data() + index * 4, 4);
  return value;
}

TEST(NpzLargeMember, ReadsADeflatedMemberOfMoreThan4GiBThatNumpyWrote) {
  const fs::path dir = fs::temp_directory_path() / ("uniplanner_npz_4gib_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path path = dir / "large.npz";
  const std::string script =
      "import numpy as np, sys\n"
      "a = np.zeros(" +
      std::to_string(kElements) +
      ", dtype=np.float32)\n"
      "a[(1 << 30) - 1] = 3.0; a[1 << 30] = 5.0; a[-1] = 7.0\n"
      "np.savez_compressed(sys.argv[1], large=a)\n";
  const fs::path script_path = dir / "make.py";
  write_file_atomically(script_path, script);
  if (std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") != 0) GTEST_SKIP() << "no numpy";
  ASSERT_EQ(std::system(("/usr/bin/python3 " + script_path.string() + " " + path.string()).c_str()), 0);
  ASSERT_LT(fs::file_size(path), uint64_t{64} << 20) << "zeros should deflate to a few MB";

  const NpzArchive archive = read_npz(path);
  const NpyArray& large = archive.array("large");
  ASSERT_EQ(large.shape, Shape{kElements});
  ASSERT_EQ(large.bytes.size(), static_cast<size_t>(kElements) * 4);
  EXPECT_EQ(element(large, 0), 0.0f);
  EXPECT_EQ(element(large, (int64_t{1} << 30) - 1), 3.0f);  // the last float below 4 GiB
  EXPECT_EQ(element(large, int64_t{1} << 30), 5.0f);        // the first at 4 GiB
  EXPECT_EQ(element(large, kElements - 1), 7.0f);
  EXPECT_EQ(element(large, kElements - 2), 0.0f);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace up::storage
