// The real-time model: derived from the same engine description as the reference model by
// modal reduction below a cut-off frequency, stepped at a fixed step with a fixed, bounded
// amount of work and no allocation per step.
//
//  - camshaft: in each bending plane and in torsion, the FE shaft's modes below the cut-off
//    (modal_reduction.h) with the cam nodes as attachments, in bending with support modes a
//    little above it (RealtimeModelOptions::shaft_support_factor); the dropped modes' static
//    flexibility at a cam is put in series with that cam's contact (so the static deflection
//    under a cam force stays exact), and between cams it acts with the previous step's forces;
//  - each valve train: reduced_element.h (its modes below the cut-off, residual flexibility
//    along the three contacts that can open, an algebraic contact balance) in two bases, the
//    valve off its seat and on it, switched when the valve reaches or leaves its seat (the
//    seat's stiffness never enters the open base's coordinates: there it would be a ~6 kHz
//    mode at any cut-off, which set the step's stability and rang on after seating); its input
//    acceleration includes the shaft's at the cam (the previous step's), so the dropped modes'
//    inertia rides on the shaft too;
//  - the EHL film and friction (cam_tappet_contact.h's lubricated part) once per step, the
//    film advanced by its exact relaxation toward the Dowson-Higginson value, limited by the
//    squeeze film, so its 10 us time constant sets no step limit.
// The step kicks the coupling forces (contacts, damping between modes, the input) and moves
// each modal coordinate by the exact flow of its own damping (modal_flow.h), so the
// Rayleigh-overdamped high shaft modes set no step limit; its own stiffness goes in the kicks
// (velocity Verlet; by default with each coordinate's mass scaled so that Verlet's discrete
// frequency is the mode's own) or in the flow (trigonometric): RealtimeScheme. The
// velocity-dependent forces are taken at a predicted velocity. The step is 1 / (steps_per_period
// x the highest retained frequency): w h <= 2 pi / 5 by default (one 50 us step per 20 kHz
// sample at the 4 kHz cut-off), within the matched scheme's limit w h < pi, with h c <= 1/2 for
// the explicit damping between modes (largest row sum c), and half steps for a while after each
// valve opening (opening_window_s).
#pragma once

#include "valvetrain_hil/model/cam_profile.h"
#include "valvetrain_hil/model/cam_tappet_contact.h"
#include "valvetrain_hil/model/engine_parameters.h"
#include "valvetrain_hil/model/modal_flow.h"
#include "valvetrain_hil/model/reduced_element.h"
#include "valvetrain_hil/model/valve_landing.h"
#include "valvetrain_hil/model/simulation_output.h"
#include "valvetrain_hil/model/speed_profile.h"

#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

