// Finite-difference gradient check of GameFormer's imitation loss (GMM NLL of the best mode plus
// the label-smoothed score cross-entropy), including clamped log-sigmas and a masked score row.
#include "core/model/gmm_loss.h"

#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>

namespace up {
namespace {

using testing::check_gradients;
using testing::GradcheckCase;
using testing::random_tensor;

TEST(GmmLossGradcheck, MeansLogSigmasAndScores) {
  const int64_t batch = 2, agents = 3, modes = 4, steps = 5;
  // log sigma in [-3, 3]: some entries are clamped (zero gradient), most are not.
  Tensor gmm = random_tensor({batch, agents, modes, steps, 4}, 41, -3.0f, 3.0f);
  Tensor scores = random_tensor({batch, agents, modes}, 42, -2.0f, 2.0f);
  Tensor gt = random_tensor({batch, agents, steps, 3}, 43, -3.0f, 3.0f);
  gt.at({1, 2, 0, 0}) = 0.0f;  // this agent's score loss is masked out
  GmmLossCache cache;
  GradcheckCase c{.name = "gmm_loss",
                  .inputs = {&gmm, &scores},
                  .forward =
                      [&] {
                        const GmmLossResult r = gmm_loss_forward(gmm, scores, gt, {}, &cache);
                        return Tensor({1}, {r.loss});
                      },
                  .backward =
                      [&](const Tensor& dy) {
                        GmmLossGrads g = gmm_loss_backward(dy[0], cache);
                        return std::vector<Tensor>{g.gmm, g.scores};
                      }};
  testing::GradcheckOptions options;
  options.max_elements = 512;  // every gmm element (480)
  EXPECT_TRUE(check_gradients(c, options));
}

}  // namespace
}  // namespace up
