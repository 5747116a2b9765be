// SPDX-License-Identifier: Apache-2.0
// (v, ω) → (speed, radius) at every edge case of kobuki_core's conversion.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "drivers/kobuki/diff_drive.hpp"

namespace followd::kobuki {
namespace {

TEST(KobukiDiffDrive, Straight) {
  EXPECT_EQ(to_base_control(0.1, 0.0), (BaseControl{100, 0}));
  EXPECT_EQ(to_base_control(-0.25, 0.0), (BaseControl{-250, 0}));
  EXPECT_EQ(to_base_control(0.3, 5e-5), (BaseControl{300, 0}));  // |ω| < 1e-4 counts as zero
  EXPECT_EQ(to_base_control(0.0, 0.0), (BaseControl{0, 0}));
}

TEST(KobukiDiffDrive, PureRotationUsesRadiusOne) {
  EXPECT_EQ(to_base_control(0.0, 1.0), (BaseControl{115, 1}));  // ω·b/2 = 230/2 mm/s
  EXPECT_EQ(to_base_control(0.0, -1.0),
            (BaseControl{-115, 1}));  // direction in the speed's sign, never radius -1
  EXPECT_EQ(to_base_control(0.0005, 1.0), (BaseControl{115, 1}));  // R = 0.5 mm ≤ 1
  EXPECT_EQ(to_base_control(5e-5, 2.0), (BaseControl{230, 1}));    // |v| < 1e-4
}

TEST(KobukiDiffDrive, ArcsCarryTheOuterWheelSpeed) {
  EXPECT_EQ(to_base_control(0.2, 0.5), (BaseControl{257, 400}));     // (400 + 115) · 0.5 = 257.5
  EXPECT_EQ(to_base_control(-0.2, 0.5), (BaseControl{-257, -400}));  // (−400 − 115) · 0.5
  EXPECT_EQ(to_base_control(0.2, -0.5), (BaseControl{257, -400}));   // (−400 − 115) · −0.5
  EXPECT_EQ(to_base_control(-0.2, -0.5), (BaseControl{-257, 400}));
}

TEST(KobukiDiffDrive, ClampsToInt16) {
  EXPECT_EQ(to_base_control(100.0, 0.0), (BaseControl{32767, 0}));
  EXPECT_EQ(to_base_control(-100.0, 0.0), (BaseControl{-32768, 0}));
  // (10 m/s, −5°/s): R = −114 592 mm is clamped, the speed comes from the unclamped radius and stays forward.
  const BaseControl c = to_base_control(10.0, -5.0 * M_PI / 180.0);
  EXPECT_EQ(c.radius_mm, -32768);
  EXPECT_EQ(c.speed_mmps, 10010);
}

TEST(KobukiDiffDrive, NonFiniteIsZero) {
  EXPECT_EQ(to_base_control(std::nan(""), 0.0), (BaseControl{0, 0}));
  EXPECT_EQ(to_base_control(0.1, std::numeric_limits<double>::infinity()), (BaseControl{0, 0}));
}

TEST(KobukiDiffDrive, InverseRoundTrips) {
  for (double v : {-0.5, -0.1, 0.0, 0.2, 0.7}) {
    for (double w : {-2.0, -0.3, 0.0, 0.5, 3.0}) {
      const Twist t = from_base_control(to_base_control(v, w));
      EXPECT_NEAR(t.v_mps, std::abs(v) < 1e-4 ? 0.0 : v, 0.01) << v << " " << w;
      EXPECT_NEAR(t.w_radps, w, 0.02) << v << " " << w;
    }
  }
}

}  // namespace
}  // namespace followd::kobuki
