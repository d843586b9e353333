// A model run sample by sample, whichever model it is: what the CLI, the node and the CAN
// entry point drive. The reference model is integrated by the solver layer; the kinematic
// model is evaluated in closed form; the real-time model steps itself at its fixed step.
#pragma once

#include "valvetrain_hil/model/engine_parameters.h"
#include "valvetrain_hil/model/realtime_model.h"
#include "valvetrain_hil/model/simulation_output.h"
#include "valvetrain_hil/model/speed_profile.h"
#include "valvetrain_hil/solver/integrator.h"

#include <memory>
#include <string>
#include <vector>

namespace valvetrain_hil::runtime {

enum class ModelKind { Kinematic, Reference, Realtime };

/// "kinematic", "reference", "realtime"; throws std::invalid_argument naming the choices.
ModelKind model_from_name(const std::string& name);

class Simulation {
 public:
  virtual ~Simulation() = default;
  virtual const model::OutputLayout& layout() const = 0;
  /// Advances to model time t (>= the previous call's) and fills the sample there.
  /// @throws solver::SolverError on integration failure
  virtual void sample_at(double t, model::Sample& out) = 0;
  /// Solver statistics (zeros for closed-form models).
  virtual solver::Statistics statistics() const { return {}; }
  virtual std::string integrator_name() const { return "none"; }
  /// Live speed (the node): from model time t, ramp toward target at ramp_rad_s2. False if the
  /// model cannot take a live speed (the reference model integrates a fixed profile).
  virtual bool command_speed(double /*t*/, double /*target_rad_s*/, double /*ramp_rad_s2*/) { return false; }
  /// Back to the quasi-static start at the present model time (allocates: not on the RT
  /// thread while it runs). False if the model cannot.
  virtual bool reset() { return false; }
  /// Live oil temperature [K] (allocation-free). False if the model cannot take it.
  virtual bool set_oil_temperature(double /*temperature_K*/) { return false; }
  /// Take over at model time t with the input at `drive` (a reloaded model replacing a running
  /// one; allocates). False if the model cannot.
  virtual bool restart(double /*t*/, const model::DriveState& /*drive*/) { return false; }
  virtual double relative_tolerance() const { return 0.0; }
  /// Valve deactivation of an element (RealtimeModel::set_engaged; allocation-free). False if
  /// the model cannot.
  virtual bool set_element_engaged(std::size_t /*element*/, bool /*engaged*/) { return false; }
  virtual bool can_deactivate() const { return false; }
};

std::unique_ptr<Simulation> make_simulation(ModelKind kind, const model::EngineParameters& engine,
                                            const std::vector<std::string>& active,
                                            const model::SpeedProfile& speed,
                                            const solver::Settings& settings,
                                            const model::RealtimeModelOptions& realtime = {});

}  // namespace valvetrain_hil::runtime
