// The valve's coefficient of restitution on its seat, from the reference element's own valve:
// its lower mass (where the seat acts) and upper mass (stem end, retainer, the spring's end
// share) on the stem's spring and damper, the seat's unilateral contact law. The real-time
// model drops the seat's and the stem's modes (6-11 kHz): it takes the valve's arrival on its
// seat as an impact, and this is the velocity the impact gives back (measured here: 0.49 for
// the default engine, so the valve bounces; a plastic impact, 0, left the seat's events
// without their bounces).
#pragma once

#include "valvetrain_hil/model/contact_law.h"

namespace valvetrain_hil::model {

struct ValveOnSeat {
  double lower_mass_kg = 0.0, upper_mass_kg = 0.0;
  double stem_stiffness_N_m = 0.0, stem_damping_Ns_m = 0.0;
  ContactLaw seat;
};

/// -v_after / v_before of the valve's centre of mass for an arrival at v_before (the
/// spring's force left out: over the ~0.1 ms of the impact it is the slower part); integrated
/// (classical RK4 at 1/400 of the seat's or the stem's period, the shorter) until the seat has
/// let go for good. 0 where the valve does not leave the seat within 50 seat periods.
double seat_restitution(const ValveOnSeat& valve, double arrival_speed_m_s = 1.0);

class ValveTrainElement;
/// The same for the reference element's valve.
ValveOnSeat valve_on_seat(const ValveTrainElement& element);

}  // namespace valvetrain_hil::model
