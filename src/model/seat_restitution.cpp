#include "valvetrain_hil/model/seat_restitution.h"

#include "valvetrain_hil/model/valve_train_element.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::model {

double seat_restitution(const ValveOnSeat& v, double arrival_speed_m_s) {
  if (!(v.lower_mass_kg > 0.0) || !(v.upper_mass_kg > 0.0) || !(v.seat.stiffness_N_m > 0.0))
    throw std::invalid_argument("seat_restitution: the valve's masses and the seat's stiffness must be positive");
  // State: lower and upper displacement (positive off the seat) and velocities; both arrive
  // together, the seat just touched.
  using State = Eigen::Vector4d;
  const auto rate = [&](const State& s) -> State {
    const ContactForce seat = evaluate(v.seat, -s[0], -s[2]);
    const double stem = v.stem_stiffness_N_m * (s[1] - s[0]) + v.stem_damping_Ns_m * (s[3] - s[2]);
    return {s[2], s[3], (seat.force_N + stem) / v.lower_mass_kg, -stem / v.upper_mass_kg};
  };
  const double period = 2 * M_PI * std::sqrt(v.lower_mass_kg / v.seat.stiffness_N_m);
  const double stem_period =
      v.stem_stiffness_N_m > 0.0
          ? 2 * M_PI / std::sqrt(v.stem_stiffness_N_m * (1 / v.lower_mass_kg + 1 / v.upper_mass_kg))
          : 0.0;
  const double dt = (stem_period > 0.0 ? std::min(period, stem_period) : period) / 400;
  State s(0.0, 0.0, -arrival_speed_m_s, -arrival_speed_m_s);
  double last_contact = 0.0;
  for (double t = 0.0; t < 50 * period + stem_period; t += dt) {
    const State k1 = rate(s);
    const State k2 = rate(s + 0.5 * dt * k1);
    const State k3 = rate(s + 0.5 * dt * k2);
    const State k4 = rate(s + dt * k3);
    s += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (evaluate(v.seat, -s[0], -s[2]).force_N > 0.0) last_contact = t;
    // Let go for good: off the seat and moving away a whole stem period after the last contact
    // (the lower mass can be pulled back onto it by the stem within one).
    const double centre = (v.lower_mass_kg * s[2] + v.upper_mass_kg * s[3]) / (v.lower_mass_kg + v.upper_mass_kg);
    if (t - last_contact > std::max(stem_period, period) && s[0] > 0.0 && centre > 0.0)
      return centre / arrival_speed_m_s;
  }
  return 0.0;
}

ValveOnSeat valve_on_seat(const ValveTrainElement& element) {
  const auto& stem = element.connections()[ValveTrainElement::kValveStem];
  const auto& seat = element.connections()[ValveTrainElement::kValveSeat];
  ValveOnSeat v;
  v.lower_mass_kg = element.mass()[ValveTrainElement::kValveLower];
  v.upper_mass_kg = element.mass()[ValveTrainElement::kValveUpper];
  v.stem_stiffness_N_m = stem.stiffness;
  v.stem_damping_Ns_m = stem.damping;
  v.seat = ContactLaw{seat.stiffness, seat.damping, 0.0};
  return v;
}

}  // namespace valvetrain_hil::model