namespace valvetrain_hil::model {

/// How a step treats each modal coordinate's own stiffness (its own damping is always in the
/// exact flow, so the Rayleigh-overdamped high shaft modes set no step limit).
enum class RealtimeScheme {
  /// In the kicks (velocity Verlet): static and quasi-static (inertial) response exact; a mode
  /// at w is stepped as if at (2 / h) asin(w h / 2), w (1 + (w h)^2 / 24) for small w h: +1.6 %
  /// for the top retained mode at w h = 2 pi / 10, +8 % at 2 pi / 5 (a 3 kHz surge mode of the
  /// valve spring +3.7 % at 50 us, measured in its phase over the lift). Needs w h < 2.
  Verlet,
  /// Verlet with each modal coordinate's mass scaled by mu = ((w h / 2) / sin(w h / 2))^2, so
  /// that Verlet's discrete frequency (2 / h) asin(w h / (2 sqrt(mu))) is w exactly at any step
  /// (the idea of selective mass scaling in explicit finite elements, here chosen to cancel
  /// Verlet's dispersion instead of to lengthen the step): static response exact, every retained
  /// frequency exact, the quasi-static inertia of the top modes over by mu - 1 (13.4 % for a
  /// 3.9 kHz mode at 50 us, 3.3 % at 25 us; the low modes that carry the chain's motion
  /// under the cam: 735 Hz, 0.4 %). The default. Needs w h < pi.
  MatchedVerlet,
  /// In the exact flow with filtered kicks (Gautschi's method, modal_flow.h): every retained
  /// frequency exact at any step; but the shaft's and the elements' coordinates are coupled
  /// through the stiff cam contact by kicks alone, and the filtered kicks misweight that
  /// coupling: the cam force on the lobe is low by an apparent 0.14 kg times the cam's
  /// acceleration at 25 us and 0.46 kg at 50 us (In.2 at 700 r/min, lobe mean -1.3 % and
  /// -5.8 %; measured). Needs w h < pi.
  Trigonometric,
};
/// "verlet", "matched-verlet", "trigonometric"
const char* to_string(RealtimeScheme s);

struct RealtimeModelOptions {
  double cutoff_hz = 4000.0;       ///< modes below it are kept, everywhere
  /// Steps per period of the highest retained frequency (w h = 1.26 against the matched
  /// scheme's limit of pi; one step per 20 kHz sample at the 4 kHz cut-off, whose highest
  /// retained mode is 3.9 kHz).
  double steps_per_period = 5.0;
  /// Fixed step [s]; 0: from steps_per_period.
  double step_s = 0.0;
  RealtimeScheme scheme = RealtimeScheme::MatchedVerlet;
  /// The shaft's acceleration at a cam in its element's input acceleration (the previous
  /// step's; with the valve off its seat): the element's dropped modes' inertia then rides on
  /// the shaft too. Off only to measure what it does.
  bool shaft_inertia_at_cams = true;
  /// With > 0: after a valve opens (its rocker takes up the lash, or it leaves its seat) the
  /// steps are halved for this long [s], the step in which it opened taken again in halves
  /// (at most three evaluations per step): at one step per sample a whole step spans the
  /// opening impact's rise and the top retained modes ring for a while after it. Measured on
  /// In.2 against the reference at one 50 us step per 20 kHz sample (matched scheme): peak
  /// cam force 7.7 % off at 700 r/min with whole steps throughout, 0.6 / 1.7 / 2.3 % at 700 / 900
  /// / 1100 r/min with a 0.3 ms window, at 1.19 steps per sample (eight elements, 1100 r/min;
  /// README, "Two models"). 0: whole steps throughout.
  double opening_window_s = 0.3e-3;
  /// A valve reaching its seat bounces with the restitution of the reference element's valve
  /// on its seat (seat_restitution.h; 0.49 on the default engine) while the bounce is at
  /// least a step long, then stays on it; off: every arrival plastic. Measured on In.2 at
  /// 700 r/min: the valve acceleration below the cut-off over the cycle r 0.89, NRMSE 0.47
  /// against r 0.82, NRMSE 0.59 plastic (README, "Two models").
  bool seat_bounces = true;
  /// The shaft's bending modes from the cut-off up to this multiple of it are kept as support
  /// modes: the step still follows the modes below the cut-off, and they are stepped by plain
  /// Verlet (no mass scaling), which keeps their static flexibility and their inertia below the
  /// cut-off (the matched scheme's mass scaling would overstate that inertia by mu - 1, 19 % for
  /// the 4.4 kHz pair at 51.5 us; unscaled, Verlet steps that pair as if 11 % higher, which is
  /// above the cut-off either way). With the static residual alone the coupled shaft-element
  /// modes near the cut-off came out 3.0-3.6 % high with eight elements (3.2 and 3.5 kHz); with
  /// the pair near 4.4 kHz kept, 1.05 %. 1: none. The step is held to w h <= 1.6 for them
  /// (Verlet needs w h < 2): with a larger factor that can shorten the step.
  double shaft_support_factor = 1.25;
  /// A tappet leaving its cam with the valve seated (on the base circle, thrown off by the
  /// shaft's bending under the neighbours' events, with eight elements) flies on the
  /// tappet-free base (reduced_element.h), which retains the tappet side's whole mass, if the
  /// flight its speed gives against the return preload (2 v / a) lasts at least this many
  /// steps, and lands back on the seated base; shorter flights stay with the seated base's
  /// contact balance. The seated base retains 59 % of that mass: In.2 at 700 r/min with eight
  /// elements, flying there, decelerated at 64 m/s^2 against the reference's 39; with one
  /// step the tappet chattered between the bases at the start of a flight, each landing's
  /// projection losing the dropped modes' share of its motion (launched at 62 mm/s against the
  /// reference's 87, 33 um high against 50); with four, 82 mm/s, 51 um, 43 m/s^2 (measured;
  /// make fidelity: README, "Two models"). 0: every flight on the seated base.
  double tappet_flight_steps = 4.0;
  /// With > 0 (opt-in): each valve's landing on its seat on a landing base of this cut-off
  /// (its stem's and seat's modes kept, the seat acting through its law: valve_landing.h),
  /// that element alone sub-stepped inside the step (landing_steps_per_period per period of
  /// the landing base's highest mode) from just before its touch-down until the seat has held
  /// its valve for landing_settle_s, or it flies off; 0: the arrival taken as an impact
  /// (seat_bounces). Its pushrod's end contacts act as the reference's laws
  /// (landing_pushrod_contacts). Measured (README, "Two models"; 20000 is the whole chain, 26
  /// modes to 19.5 kHz on the default engine): the valve acceleration over issue 4's matrix (700,
  /// 900, 1100 r/min, one element and eight, 27 cases) NRMSE median 13.5 % against 23.1 % off,
  /// r >= 0.95 in 26 against 25; In.2 alone at 700 r/min 8.6 % against 15.8 %; but the
  /// landings cost the speed bar (make bench). Hence off by default.
  double landing_cutoff_hz = 0.0;
  /// A guard: were a landing's sample without a step before it, its valve's acceleration from
  /// its base's modes below this [Hz] (ValveLanding::valve_acceleration). A landing always
  /// starts after a step, so the centred mean serves every sample.
  double landing_output_below_hz = 10000.0;
  /// The pushrod's end contacts (tappet-pushrod, pushrod-rocker) unilateral during a landing,
  /// as the reference has them (ValveLanding; the other bases hold them closed, and so does a
  /// landing base that drops modes), and a landing not ended while one is open (but at
  /// landing_max_s). Measured with eight elements at 1100 r/min: after In.2's landing the
  /// reference's pushrod leaves the tappet (its contact's spring would carry 11 kN of tension)
  /// and the tappet flies 15 um off its cam; with these 13-22 um, held closed 72-77 um (that
  /// landing is chaotic: rounding-level changes move it within those ranges).
  bool landing_pushrod_contacts = true;
  /// The landing's sub-steps per period of its base's highest mode.
  double landing_steps_per_period = 5.0;
  /// A landing starts where the valve's gap to its seat is below its closing speed times this
  /// many steps (1.5: it starts within the step before the touch-down; detected only once the
  /// valve is through its seat, the contact would start with its stiffness times that
  /// penetration).
  double landing_entry_steps = 1.5;
  /// A landing ends on the seated base once the seat has held the valve for this long [s]
  /// without letting go (two periods of the stem's and seat's ~10 kHz ringing; its valve then
  /// rests on the seat, the chain's ringing on with the seated base's modes).
  double landing_settle_s = 0.2e-3;
  /// A landing ends on the open base where the valve leaves its seat for a flight (2 v / a
  /// against its spring's preload) of at least this many steps; the bounces of a landing are
  /// shorter (0.5 of its arrival speed: ~1.6 steps at 700 r/min) and stay in it.
  double landing_flight_steps = 3.0;
  /// A landing ends in flight only where its valve's velocity projected on the open base is
  /// within this of its own [m/s] (after a bounce into the rocker the stem's and seat's modes
  /// carried 43 % of it).
  double landing_leave_speed_m_s = 0.03;
  /// The longest landing [s]: then the base the seat calls for, whatever the valve does (with
  /// a pushrod contact open, the projection onto that base pulls its parts together).
  /// (Neither settle nor flight ends a landing while a pushrod contact is open:
  /// landing_pushrod_contacts.)
  double landing_max_s = 3e-3;
};

class RealtimeModel {
 public:
  using Options = RealtimeModelOptions;

