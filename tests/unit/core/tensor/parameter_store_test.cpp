#include "core/tensor/parameter_store.h"

#include <gtest/gtest.h>

namespace up {
namespace {

TEST(ParameterStore, ContiguousBlocksInDeclarationOrder) {
  ParameterStore store;
  ParamRef a = store.declare("gftm.lstm.weight_ih_l0", {8, 5});
  ParamRef b = store.declare("gftm.lstm.bias_ih_l0", {8});
  EXPECT_EQ(a.info().offset, 0);
  EXPECT_EQ(b.info().offset, 40);
  EXPECT_EQ(store.numel(), 48);
  EXPECT_EQ(store.grads().size(), 48u);
  EXPECT_EQ(a.value_matrix().rows(), 8);
  EXPECT_EQ(a.value_matrix().cols(), 5);
  EXPECT_THROW(store.declare("gftm.lstm.bias_ih_l0", {8}), std::invalid_argument);
  EXPECT_EQ(store.find("gftm.lstm.bias_ih_l0").id, b.id);
  EXPECT_THROW(store.find("nope"), std::out_of_range);
}

TEST(ParameterStore, FreezingIsByModulePrefix) {
  ParameterStore store;
  store.declare("gftm.lstm.weight_ih_l0", {2, 2});
  store.declare("gftm_head.weight", {2, 2});
  store.declare("encoder.weight", {2, 2});
  EXPECT_EQ(store.set_frozen("gftm", true), 1);  // "gftm_head" is not under "gftm"
  EXPECT_TRUE(store.is_frozen(0));
  EXPECT_FALSE(store.is_frozen(1));
  EXPECT_FALSE(store.any_trainable("gftm"));
  EXPECT_TRUE(store.any_trainable(""));
  EXPECT_EQ(store.trainable_numel(), 8);
}

}  // namespace
}  // namespace up
