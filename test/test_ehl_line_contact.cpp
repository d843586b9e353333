// Dowson-Higginson line-contact film against the dimensional form of the same law, and the
// reduced modulus of steel on steel.
#include "valvetrain_hil/model/ehl_line_contact.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace valvetrain_hil::model;

TEST(EhlLineContact, ReducedModulusSteelOnSteel) {
  // 2/E' = 2 (1 - 0.09) / 2.1e11  ->  E' = 2.1e11 / 0.91 = 2.3077e11 Pa
  EXPECT_NEAR(reduced_modulus(2.1e11, 0.3, 2.1e11, 0.3), 2.1e11 / 0.91, 1e3);
}

TEST(EhlLineContact, MatchesDimensionalForm) {
  // The same law with the dimensionless groups multiplied out:
  // h_min = 2.65 (eta0 u)^0.70 alpha^0.54 E'^-0.03 R^0.43 (w/L)^-0.13.
  LineContact c;
  c.load_N = 1500;
  c.entraining_velocity_m_s = -1.2;  // sign does not matter
  c.reduced_radius_m = 0.012;
  c.length_m = 0.016;
  c.reduced_modulus_Pa = 2.3077e11;
  c.viscosity_Pa_s = 0.01;
  c.pressure_viscosity_1_Pa = 1.5e-8;
  const double h = dowson_higginson_min_film(c);
  const double dim = 2.65 * std::pow(0.01 * 1.2, 0.70) * std::pow(1.5e-8, 0.54) *
                     std::pow(2.3077e11, -0.03) * std::pow(0.012, 0.43) *
                     std::pow(1500.0 / 0.016, -0.13);
  EXPECT_NEAR(h, dim, 1e-6 * dim);
  // Order of magnitude of a cam-tappet film: a few tenths of a micrometre.
  EXPECT_GT(h, 0.05e-6);
  EXPECT_LT(h, 2e-6);
}

TEST(EhlLineContact, UndefinedWithoutLoadOrRadius) {
  LineContact c{0.0, 1.0, 0.01, 0.016, 2.3e11, 0.01, 1.5e-8};
  EXPECT_TRUE(std::isnan(dowson_higginson_min_film(c)));
  c.load_N = 100;
  c.reduced_radius_m = -0.001;
  EXPECT_TRUE(std::isnan(dowson_higginson_min_film(c)));
}