  /// @throws std::invalid_argument for a shaft without journals, unknown names, or a cut-off
  ///         that keeps nothing
  RealtimeModel(const EngineParameters& engine, const std::vector<std::string>& active,
                SpeedProfile speed, Options options = Options());
  ~RealtimeModel();
  RealtimeModel(const RealtimeModel&) = delete;
  RealtimeModel& operator=(const RealtimeModel&) = delete;

  /// Quasi-static start at t0 (as the reference model's: equilibrium under preloads and cam
  /// lifts, velocities from its rate of change, films at steady state).
  void reset(double t0);
  /// One step of length h (normally step_s()). Returns false, with failure_reason(),
  /// if the state stopped being finite.
  bool step(double h);
  /// Whole steps to model time t, of equal length no longer than step_s().
  bool advance_to(double t);
  double time_s() const { return t_; }
  double step_s() const { return step_; }

  /// Outputs at time_s(). Each valve's acceleration is its mean over the step either side of
  /// time_s() (a landing's second half looked ahead on a copy of its state), plus the seat's
  /// impacts since the previous output as the mean acceleration over that interval (reported
  /// once: hence not const).
  void output(Sample& out);
  const OutputLayout& layout() const { return layout_; }
  std::string failure_reason() const { return failure_; }
  const SpeedProfile& speed() const { return speed_; }
  /// Live speed: from model time t (>= time_s()), ramp toward target (SpeedProfile::command).
  void command_speed(double t, double target_rad_s, double ramp_rad_s2) { speed_.command(t, target_rad_s, ramp_rad_s2); }
  const Options& options() const { return options_; }
  /// Live oil temperature [K]: every contact's viscosity follows the configured temperature law
  /// from the next step on (allocation-free).
  void set_oil_temperature(double temperature_K);
  double oil_temperature_K() const { return oil_temperature_K_; }
  /// Starts again at model time t from the quasi-static state, with the input at `drive`
  /// (angle and speed held from there): a reloaded model taking over a running one.
  void restart(double t, const DriveState& drive);
  /// Valve deactivation (a lost-motion lifter, allocation-free): a disengaged element's tappet
  /// no longer follows its lobe, the valve stays on its seat. The change takes effect when the
  /// element's cam is next on its base circle (where a latching lifter switches: unloaded).
  /// @throws std::out_of_range for an element index not in the layout
  void set_engaged(std::size_t element, bool engaged);
  bool engaged(std::size_t element) const;
  long steps_taken() const { return steps_; }
  long evaluations() const { return evaluations_; }
  /// Valve openings the step did not foresee (valve_may_open): their step not taken again in
  /// halves, the window opened after it.
  long unforeseen_openings() const { return unforeseen_openings_; }
  /// Valve landings taken on the landing base (RealtimeModelOptions::landing_cutoff_hz).
  long landings() const { return landings_; }

