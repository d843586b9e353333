// make bench, the two models side by side in one run (this machine is shared and noisy:
// compare ratios): the default engine, all eight elements, 1100 r/min, samples at 20 kHz
// filled as the node reads them (every sample; the shaft's node profile and the elements' details at the 1 kHz
// state rate). Writes the "models" object of bench/results.json
// (models.realtime, models.reference) and the real-time model's cost against the number of
// active elements.
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/runtime/simulation.h"

#include "results_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <vector>

using namespace valvetrain_hil;

namespace {
struct Measured {
  double wall_s = 0, simulated_s = 0;
  solver::Statistics stats;
  std::vector<double> normal_forces;  ///< every element's, every sample (for the error)
};

/// Sample k of the 20 kHz grid as the node reads it: the shaft's profile and the elements'
/// details at its 1 kHz state rate (no virtual sensor reading a detail), the rest every sample.
void sample_as_the_node(runtime::Simulation& sim, int k, model::Sample& s) {
  s.want_shaft_nodes = s.want_element_details = k % 20 == 0;
  sim.sample_at(k / 20000.0, s);
}

Measured run(runtime::ModelKind kind, const model::EngineParameters& e, const std::vector<std::string>& active,
             double duration, solver::Settings settings = solver::Settings(),
             const model::RealtimeModelOptions& realtime = {}) {
  const auto speed = model::SpeedProfile::constant(1100.0 * M_PI / 30.0, 0.0);
  auto sim = runtime::make_simulation(kind, e, active, speed, settings, realtime);
  model::Sample s;
  const int n = static_cast<int>(std::lround(duration * 20000));
  Measured m;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 1; k <= n; ++k) {
    sample_as_the_node(*sim, k, s);
    if (k <= 20)  // the first millisecond: what the error is measured over
      for (const auto& el : s.elements) m.normal_forces.push_back(el.normal_force_N);
  }
  m.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.simulated_s = duration;
  m.stats = sim->statistics();
  return m;
}

/// RMS difference of the normal forces over the first millisecond against a tight run,
/// relative to the tight run's largest force.
double force_error(const Measured& m, const Measured& tight) {
  double d2 = 0, peak = 0;
  const std::size_t n = std::min(m.normal_forces.size(), tight.normal_forces.size());
  for (std::size_t i = 0; i < n; ++i) {
    d2 += std::pow(m.normal_forces[i] - tight.normal_forces[i], 2);
    peak = std::max(peak, std::abs(tight.normal_forces[i]));
  }
  return n ? std::sqrt(d2 / static_cast<double>(n)) / peak : 0.0;
}

nlohmann::json to_json(const Measured& m) {
  return {{"wall_s", m.wall_s}, {"simulated_s", m.simulated_s}, {"real_time_factor", m.simulated_s / m.wall_s},
          {"steps_per_simulated_s", m.stats.steps / m.simulated_s},
          {"rhs_evaluations_per_simulated_s", m.stats.rhs_evaluations / m.simulated_s}};
}
}  // namespace

