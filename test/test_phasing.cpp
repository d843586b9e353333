// Cam phasing from the firing order (DESIGN.md conventions).
#include "valvetrain_hil/model/phasing.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace valvetrain_hil::model;

namespace {
double deg(double d) { return d * M_PI / 180.0; }
}

TEST(Phasing, FiringOrder1342PutsCylindersAt0_90_180_270Deg) {
  Phasing p;
  p.firing_order = {1, 3, 4, 2};
  EXPECT_DOUBLE_EQ(firing_tdc_cam_angle(p, 1), 0.0);
  EXPECT_NEAR(firing_tdc_cam_angle(p, 3), deg(90), 1e-15);
  EXPECT_NEAR(firing_tdc_cam_angle(p, 4), deg(180), 1e-15);
  EXPECT_NEAR(firing_tdc_cam_angle(p, 2), deg(270), 1e-15);
  EXPECT_THROW(firing_tdc_cam_angle(p, 5), std::invalid_argument);
}

TEST(Phasing, LobeCentresAreDerivedAndWrapped) {
  Phasing p;
  p.firing_order = {1, 3, 4, 2};
  p.inlet_lobe_centre_rad = deg(230);
  p.exhaust_lobe_centre_rad = deg(127.5);
  CamParameters in2;
  in2.cylinder = 2;
  in2.kind = ValveKind::Inlet;
  EXPECT_NEAR(lobe_centre_cam_angle(p, in2), deg(270 + 230 - 360), 1e-12);
  CamParameters ex4;
  ex4.cylinder = 4;
  ex4.kind = ValveKind::Exhaust;
  EXPECT_NEAR(lobe_centre_cam_angle(p, ex4), deg(180 + 127.5), 1e-12);
}

TEST(Phasing, WrapAngle) {
  EXPECT_DOUBLE_EQ(wrap_angle(0.0), 0.0);
  EXPECT_NEAR(wrap_angle(-deg(10)), deg(350), 1e-12);
  EXPECT_NEAR(wrap_angle(deg(725)), deg(5), 1e-12);
  EXPECT_LT(wrap_angle(2 * M_PI - 1e-17), 2 * M_PI);
}
