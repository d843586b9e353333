// The valve's restitution on its seat (the real-time model's seat impacts) against the
// closed form for a rigid valve on a spring-dashpot seat, and on the default engine's valve.
#include "valvetrain_hil/model/seat_restitution.h"

#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/model/valve_train_element.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace valvetrain_hil;
using namespace valvetrain_hil::model;

namespace {
/// A mass M arriving at v0 on k, c (penetration x: M x'' = -(k x + c x') while that is a push):
/// x' = v0 e^(-b t) (cos w t - (b / w) sin w t), b = c / 2M, w = sqrt(k / M - b^2); the push
/// k x + c x' ends at tan(w t) = -c w / (k - c b).
double kelvin_voigt_restitution(double mass, double k, double c) {
  const double b = c / (2 * mass), w = std::sqrt(k / mass - b * b);
  const double t = (M_PI - std::atan2(c * w, k - c * b)) / w;
  return -std::exp(-b * t) * (std::cos(w * t) - b / w * std::sin(w * t));
}

ValveOnSeat stiff_stem(double seat_damping) {
  ValveOnSeat v;
  v.lower_mass_kg = 0.066;
  v.upper_mass_kg = 0.028;
  v.stem_stiffness_N_m = 1e12;  // a rigid valve: its stem mode 1000 times the seat's frequency
  v.seat = ContactLaw{3e8, seat_damping, 0.0};
  return v;
}
}  // namespace

TEST(SeatRestitution, ARigidValveOnAnUndampedSeatComesBackAtItsArrivalSpeed) {
  EXPECT_NEAR(seat_restitution(stiff_stem(0.0)), 1.0, 1e-4);
}

TEST(SeatRestitution, ARigidValveOnASpringDashpotSeatFollowsTheClosedForm) {
  for (const double zeta : {0.02, 0.04, 0.1, 0.3}) {
    const ValveOnSeat v = stiff_stem(0.0);
    const double mass = v.lower_mass_kg + v.upper_mass_kg, c = 2 * zeta * std::sqrt(3e8 * mass);
    const double e = seat_restitution(stiff_stem(c)), expected = kelvin_voigt_restitution(mass, 3e8, c);
    std::printf("damping ratio %.2f: restitution %.5f, closed form %.5f\n", zeta, e, expected);
    EXPECT_NEAR(e, expected, 1e-3) << "damping ratio " << zeta;
  }
}

TEST(SeatRestitution, TheDefaultEnginesValveBouncesLessThanARigidOne) {
  // Its stem (5.6 kHz) takes part of the impact's energy into the valve's own vibration.
  const auto e = config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
  const ValveOnSeat v = valve_on_seat(ValveTrainElement(e.valve_trains[2]));
  const double r = seat_restitution(v), slow = seat_restitution(v, 0.1);
  ValveOnSeat rigid = v;
  rigid.stem_stiffness_N_m = 1e12;
  rigid.stem_damping_Ns_m = 0.0;
  const double r_rigid = seat_restitution(rigid);
  std::printf("In.2's valve on its seat: restitution %.4f (at 0.1 m/s %.4f), rigid valve %.4f\n", r, slow, r_rigid);
  EXPECT_GT(r, 0.2);
  EXPECT_LT(r, r_rigid - 0.1);
  EXPECT_NEAR(slow, r, 1e-3);  // linear laws: independent of the arrival speed
}

TEST(SeatRestitution, AValveWithoutMassOrSeatIsRefused) {
  ValveOnSeat v = stiff_stem(0.0);
  v.lower_mass_kg = 0.0;
  EXPECT_THROW(seat_restitution(v), std::invalid_argument);
}
