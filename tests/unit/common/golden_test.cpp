// The golden-comparison helper itself must be able to fail: tolerance, NaN handling, and clear
// errors for missing files, tensors, metadata and mismatched parameters.
#include "tests/common/golden.h"

#include "core/nn/linear.h"
#include "storage/safetensors.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>

namespace up::testing {
namespace {

namespace fs = std::filesystem;

TEST(GoldenCompare, PassesWithinAndFailsBeyondTheRelativeTolerance) {
  const Tensor expected({3}, {1.0f, -2.0f, 4.0f});
  EXPECT_TRUE(compare("close", Tensor({3}, {1.0f, -2.0f, 4.00003f}), expected, 1e-5));
  EXPECT_FALSE(compare("far", Tensor({3}, {1.0f, -2.0f, 4.001f}), expected, 1e-5));
  EXPECT_FALSE(compare("shape", Tensor({1, 3}, {1.0f, -2.0f, 4.0f}), expected, 1e-5));
}

TEST(GoldenCompare, SkipsReferenceNaNButNotActualNaN) {
  const Tensor expected({2}, {NAN, 1.0f});
  EXPECT_TRUE(compare("undefined skipped", Tensor({2}, {123.0f, 1.0f}), expected, 1e-5));
  EXPECT_FALSE(compare("actual NaN", Tensor({2}, {0.0f, NAN}), expected, 1e-5));
  EXPECT_FALSE(compare("nothing defined", Tensor({1}, {0.0f}), Tensor({1}, {NAN}), 1e-5));
}

class GoldenFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() / ("golden_test_" + std::to_string(::getpid()) + ".safetensors");
    storage::write_safetensors(path_,
                               {{"param.weight", Tensor({2, 3}, 0.5f)},
                                {"param.bias", Tensor({2}, 0.25f)},
                                {"input.mask", Tensor({2}, {0.0f, 1.0f})},
                                {"input.index", Tensor({2}, {4.0f, 1.5f})}},
                               {{"in_features", "3"}, {"name", "fc"}});
  }
  void TearDown() override { fs::remove(path_); }
  fs::path path_;
};

TEST_F(GoldenFileTest, ReadsParametersMasksAndMetadata) {
  const Golden golden = Golden::load(path_);
  ParameterStore store;
  Rng rng(0);
  Linear linear(store, "head.fc", {.in_features = 3, .out_features = 2}, rng);
  golden.load_parameters(store, "head.fc");
  EXPECT_EQ(store.find("head.fc.weight").value()[5], 0.5f);
  EXPECT_EQ(store.find("head.fc.bias").value()[1], 0.25f);
  const Mask mask = golden.input_mask("mask");
  EXPECT_FALSE(mask.ignored(0));
  EXPECT_TRUE(mask.ignored(1));
  EXPECT_EQ(golden.metadata_int("in_features"), 3);
}

TEST_F(GoldenFileTest, ErrorsNameTheFileAndTheKey) {
  const Golden golden = Golden::load(path_);
  try {
    golden.tensor("output.y");
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find(path_.string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("output.y"), std::string::npos);
  }
  EXPECT_THROW(golden.metadata_int("name"), std::runtime_error);
  EXPECT_THROW(golden.metadata("missing"), std::out_of_range);
  EXPECT_THROW(golden.input_indices("index"), std::runtime_error);  // 1.5 is not an index
  EXPECT_THROW(Golden::load(path_.string() + ".absent"), std::runtime_error);

  ParameterStore store;
  Rng rng(0);
  Linear wrong(store, "fc", {.in_features = 4, .out_features = 2}, rng);  // weight (2, 4)
  try {
    golden.load_parameters(store, "fc");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("param.weight"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(2, 3)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace up::testing