  /// The variant of the step's vector code this CPU runs: "x86-64-v3" (AVX2 and FMA, chosen at
  /// load time where the CPU has them) or "baseline".
  static const char* simd_variant();

  /// What the reduction kept.
  struct Retained {
    std::vector<double> element_hz;       ///< first element's modes (each element alike)
    std::vector<double> bending_y_hz, bending_z_hz, torsion_hz;  ///< the bare shaft's, support modes included
    double highest_hz = 0.0;  ///< below the cut-off: what sets the step
    double highest_support_hz = 0.0;  ///< the shaft's support modes' highest (0: none)
    int coordinates = 0;  ///< modal coordinates in all
    /// Largest row sum of the damping between modes (the part integrated explicitly).
    double coupling_damping_1_s = 0.0;
    std::vector<double> landing_hz;  ///< first element's landing base's modes (empty: no landing base)
    double landing_substep_s = 0.0;  ///< its longest sub-step
  };
  const Retained& retained() const { return retained_; }
  /// Natural frequencies [Hz] of the whole reduced model linearised as the reference's modal
  /// analysis is (every active element at rest with its valve open, lash taken up; input at
  /// rest), ascending: what the fidelity check compares with the reference's modes.
  /// (Evaluates the model on the side; the run's state is restored.)
  std::vector<double> linearised_frequencies_hz();

