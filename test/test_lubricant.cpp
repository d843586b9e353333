#include "valvetrain_hil/model/lubricant.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace valvetrain_hil::model;

TEST(Lubricant, ReynoldsLaw) {
  LubricantParameters l;
  l.viscosity_Pa_s = 0.01;
  l.reference_temperature_K = 363.15;
  l.law = ViscosityTemperatureLaw::Reynolds;
  l.reynolds_beta_1_K = 0.025;
  EXPECT_DOUBLE_EQ(viscosity_at(l, 363.15), 0.01);
  EXPECT_NEAR(viscosity_at(l, 373.15), 0.01 * std::exp(-0.25), 1e-15);
  EXPECT_GT(viscosity_at(l, 353.15), 0.01);
}

TEST(Lubricant, VogelLaw) {
  LubricantParameters l;
  l.viscosity_Pa_s = 0.01;
  l.reference_temperature_K = 363.15;
  l.law = ViscosityTemperatureLaw::Vogel;
  l.vogel_b_K = 900.0;
  l.vogel_c_K = 170.0;
  EXPECT_NEAR(viscosity_at(l, 363.15), 0.01, 1e-15);
  // ratio between two temperatures: exp(B/(T1-C) - B/(T2-C))
  EXPECT_NEAR(viscosity_at(l, 333.15) / viscosity_at(l, 373.15),
              std::exp(900.0 / (333.15 - 170.0) - 900.0 / (373.15 - 170.0)), 1e-12);
  EXPECT_THROW(viscosity_at(l, 160.0), std::domain_error);
}
