// make bench, the two models side by side in one run (this machine is shared and noisy:
// compare ratios): the default engine, all eight elements, 1100 r/min, samples at 20 kHz
// filled as a consumer would read them. Writes the "models" object of bench/results.json
// (models.realtime, models.reference) and the real-time model's cost against the number of
// active elements.
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/runtime/simulation.h"

#include "results_file.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

using namespace valvetrain_hil;

namespace {
struct Measured {
  double wall_s = 0, simulated_s = 0;
  solver::Statistics stats;
};

Measured run(runtime::ModelKind kind, const model::EngineParameters& e, const std::vector<std::string>& active,
             double duration) {
  const auto speed = model::SpeedProfile::constant(1100.0 * M_PI / 30.0, 0.0);
  auto sim = runtime::make_simulation(kind, e, active, speed, solver::Settings());
  model::Sample s;
  const int n = static_cast<int>(std::lround(duration * 20000));
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 1; k <= n; ++k) sim->sample_at(k / 20000.0, s);
  Measured m;
  m.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.simulated_s = duration;
  m.stats = sim->statistics();
  return m;
}

nlohmann::json to_json(const Measured& m) {
  return {{"wall_s", m.wall_s}, {"simulated_s", m.simulated_s}, {"real_time_factor", m.simulated_s / m.wall_s},
          {"steps_per_simulated_s", m.stats.steps / m.simulated_s},
          {"rhs_evaluations_per_simulated_s", m.stats.rhs_evaluations / m.simulated_s}};
}
}  // namespace

int main(int argc, char** argv) {
  const std::string config = argc > 1 ? argv[1] : "config/engine_4cyl_diesel.yaml";
  const std::string results = argc > 2 ? argv[2] : "bench/results.json";
  const auto engine = config::load_engine_file(config).engine;
  const auto& all_elements = engine.active_elements;
  nlohmann::json out;
  const model::RealtimeModel probe(engine, all_elements, model::SpeedProfile::constant(1.0));
  out["scenario"] = {{"config", config}, {"elements", all_elements}, {"cam_rpm", 1100}, {"sample_rate_hz", 20000}};
  std::printf("%-10s %10s %10s %12s %14s\n", "model", "simulated", "RTF", "steps/s", "RHS evals/s");
  const Measured rt = run(runtime::ModelKind::Realtime, engine, all_elements, 1.0);
  const Measured ref = run(runtime::ModelKind::Reference, engine, all_elements, 0.01);
  for (const auto& [name, m] : {std::pair<const char*, const Measured&>{"realtime", rt}, {"reference", ref}}) {
    std::printf("%-10s %9.3gs %10.3g %12.3g %14.3g\n", name, m.simulated_s, m.simulated_s / m.wall_s,
                m.stats.steps / m.simulated_s, m.stats.rhs_evaluations / m.simulated_s);
    out[name] = to_json(m);
  }
  out["realtime"]["cutoff_hz"] = model::RealtimeModelOptions().cutoff_hz;
  out["realtime"]["step_s"] = probe.step_s();
  out["realtime"]["modal_coordinates"] = probe.retained().coordinates;
  out["reference"]["integrator"] = "cvode-bdf";
  out["reference"]["relative_tolerance"] = 1e-6;
  out["realtime_over_reference"] = (rt.simulated_s / rt.wall_s) / (ref.simulated_s / ref.wall_s);
  const double bar = 20.0;
  std::printf("real-time model: RTF %.1f (bar %.0f: %s), %.0fx the reference set-up\n", rt.simulated_s / rt.wall_s,
              bar, rt.simulated_s / rt.wall_s >= bar ? "met" : "NOT met", out["realtime_over_reference"].get<double>());

  // Cost against the number of active elements.
  std::printf("real-time model against active elements:\n");
  nlohmann::json scaling = nlohmann::json::array();
  double first = 0;
  for (const std::size_t n : {std::size_t(1), std::size_t(2), std::size_t(4), all_elements.size()}) {
    const std::vector<std::string> active(all_elements.begin(), all_elements.begin() + static_cast<long>(n));
    const Measured m = run(runtime::ModelKind::Realtime, engine, active, 0.5);
    const double us = m.wall_s / m.stats.steps * 1e6;
    if (n == 1) first = us;
    std::printf("  %2zu element(s): RTF %6.1f, %.2f us per step (with output)\n", n, m.simulated_s / m.wall_s, us);
    scaling.push_back({{"elements", n}, {"real_time_factor", m.simulated_s / m.wall_s}, {"us_per_step", us}});
  }
  if (first > 0 && scaling.size() > 1) {
    const double last = scaling.back()["us_per_step"].get<double>();
    const double exponent = std::log(last / first) / std::log(static_cast<double>(all_elements.size()));
    out["realtime_cost_exponent"] = exponent;
    std::printf("  cost ~ elements^%.2f\n", exponent);
  }
  out["realtime_scaling"] = scaling;

  write_bench_object(results, "models", out);
  return 0;
}
