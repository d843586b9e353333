#include "valvetrain_hil/runtime/simulation.h"

#include "valvetrain_hil/model/kinematic_engine.h"
#include "valvetrain_hil/model/reference_model.h"

#include <stdexcept>

namespace valvetrain_hil::runtime {

ModelKind model_from_name(const std::string& n) {
  if (n == "kinematic") return ModelKind::Kinematic;
  if (n == "reference") return ModelKind::Reference;
  if (n == "realtime") return ModelKind::Realtime;
  throw std::invalid_argument("model '" + n + "' is not one of: reference, realtime, kinematic");
}

namespace {

class KinematicSimulation : public Simulation {
 public:
  KinematicSimulation(const model::EngineParameters& e, const std::vector<std::string>& active,
                      const model::SpeedProfile& speed)
      : engine_(e, active), speed_(speed) {
    if (speed.breakpoints().size() > 1)
      throw std::invalid_argument("the kinematic model runs at constant speed only");
  }
  const model::OutputLayout& layout() const override { return engine_.layout(); }
  void sample_at(double t, model::Sample& out) override {
    const auto d = speed_.at(t);
    engine_.sample(t, speed_.at(0.0).angle_rad, d.speed_rad_s, out);
  }

 private:
  model::KinematicEngine engine_;
  model::SpeedProfile speed_;
};

class ReferenceSimulation : public Simulation {
 public:
  ReferenceSimulation(const model::EngineParameters& e, const std::vector<std::string>& active,
                      const model::SpeedProfile& speed, const solver::Settings& s)
      : model_(e, active, speed),
        y_(model_.initial_state(0.0)),
        ydot_(y_.size()),
        integrator_(model_, 0.0, y_, s),
        settings_(s) {
    for (const double b : speed.breakpoints())
      if (b > 0.0) breakpoints_.push_back(b);
  }
  const model::OutputLayout& layout() const override { return model_.layout(); }
  void sample_at(double t, model::Sample& out) override {
    if (t <= 0.0) {
      model_.rhs(0.0, y_.data(), ydot_.data());
    } else {
      // Stop at speed-profile breakpoints so the solver never steps across a kink.
      while (next_break_ < breakpoints_.size() && breakpoints_[next_break_] <= t) {
        integrator_.set_stop_time(breakpoints_[next_break_]);
        integrator_.advance(breakpoints_[next_break_], y_.data(), ydot_.data());
        ++next_break_;
      }
      if (next_break_ < breakpoints_.size()) integrator_.set_stop_time(breakpoints_[next_break_]);
      integrator_.advance(t, y_.data(), ydot_.data());
    }
    model_.output(t, y_.data(), ydot_.data(), out);
  }
  solver::Statistics statistics() const override { return integrator_.statistics(); }
  std::string integrator_name() const override { return solver::method_name(settings_.method); }
  double relative_tolerance() const override { return settings_.relative_tolerance; }

 private:
  model::ReferenceModel model_;
  std::vector<double> y_, ydot_;
  solver::Integrator integrator_;
  solver::Settings settings_;
  std::vector<double> breakpoints_;
  std::size_t next_break_ = 0;
};

class RealtimeSimulation : public Simulation {
 public:
  RealtimeSimulation(const model::EngineParameters& e, const std::vector<std::string>& active,
                     const model::SpeedProfile& speed, const model::RealtimeModelOptions& o)
      : model_(e, active, speed, o) {}
  const model::OutputLayout& layout() const override { return model_.layout(); }
  void sample_at(double t, model::Sample& out) override {
    if (!model_.advance_to(t)) throw solver::SolverError(model_.failure_reason(), model_.time_s(), -1);
    model_.output(out);
  }
  solver::Statistics statistics() const override {
    solver::Statistics s;
    s.steps = model_.steps_taken();
    s.rhs_evaluations = model_.evaluations();
    s.last_step_s = model_.step_s();
    return s;
  }
  std::string integrator_name() const override { return model::to_string(model_.options().scheme); }
  bool command_speed(double t, double target, double ramp) override {
    model_.command_speed(t, target, ramp);
    return true;
  }
  bool reset() override {
    model_.reset(model_.time_s());
    return true;
  }
  bool set_oil_temperature(double temperature_K) override {
    model_.set_oil_temperature(temperature_K);
    return true;
  }
  bool restart(double t, const model::DriveState& drive) override {
    model_.restart(t, drive);
    return true;
  }
  bool set_element_engaged(std::size_t element, bool engaged) override {
    model_.set_engaged(element, engaged);
    return true;
  }
  bool can_deactivate() const override { return true; }

 private:
  model::RealtimeModel model_;
};

}  // namespace

std::unique_ptr<Simulation> make_simulation(ModelKind kind, const model::EngineParameters& e,
                                            const std::vector<std::string>& active,
                                            const model::SpeedProfile& speed,
                                            const solver::Settings& s,
                                            const model::RealtimeModelOptions& realtime) {
  if (kind == ModelKind::Kinematic) return std::make_unique<KinematicSimulation>(e, active, speed);
  if (kind == ModelKind::Realtime) return std::make_unique<RealtimeSimulation>(e, active, speed, realtime);
  return std::make_unique<ReferenceSimulation>(e, active, speed, s);
}

}  // namespace valvetrain_hil::runtime
