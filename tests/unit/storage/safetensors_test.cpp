#include "storage/safetensors.h"

#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

namespace up::storage {
namespace {

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("uniplanner_" + std::to_string(::getpid()) + "_" + name);
}

TEST(Safetensors, RoundTripsTensorsAndMetadata) {
  TensorMap tensors{{"a.weight", testing::random_tensor({3, 4}, 1)},
                    {"a.bias", testing::random_tensor({4}, 2)},
                    {"empty", Tensor({0, 5})}};
  const auto path = temp_path("roundtrip.safetensors");
  write_safetensors(path, tensors, {{"format", "pt"}});
  const SafetensorsFile file = read_safetensors(path);
  ASSERT_EQ(file.tensors.size(), 3u);
  EXPECT_EQ(file.metadata.at("format"), "pt");
  for (const auto& [name, tensor] : tensors) {
    EXPECT_EQ(file.tensors.at(name).shape(), tensor.shape()) << name;
    EXPECT_EQ(file.tensors.at(name).values(), tensor.values()) << name;
  }
  std::filesystem::remove(path);
}

TEST(Safetensors, TruncatedOrCorruptFilesNameTheProblem) {
  const auto path = temp_path("corrupt.safetensors");
  write_safetensors(path, {{"w", testing::random_tensor({8, 8}, 3)}});
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 4);
  try {
    read_safetensors(path);
    FAIL() << "a truncated file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'w'"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    const uint64_t huge = 1ull << 50;
    out.write(reinterpret_cast<const char*>(&huge), 8);
  }
  EXPECT_THROW(read_safetensors(path), std::runtime_error);
  std::filesystem::resize_file(path, 3);
  EXPECT_THROW(read_safetensors(path), std::runtime_error);
  std::filesystem::remove(path);
}

TEST(Safetensors, ParameterImportChecksNamesAndShapes) {
  ParameterStore store;
  store.declare("gftm.fusion.weight", {2, 3});
  store.declare("gftm.fusion.bias", {2});
  for (size_t i = 0; i < store.values().size(); ++i) store.values()[i] = static_cast<float>(i);
  TensorMap tensors = parameters_to_tensors(store);
  ParameterStore other;
  other.declare("gftm.fusion.weight", {2, 3});
  other.declare("gftm.fusion.bias", {2});
  tensors_to_parameters(tensors, other);
  EXPECT_TRUE(std::equal(other.values().begin(), other.values().end(), store.values().begin()));

  TensorMap wrong_shape = tensors;
  wrong_shape["gftm.fusion.bias"] = Tensor({3});
  EXPECT_THROW(tensors_to_parameters(wrong_shape, other), std::runtime_error);
  TensorMap extra = tensors;
  extra["unknown"] = Tensor({1});
  EXPECT_THROW(tensors_to_parameters(extra, other), std::runtime_error);
  EXPECT_NO_THROW(tensors_to_parameters(extra, other, /*strict=*/false));
}

// Interop both ways with the numpy-only Python writer the reference scripts use.
TEST(Safetensors, InteroperatesWithThePythonReferenceWriter) {
  if (std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") != 0) GTEST_SKIP() << "no numpy";
  const auto from_cpp = temp_path("from_cpp.safetensors");
  const auto from_python = temp_path("from_python.safetensors");
  write_safetensors(from_cpp, {{"x", Tensor({2, 2}, std::vector<float>{1, 2, 3, 4})}});
  const std::string script = "import sys; sys.path.insert(0, '" UNIPLANNER_SOURCE_DIR
                             "/tests/reference'); "
                             "import numpy as np, safetensors_io as io; t, _ = io.load('" +
                             from_cpp.string() +
                             "'); "
                             "assert t['x'].tolist() == [[1, 2], [3, 4]], t; "
                             "io.save('" +
                             from_python.string() + "', {'y': t['x'] * 2, 'z': np.arange(3)}, {'k': 'v'})";
  ASSERT_EQ(std::system(("/usr/bin/python3 -c \"" + script + "\"").c_str()), 0);
  const SafetensorsFile file = read_safetensors(from_python);
  EXPECT_EQ(file.tensors.at("y").values(), (std::vector<float>{2, 4, 6, 8}));
  EXPECT_EQ(file.tensors.at("z").values(), (std::vector<float>{0, 1, 2}));
  EXPECT_EQ(file.metadata.at("k"), "v");
  std::filesystem::remove(from_cpp);
  std::filesystem::remove(from_python);
}

}  // namespace
}  // namespace up::storage
