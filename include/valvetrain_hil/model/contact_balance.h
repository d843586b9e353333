// The reduced element's contact balance (reduced_element.h) for several elements side by side:
// each contact's correction g (its force minus the base model's linear force) from
// g = F(d_lin - R g) - lin(d_lin - R g), Newton from the previous evaluation's answer, with
// one lane per element. The lanes are stored struct-of-arrays so that one Newton iteration of
// four elements is one pass of AVX2 instructions: one element at a time, the balance's branches,
// 3x3 inverse and contact laws were 40 % of an element's evaluation (callgrind, eight
// elements at 1100 r/min), three quarters of that in scalar code.
#pragma once

#include "valvetrain_hil/model/contact_law.h"

namespace valvetrain_hil::model {

struct ContactBalanceLanes {
  static constexpr int kLanes = 4;
  static constexpr int kContacts = 3;  // cam-tappet, rocker-valve, valve seat
  // Parameters, [contact][lane] (r: [row][column][lane]). Flags are 1 or 0.
  double r[kContacts][kContacts][kLanes];  ///< R = B^T G_res B: the dropped modes' flexibility between contacts
  double k[kContacts][kLanes], c[kContacts][kLanes];  ///< each contact law's stiffness and damping
  double w[kContacts][kLanes], inv_2w[kContacts][kLanes];  ///< its smoothing half-width, 1 / (2 w) (0 where w is 0)
  double gap[kContacts][kLanes];
  double in_base[kContacts][kLanes];  ///< the contact is closed in the base (its linear spring is in the modes)
  double held[kContacts][kLanes];     ///< held closed: ReducedElement::held_closed()
  double has_law[kContacts][kLanes];  ///< 0: the contact carries no force here (the seat, handled by impacts)
  // The compression without corrections: the modal state's projection plus the dropped modes'
  // quasi-static share, d_const + d_f f + d_u u + d_u_dot u' + d_u_ddot u'' + d_shaft u''_shaft
  // with f = k_in u + c_in u' the closed cam spring's force; its rate projection + rate_u_dot u'.
  double d_const[kContacts][kLanes], d_f[kContacts][kLanes], d_u[kContacts][kLanes], d_u_dot[kContacts][kLanes];
  double d_u_ddot[kContacts][kLanes], d_shaft[kContacts][kLanes], rate_u_dot[kContacts][kLanes];
  double k_in[kLanes], c_in[kLanes];

  /// Every lane idle: held, no stiffness (a balance that holds at once with zero forces).
  ContactBalanceLanes();
  void clear_lane(int lane);
};

/// One evaluation of the lanes' balances: in, each contact's compression and rate from the
/// modal state (projection, projection_rate), the input u, u', u'' with the shaft's share of
/// u'', and the warm start g; out, g, each contact's force, compression and its rate.
struct ContactBalanceState {
  static constexpr int kLanes = ContactBalanceLanes::kLanes, kContacts = ContactBalanceLanes::kContacts;
  double projection[kContacts][kLanes] = {}, projection_rate[kContacts][kLanes] = {};
  double u[kLanes] = {}, u_dot[kLanes] = {}, u_ddot[kLanes] = {}, u_ddot_shaft[kLanes] = {};
  double g[kContacts][kLanes] = {};
  double force[kContacts][kLanes] = {}, compression[kContacts][kLanes] = {}, rate[kContacts][kLanes] = {};
  double d_lin[kContacts][kLanes] = {};  ///< the compressions without corrections (solve's work space)
};

/// Newton on every lane: a lane stops at the first evaluation whose largest residual is below
/// tolerance_N (its forces and compressions those of that evaluation, g not moved), or after
/// max_iterations (g moved once more after the last evaluation). Each lane's result is what it
/// would be alone: a lane that has stopped is not moved by the others' further iterations.
void solve_contact_balance(const ContactBalanceLanes& lanes, ContactBalanceState& state, double tolerance_N,
                           int max_iterations);

}  // namespace valvetrain_hil::model
