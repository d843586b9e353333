// The kinematic engine model: rigid camshaft at constant speed, each active element a rigid
// train (rigid_valve_train.h), the cam-tappet film by Dowson-Higginson on the rigid-train
// load. It is what runs before the dynamic reference model exists and stays as the
// quasi-static check of it. Friction is not modelled here (friction_force_N is NaN and the
// cam torque is F_n e); shaft deflections are zero because the shaft is rigid.
#pragma once

#include "valvetrain_hil/model/cam_profile.h"
#include "valvetrain_hil/model/engine_parameters.h"
#include "valvetrain_hil/model/simulation_output.h"

#include <vector>

namespace valvetrain_hil::model {

class KinematicEngine {
 public:

  /// @param active names of the elements to drive (display names, must exist in `engine`)
  /// @throws std::invalid_argument for an unknown element name
  KinematicEngine(const EngineParameters& engine, const std::vector<std::string>& active);

  const OutputLayout& layout() const { return layout_; }

  /// Fills `out` (its vectors are resized once, then reused) at model time t for a shaft
  /// turning at omega from angle theta0 at t = 0.
  void sample(double t, double theta0, double omega, Sample& out) const;

 private:
  struct Element {
    CamParameters cam;
    ValveTrainParameters train;
    const CamProfile* profile;
  };
  std::vector<CamProfile> profiles_;
  std::vector<Element> elements_;
  OutputLayout layout_;
  double reduced_modulus_Pa_ = 0.0;
  double viscosity_Pa_s_ = 0.0;
  double pressure_viscosity_1_Pa_ = 0.0;
};

}  // namespace valvetrain_hil::model