 private:
  struct ElementMotion;
  struct Element;
  struct Shaft;
  /// Accelerations of the modal coordinates; with coupling_only, without each coordinate's own
  /// stiffness and damping (what the step's exact flow integrates).
  void evaluate(double t, const double* x, const double* v, double* a, bool coupling_only = false);
  void update_films(double h);
  /// The element's coordinates' flows from its base's (Element::base_flows).
  void load_base(Element& el);
  /// The element in `base` from now on; `project`: its state carried across
  /// (ReducedElement::project), else zeroed.
  void set_base(Element& el, int base, bool project);
  /// The base the seat's state of the last evaluation calls for (the quasi-static start).
  static int seat_base(const Element& el);
  /// The base the element's contacts call for after a step of h: the seat's (seat_base()),
  /// and the tappet-free one while the tappet flies with the valve seated.
  int contact_base(const Element& el, double h) const;
  /// After a step of h: a valve that reached its seat bounces off it (seat_bounces) or, where
  /// the bounce would be shorter than a step, goes to the seated base; one the seat no longer
  /// holds goes back to the open base (the state projected across).
  void contact_switches(double h);
  /// The element's landing (ValveLanding): entered from the open base just before its valve
  /// reaches the seat, sub-stepped over the step that ends at t (evaluate), left for the open
  /// or the seated base (landing_done); the element's slots in the state held at zero meanwhile.
  bool lands_within(const Element& el, double h) const;
  void enter_landing(Element& el);
  // The valve's acceleration at a sample: its mean over the last step's second half and the
  // next step's first (what the reference's samples read once low-passed at the cut-off; see
  // output()).
  double centred_valve_accel(Element& el);
  // Where a switch at the step's end changes the valve's acceleration: the back half from the
  // acceleration before it.
  void keep_back_half(Element& el, double h) const;
  void land(Element& el, double t);
  int landing_done(const Element& el, double h) const;
  /// To the open base, unless `forced`, only where it keeps the valve's velocity
  /// (landing_leave_speed_m_s); returns whether it left. (The projection's change of the
  /// valve's velocity is not reported as a seat impulse: it is the dropped ringing, no impact.)
  bool leave_landing(Element& el, int base, bool forced);
  /// A landing whose end was refused (leave_landing) tries again this much later [s]: each try
  /// is a projection and an evaluation.
  static constexpr double kLandingRetry_s = 0.1e-3;
  /// The element's valve acceleration [m/s^2] and velocity [m/s] in its base at time_s().
  double valve_point_accel(const Element& el) const;
  double valve_velocity(const Element& el) const;
  /// The new base's coupling accelerations at the element's state: the next step's first kick.
  void start_in_base(Element& el, int base);
  /// The quasi-static state at t into x (the shaft/element alternation); returns the last
  /// iteration's largest shaft change (converged: below 1e-9).
  double static_state(double t, std::vector<double>& x);
  /// Fraction of each shaft correction the alternation takes: 1, or 0.5 where full
  /// corrections settle into a two-cycle (measured at an 8 kHz cut-off with eight elements).
  double static_relaxation_ = 1.0;

