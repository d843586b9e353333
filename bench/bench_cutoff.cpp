// make bench, the real-time model against its cut-off frequency: cost (eight elements,
// 1100 r/min, real-time factor) and error (In.2 alone at 700 r/min, RMS of the normal force
// over the settled second revolution against the reference model, relative to the
// reference's peak), for the work-precision plot (scripts/plot_work_precision.py). Writes the
// "cutoff" object of bench/results.json.
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/runtime/simulation.h"

#include "results_file.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace valvetrain_hil;

namespace {
std::vector<double> forces(runtime::Simulation& sim, double period, double rate) {
  model::Sample s;
  std::vector<double> out;
  const int n = static_cast<int>(std::lround(2 * period * rate));
  for (int k = 1; k <= n; ++k) {
    sim.sample_at(k / rate, s);
    if (k > n / 2) out.push_back(s.elements[0].normal_force_N);
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string config = argc > 1 ? argv[1] : "config/engine_4cyl_diesel.yaml";
  const std::string results = argc > 2 ? argv[2] : "bench/results.json";
  const auto engine = config::load_engine_file(config).engine;
  const double w700 = 700 * M_PI / 30, period = 2 * M_PI / w700, rate = 20000;
  auto ref = runtime::make_simulation(runtime::ModelKind::Reference, engine, {"In.2"},
                                      model::SpeedProfile::constant(w700), solver::Settings());
  const std::vector<double> f_ref = forces(*ref, period, rate);
  double peak = 0;
  for (double f : f_ref) peak = std::max(peak, std::abs(f));
  std::printf("%10s %8s %12s %12s %14s\n", "cutoff_Hz", "coords", "step_us", "RTF(8 el.)", "force_rms_err");
  nlohmann::json rows = nlohmann::json::array();
  for (const double fc : {1500.0, 2000.0, 2500.0, 3000.0, 4000.0, 6000.0, 8000.0}) {
    model::RealtimeModelOptions o;
    o.cutoff_hz = fc;
    try {
    auto one = runtime::make_simulation(runtime::ModelKind::Realtime, engine, {"In.2"},
                                        model::SpeedProfile::constant(w700), solver::Settings(), o);
    const std::vector<double> f = forces(*one, period, rate);
    double d2 = 0;
    for (std::size_t i = 0; i < std::min(f.size(), f_ref.size()); ++i) d2 += std::pow(f[i] - f_ref[i], 2);
    const double err = std::sqrt(d2 / static_cast<double>(f_ref.size())) / peak;
    const model::RealtimeModel probe(engine, engine.active_elements, model::SpeedProfile::constant(1.0), o);
    auto all = runtime::make_simulation(runtime::ModelKind::Realtime, engine, engine.active_elements,
                                        model::SpeedProfile::constant(1100 * M_PI / 30), solver::Settings(), o);
    model::Sample s;
    const auto t0 = std::chrono::steady_clock::now();
    const double duration = 0.25;
    for (int k = 1; k <= static_cast<int>(duration * rate); ++k) {
      s.want_shaft_nodes = s.want_element_details = k % 20 == 0;  // as bench_models: as the node reads them
      all->sample_at(k / rate, s);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%10.0f %8d %12.2f %12.2f %14.4f\n", fc, probe.retained().coordinates, probe.step_s() * 1e6,
                duration / wall, err);
    rows.push_back({{"cutoff_hz", fc}, {"modal_coordinates", probe.retained().coordinates},
                    {"step_s", probe.step_s()}, {"real_time_factor_8_elements", duration / wall},
                    {"force_rms_error_in2_700rpm", err}});
    } catch (const std::runtime_error& e) {  // unstable (SolverError) or no quasi-static start
      // An unstable model has no speed or error worth the name: say so (README, "Two models").
      std::printf("%10.0f unstable: %s\n", fc, e.what());
      rows.push_back({{"cutoff_hz", fc}, {"unstable", e.what()}});
    }
  }
  nlohmann::json out;
  out["rows"] = rows;
  out["error_definition"] = "In.2 alone, 700 r/min: RMS of the normal force over the second revolution against the "
                            "reference model (rtol 1e-6), relative to its peak";
  write_bench_object(results, "cutoff", out);
}