/// The samples callgrind counts (make bench: --toggle-collect on this function's name): the
/// same scenario and the same fill as run()'s, without the set-up.
[[gnu::noinline]] void callgrind_sample_loop(runtime::Simulation& sim, int samples) {
  model::Sample s;
  for (int k = 1; k <= samples; ++k) sample_as_the_node(sim, k, s);
}

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--callgrind-loop") {  // make bench runs this under callgrind
    const auto engine = config::load_engine_file(argc > 2 ? argv[2] : "config/engine_4cyl_diesel.yaml").engine;
    model::RealtimeModelOptions options;  // argv[4]: the landing base's cut-off (default none)
    if (argc > 4) options.landing_cutoff_hz = std::atof(argv[4]);
    auto sim = runtime::make_simulation(runtime::ModelKind::Realtime, engine, engine.active_elements,
                                        model::SpeedProfile::constant(1100.0 * M_PI / 30.0, 0.0), solver::Settings(),
                                        options);
    callgrind_sample_loop(*sim, argc > 3 ? std::atoi(argv[3]) : 1000);
    return 0;
  }
  const std::string config = argc > 1 ? argv[1] : "config/engine_4cyl_diesel.yaml";
  const std::string results = argc > 2 ? argv[2] : "bench/results.json";
  const auto engine = config::load_engine_file(config).engine;
  const auto& all_elements = engine.active_elements;
  nlohmann::json out;
  const model::RealtimeModel probe(engine, all_elements, model::SpeedProfile::constant(1.0));
  out["scenario"] = {{"config", config}, {"elements", all_elements}, {"cam_rpm", 1100}, {"sample_rate_hz", 20000},
                     {"shaft_node_profile_hz", 1000}};
  std::printf("%-10s %10s %10s %12s %14s\n", "model", "simulated", "RTF", "steps/s", "RHS evals/s");
  std::fflush(stdout);
  // The real-time model five times over: on this shared machine one run's RTF has swung between
  // 6.7 and 12.4 for the same binary minutes apart (measured); the median is what is reported
  // and held against the bar, every run beside it.
  std::vector<Measured> rt_runs;
  for (int r = 0; r < 5; ++r) rt_runs.push_back(run(runtime::ModelKind::Realtime, engine, all_elements, 1.0));
  std::sort(rt_runs.begin(), rt_runs.end(), [](const Measured& a, const Measured& b) { return a.wall_s > b.wall_s; });
  const Measured& rt = rt_runs[rt_runs.size() / 2];
  const Measured ref = run(runtime::ModelKind::Reference, engine, all_elements, 0.01);
  // The set-up a first user would write: dense matrix, difference-quotient Jacobian, same
  // tolerance (a millisecond: it runs at about 1/25000 of real time).
  solver::Settings naive_settings;
  naive_settings.method = solver::Method::CvodeBdfDenseDq;
  const Measured naive = run(runtime::ModelKind::Reference, engine, all_elements, 0.001, naive_settings);
  solver::Settings tight_settings;
  tight_settings.relative_tolerance = 1e-9;
  const Measured tight = run(runtime::ModelKind::Reference, engine, all_elements, 0.001, tight_settings);
  for (const auto& [name, m] : {std::pair<const char*, const Measured&>{"realtime", rt}, {"reference", ref},
                                {"naive", naive}}) {
    std::printf("%-10s %9.3gs %10.3g %12.3g %14.3g   error %.2e\n", name, m.simulated_s, m.simulated_s / m.wall_s,
                m.stats.steps / m.simulated_s, m.stats.rhs_evaluations / m.simulated_s, force_error(m, tight));
    out[name] = to_json(m);
    out[name]["error_vs_tight_reference"] = force_error(m, tight);
  }
  out["error_definition"] = "RMS of every element's normal force over the first 1 ms against the reference model "
                            "at rtol 1e-9, relative to its largest force";
  out["naive"]["integrator"] = "cvode-bdf-dense-dq";
  out["naive"]["relative_tolerance"] = 1e-6;
  out["reference_over_naive"] = (ref.simulated_s / ref.wall_s) / (naive.simulated_s / naive.wall_s);
  std::printf("reference set-up: %.0fx the naive one at the same tolerance\n", out["reference_over_naive"].get<double>());
  out["realtime"]["cutoff_hz"] = model::RealtimeModelOptions().cutoff_hz;
  out["realtime"]["simd_variant"] = model::RealtimeModel::simd_variant();
  out["realtime"]["step_s"] = probe.step_s();
  out["realtime"]["modal_coordinates"] = probe.retained().coordinates;
  out["reference"]["integrator"] = "cvode-bdf";
  out["reference"]["relative_tolerance"] = 1e-6;
  out["realtime_over_reference"] = (rt.simulated_s / rt.wall_s) / (ref.simulated_s / ref.wall_s);
  nlohmann::json runs = nlohmann::json::array();
  for (const Measured& m : rt_runs) runs.push_back(m.simulated_s / m.wall_s);
  out["realtime"]["real_time_factor_runs"] = runs;  // slowest first; real_time_factor is the median
  out["realtime"]["real_time_factor_best"] = runs.back();  // the least disturbed run: what the code can do here
  const double bar = 20.0;
  std::printf("real-time model: RTF %.1f, the median of %zu runs (%.1f to %.1f; bar %.0f: %s), %.0fx the reference set-up\n",
              rt.simulated_s / rt.wall_s, rt_runs.size(), runs.front().get<double>(), runs.back().get<double>(), bar,
              rt.simulated_s / rt.wall_s >= bar ? "met" : "NOT met", out["realtime_over_reference"].get<double>());
  std::printf("  (its vector code: the %s variant on this CPU)\n", model::RealtimeModel::simd_variant());
  // The opt-in landing base (RealtimeModelOptions::landing_cutoff_hz: the whole chain), three
  // runs, the median: what it costs beside the default.
  {
    model::RealtimeModelOptions landing;
    landing.landing_cutoff_hz = 20000.0;
    std::vector<double> rtf;
    for (int r = 0; r < 3; ++r) {
      const Measured m = run(runtime::ModelKind::Realtime, engine, all_elements, 1.0, solver::Settings(), landing);
      rtf.push_back(m.simulated_s / m.wall_s);
    }
    std::sort(rtf.begin(), rtf.end());
    out["realtime_landing"] = {{"landing_cutoff_hz", landing.landing_cutoff_hz}, {"real_time_factor", rtf[1]},
                               {"real_time_factor_runs", rtf}};
    std::printf("  with the landing base (--landing-cutoff-hz 20000, opt-in): RTF %.1f (median of 3: %.1f-%.1f)\n",
                rtf[1], rtf.front(), rtf.back());
  }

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
  // Sixteen: the single-camshaft V8 beside the default engine (scripts/make_v8_config.py).
  const std::string v8 = (std::filesystem::path(config).parent_path() / "engine_v8_pushrod.yaml").string();
  if (std::filesystem::exists(v8)) {
    const auto e16 = config::load_engine_file(v8).engine;
    const Measured m = run(runtime::ModelKind::Realtime, e16, e16.active_elements, 0.5);
    const double us = m.wall_s / m.stats.steps * 1e6;
    std::printf("  %2zu element(s): RTF %6.1f, %.2f us per step (with output; %s)\n", e16.active_elements.size(),
                m.simulated_s / m.wall_s, us, v8.c_str());
    scaling.push_back({{"elements", e16.active_elements.size()}, {"real_time_factor", m.simulated_s / m.wall_s},
                       {"us_per_step", us}, {"config", v8}});
  }
  if (first > 0 && scaling.size() > 1) {
    // Least-squares slope of log(cost) against log(elements) over every point.
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& p : scaling) {
      const double x = std::log(p["elements"].get<double>()), y = std::log(p["us_per_step"].get<double>());
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
    const double n = static_cast<double>(scaling.size());
    const double exponent = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    out["realtime_cost_exponent"] = exponent;
    std::printf("  cost ~ elements^%.2f (least squares over %zu points)\n", exponent, scaling.size());
  }
  out["realtime_scaling"] = scaling;

  write_bench_object(results, "models", out);
  return 0;
}