  SpeedProfile speed_;
  Options options_;
  std::unique_ptr<Shaft> shaft_;
  std::vector<Element> elements_;
  std::vector<CamProfile> profiles_;
  int n_ = 0;  // modal coordinates in all
  // The elements' contact balances, four to a block (element j in block j / 4, lane j % 4),
  // solved side by side in each evaluation; a lane holds its element's base (load_base).
  std::vector<ContactBalanceLanes> balance_lanes_;
  std::vector<ContactBalanceState> balance_state_;
  std::vector<double> x_, v_, v_pred_;
  std::vector<double> a_;  // coupling accelerations of the last evaluation
  // The shaft coordinates' full accelerations of the last step, for the elements' input
  // acceleration (the dropped modes' inertia moves with the shaft at the cam).
  std::vector<double> shaft_accel_;
  void store_shaft_accelerations(const double* v);
  // w_i^2, c_ii of the shaft's coordinates (at their global index; the elements' are in their
  // bases' flows, Element::base_flows)
  std::vector<double> own_stiffness_, own_damping_;
  // 1 for the shaft's bending support modes (RealtimeModelOptions::shaft_support_factor): no
  // mass scaling in their flows, and not what sets the step.
  std::vector<char> support_;
  // Each coordinate's flow over a step h (ModalFlow, by component for the step's loops) and
  // its half kick h/2 psi, for the two step lengths in use (the step, and its half where a
  // contact event is taken again: advance_to), so neither is recomputed at each switch.
  struct FlowCoefficients {
    double xx, xv, vx, vv, half_kick;
    double inverse_mass;  ///< 1 / mu (RealtimeScheme::MatchedVerlet), else 1
  };
  struct Flows {
    double h = 0.0;
    std::vector<double> xx, xv, vx, vv, half_kick, inverse_mass;
    void set(std::size_t i, const FlowCoefficients& c) {
      xx[i] = c.xx;
      xv[i] = c.xv;
      vx[i] = c.vx;
      vv[i] = c.vv;
      half_kick[i] = c.half_kick;
      inverse_mass[i] = c.inverse_mass;
    }
  };
  Flows flows_[2];
  int last_flows_ = 0;
  /// The flows over h, computed where h is new (each element's for both of its bases, kept
  /// for its base switches).
  const Flows& flows_for(double h);
  /// A coordinate's flow over h for its own stiffness w^2 and damping c, in this scheme (a
  /// support mode's without the matched scheme's mass scaling).
  FlowCoefficients flow_of(double omega2, double damping, double h, bool support = false) const;
  bool stiffness_in_kicks_ = true;  // RealtimeScheme::Verlet and MatchedVerlet
  LubricantParameters lubricant_;
  double oil_temperature_K_ = 0.0;
  double t_ = 0.0, step_ = 0.0;
  double last_step_ = 0.0;  // the last step's length
  long steps_ = 0, evaluations_ = 0;
  bool prescribed_drive_ = true;
  DriveEnd drive_;
  OutputLayout layout_;
  Retained retained_;
  std::string failure_;
  bool quasi_static_ = false;  // while the initial state is solved: no friction memory
  bool linearising_ = false;   // while linearised_frequencies_hz() runs
  double last_output_t_ = NAN;  // model time of the last output()
  // The state at the start of the last step, to take it again in halves (advance_to).
  struct StepStart {
    std::vector<double> x, v, a, shaft_accel;
    Eigen::VectorXd loads;  // Shaft::loads
    std::vector<ElementMotion> elements;
    std::vector<ValveLanding::State> landing;  // of the elements landing then
    long landings = 0;
    double t = 0.0;
    // What tells an opening (valve_opened_since_step_start), kept at every step.
    struct Watched {
      int base = 0;
      bool landing = false;
      double lash_N = 0.0;
    };
    std::vector<Watched> watched;
  };
  std::unique_ptr<StepStart> step_start_;
  double fine_until_t_ = -INFINITY;  // half steps until then (advance_to)
  void save_step_start();
  /// Some element's seat or lash may open within a step of h: its compression or gap reaching
  /// zero within kOpeningLookahead steps at its present rate.
  bool valve_may_open(double h) const;
  static constexpr double kOpeningLookahead = 2.0;
  long unforeseen_openings_ = 0, landings_ = 0;
  void watch_contacts();
  /// Some element's rocker met its valve (the lash taken up) or its valve left the seat since
  /// save_step_start().
  bool valve_opened_since_step_start() const;
  void restore_step_start();
};

}  // namespace valvetrain_hil::model
