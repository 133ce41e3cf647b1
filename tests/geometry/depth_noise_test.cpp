#include "strux/geometry/depth_noise.hpp"

#include <gtest/gtest.h>

namespace strux {
namespace {

TEST(DepthNoiseModel, QuadraticAroundZ0InFloatAndDouble) {
  const DepthNoiseModel m{0.0012, 0.0019, 0.4};
  EXPECT_DOUBLE_EQ(m.Sigma(0.4), 0.0012);                         // smallest at z0
  EXPECT_NEAR(m.Sigma(3.0), 0.0012 + 0.0019 * 2.6 * 2.6, 1e-12);  // 1.4 cm at 3 m
  EXPECT_DOUBLE_EQ(m.Sigma(0.0), m.Sigma(0.8));                   // symmetric about z0
  EXPECT_NEAR(m.Sigma(3.0f), 0.014044f, 1e-6f);                   // float evaluation
  EXPECT_LT(m.Sigma(2.0), m.Sigma(5.0));
}

}  // namespace
}  // namespace strux
