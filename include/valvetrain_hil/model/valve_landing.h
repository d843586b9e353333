// A valve's landing on its seat in the real-time model: the element reduced at a higher cut-off
// (its stem's and seat's modes kept, ~16 kHz) with the seat acting through its law, stepped
// in sub-steps inside the real-time model's step while the valve lands, and nowhere else.
//
// Why: below 4 kHz the chain has no stem or seat mode, so the valve's arrival on its seat can
// only be an impact with a restitution; its bounces, their timing and the chain's 3-4 kHz
// ringing after them then come out wrong (measured: the valve's first bounce 45.6 um below
// 4 kHz, 21.3 um below 16 kHz, the reference's 22.1 um; test_reduced_element). Keeping those
// modes for a whole run needs steps of ~12 us everywhere (3.1x the steps: README, "Two
// models"); a landing lasts about a millisecond of each cam revolution, so only the landing
// element is sub-stepped there, at its own step, and only then.
//
// The pushrod's end contacts (tappet-pushrod, pushrod-rocker) act here as the reference's
// unilateral laws; the other bases hold them closed. After a hard landing the valve's bounce
// throws the rocker and the pushrod back off the tappet, which in the reference stays near its
// cam (15 um) and held to the pushrod flew 72-77 um (eight elements at 1100 r/min, measured).
//
// The scheme is the real-time model's matched Verlet (realtime_model.h): each mode's own
// damping in its exact flow, its stiffness and the coupling (contacts, damping between modes,
// the input) in kicks, each mode's mass scaled so that its discrete frequency is its own.
// Nothing is allocated after construction.
#pragma once

#include "valvetrain_hil/model/contact_law.h"
#include "valvetrain_hil/model/reduced_element.h"

namespace valvetrain_hil::model {

class ValveLanding {
 public:
  using ModalVector = ReducedElement::ModalVector;
  using Forces = ReducedElementForces;
  /// The cam input at one instant (ReducedElement::evaluate's u, u', u'', the shaft's share of u'').
  struct Input {
    double u = 0.0, u_dot = 0.0, u_ddot = 0.0, u_ddot_shaft = 0.0;
  };
  /// A landing element's state: its modal coordinates in the landing base, the coupling
  /// accelerations and the forces of its last evaluation.
  struct State {
    ModalVector eta, eta_dot, accel;
    Forces forces;
  };

  /// @param steps_per_period sub-steps per period of the landing base's highest mode
  /// @throws std::invalid_argument where more than ReducedElement::kMaxModes modes lie below
  ///         the cut-off
  /// @param output_below_hz valve_acceleration() from the modes below it alone
  /// @param pushrod_contacts the pushrod's end contacts unilateral (else held closed, as the
  ///        other bases have them); only where the base keeps every mode of the chain (the
  ///        whole chain: 20 kHz on the default engine), else held closed too
  ValveLanding(const ValveTrainParameters& p, double cutoff_hz, double steps_per_period, double output_below_hz,
               bool pushrod_contacts = true);

  const ReducedElement& model() const { return model_; }
  /// The longest sub-step: steps_per_period per period of the highest retained mode, and half
  /// the explicit damping's limit (h c < 2 for its largest row sum c).
  double max_substep_s() const { return max_substep_; }
  /// Sub-steps for a step of h (equal ones).
  int substeps(double h) const;

  /// The landing from another base's state (eta, eta_dot under `from_forces`), projected across.
  void start(State& s, const ReducedElementProjection& from_base, int from_modes, const double* eta,
             const double* eta_dot, const Forces& from_forces, const Input& in) const;
  /// One sub-step of h, `in` the input at its end.
  void substep(State& s, double h, const Input& in);

  /// Whether the pushrod's end contacts both carry load (the other bases hold them closed).
  bool pushrod_contacts_closed(const State& s, const Input& in) const;

  /// The valve's velocity [m/s] (its lower mass, where the seat acts).
  double valve_velocity(const State& s, const Input& in) const;
  /// The valve's acceleration [m/s^2] at the last evaluation, from the modes below
  /// output_below_hz (sampled, the higher ones' ringing would alias: a 19.5 kHz mode lands at
  /// 0.5 kHz at a 20 kHz output).
  double valve_acceleration(const State& s, const Input& in) const;
  /// The valve's velocity [m/s] `ahead` seconds on from s, in sub-steps on `scratch` (s left
  /// as it is), the input on the parabola of its value, rate and acceleration in `in`: the
  /// second half of a sample's centred window (RealtimeModel::output).
  double valve_velocity_ahead(const State& s, double ahead, const Input& in, State& scratch);

 private:
  struct Flows {
    double h = 0.0;
    long used = 0;  // when last asked for (flows_for replaces the one used longest ago)
    ModalVector xx, xv, vx, vv, half_kick, inverse_mass;
  };
  /// The flows over h: three sub-step lengths cached (a step's, its half's in an opening
  /// window, RealtimeModel::advance_to, and a look ahead's over half of either).
  const Flows& flows_for(double h);

  /// The pushrod's end contacts as the reference has them, unilateral: the base holds them
  /// closed (its modes have their springs), so where one would pull, its spring's force is
  /// taken back out of s.accel.
  void open_pushrod_contacts(State& s, const double* eta_dot, const Input& in) const;

  ReducedElement model_;
  ReducedElementProbeSet valve_velocity_;
  // The pushrod's end contacts (tappet-pushrod, pushrod-rocker): each one's compression and
  // its rate (probes 2j and 2j + 1), law, and direction on the modes (the compression's row).
  static constexpr int kPushrodContacts = 2;
  bool unilateral_pushrod_ = true;
  ReducedElementProbeSet pushrod_contacts_;
  ContactLaw pushrod_laws_[kPushrodContacts];
  ModalVector pushrod_rows_[kPushrodContacts];
  double max_substep_ = 0.0;
  int output_modes_ = 0;
  static constexpr int kCachedFlows = 3;
  Flows flows_[kCachedFlows];
  int last_flows_ = 0;
  long flows_used_ = 0;
};

}  // namespace valvetrain_hil::model
