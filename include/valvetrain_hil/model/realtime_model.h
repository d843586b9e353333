// The real-time model: derived from the same engine description as the reference model by
// modal reduction below a cut-off frequency, stepped at a fixed step with a fixed, bounded
// amount of work and no allocation per step.
//
//  - camshaft: in each bending plane and in torsion, the FE shaft's modes below the cut-off
//    (modal_reduction.h) with the cam nodes as attachments; the dropped modes' static
//    flexibility at a cam is put in series with that cam's contact (so the static deflection
//    under a cam force stays exact), and between cams it acts with the previous step's forces;
//  - each valve train: reduced_element.h (its modes below the cut-off, residual flexibility
//    along the three contacts that can open, an algebraic contact balance);
//  - the EHL film and friction (cam_tappet_contact.h's lubricated part) once per step, the
//    film advanced by its exact relaxation toward the Dowson-Higginson value, limited by the
//    squeeze film, so its 10 us time constant sets no step limit.
// The scheme is velocity Verlet (one evaluation per step) with the velocity-dependent forces
// taken at a predicted velocity; the step is 1 / (steps_per_period x the highest retained
// frequency), which keeps w h <= 2 pi / steps_per_period, far inside Verlet's stability
// limit w h < 2 (a margin of 3.2 at the default 10 steps per period), and h c <= 1/2 for the
// largest modal damping c (explicit damping needs h c < 2).
#pragma once

#include "valvetrain_hil/model/cam_profile.h"
#include "valvetrain_hil/model/cam_tappet_contact.h"
#include "valvetrain_hil/model/engine_parameters.h"
#include "valvetrain_hil/model/reduced_element.h"
#include "valvetrain_hil/model/simulation_output.h"
#include "valvetrain_hil/model/speed_profile.h"

#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

namespace valvetrain_hil::model {

struct RealtimeModelOptions {
  double cutoff_hz = 4000.0;       ///< modes below it are kept, everywhere
  double steps_per_period = 10.0;  ///< of the highest retained frequency
  /// Fixed step [s]; 0: from steps_per_period.
  double step_s = 0.0;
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
  /// One Verlet step of length h (normally step_s()). Returns false, with failure_reason(),
  /// if the state stopped being finite.
  bool step(double h);
  /// Whole steps to model time t, of equal length no longer than step_s().
  bool advance_to(double t);
  double time_s() const { return t_; }
  double step_s() const { return step_; }

  /// Outputs at time_s().
  void output(Sample& out) const;
  const OutputLayout& layout() const { return layout_; }
  std::string failure_reason() const { return failure_; }
  const SpeedProfile& speed() const { return speed_; }
  long steps_taken() const { return steps_; }
  long evaluations() const { return evaluations_; }

  /// What the reduction kept.
  struct Retained {
    std::vector<double> element_hz;       ///< first element's modes (each element alike)
    std::vector<double> bending_y_hz, bending_z_hz, torsion_hz;  ///< the bare shaft's
    double highest_hz = 0.0;
    int coordinates = 0;  ///< modal coordinates in all
    double max_modal_damping_1_s = 0.0;  ///< largest diagonal of the modal damping
  };
  const Retained& retained() const { return retained_; }
  /// Natural frequencies [Hz] of the whole reduced model linearised as the reference's modal
  /// analysis is (every active element at rest with its valve open, lash taken up; input at
  /// rest), ascending: what the fidelity check compares with the reference's modes.
  /// (Evaluates the model on the side; the run's state is restored.)
  std::vector<double> linearised_frequencies_hz();

 private:
  struct Element;
  struct Shaft;
  void evaluate(double t, const double* x, const double* v, double* a);
  void update_films(double h);
  double static_state(double t, std::vector<double>& x);

  SpeedProfile speed_;
  Options options_;
  std::unique_ptr<Shaft> shaft_;
  std::vector<Element> elements_;
  std::vector<CamProfile> profiles_;
  int n_ = 0;  // modal coordinates in all
  std::vector<double> x_, v_, a_, v_half_, v_pred_;
  double t_ = 0.0, step_ = 0.0;
  long steps_ = 0, evaluations_ = 0;
  bool prescribed_drive_ = true;
  DriveEnd drive_;
  OutputLayout layout_;
  Retained retained_;
  std::string failure_;
  bool quasi_static_ = false;  // while the initial state is solved: no friction memory
  bool linearising_ = false;   // while linearised_frequencies_hz() runs
};

}  // namespace valvetrain_hil::model
