#include "arguments.h"
#include "engine_arguments.h"
#include "reduction_arguments.h"
#include "commands.h"
#include "valvetrain_hil/analysis/run_summary.h"
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/config/sensor_loader.h"
#include "valvetrain_hil/config/speed_profile_file.h"
#include "valvetrain_hil/runtime/simulation.h"
#include "valvetrain_hil/output/csv_sink.h"
#include "valvetrain_hil/ros/bag_sink.h"

#include "can_arguments.h"
#include "candump_sink.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>

namespace valvetrain_hil::cli {

namespace {
// SIGINT or SIGTERM: the run stops at the next sample and every output is finished (a complete,
// indexed bag of what was simulated); a second signal acts as if none were caught.
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int signal) {
  g_interrupted = signal;
  std::signal(signal, SIG_DFL);
}
const char* signal_name(int s) { return s == SIGINT ? "SIGINT" : s == SIGTERM ? "SIGTERM" : "a signal"; }

const char* kHelp =
    "usage: valvetrain simulate CONFIG --cam-rpm RPM --duration S --out FILE [--out FILE ...]\n"
    "  --cam-rpm RPM          camshaft speed at the input end [r/min] (crank = 2 x cam)\n"
    "  --speed-profile F.csv  instead of --cam-rpm: columns time_s, cam_speed_rad_s\n"
    "                         (piecewise linear, held outside the table)\n"
    "  --duration S           simulated time [s]\n"
    "  --out FILE             FILE.bag (topics of the simulator node), FILE.csv (one row\n"
    "                         per sample) or FILE.candump (the bench bus frames of\n"
    "                         config/valvetrain_hil.dbc, candump -l format); repeat\n"
    "  --sample-rate HZ       internal sample grid (default 20000). The reference's valve\n"
    "                         rings at 10-18 kHz after each seat impact: its acceleration's\n"
    "                         point samples alias that below 10 kHz; take 200000 and low-pass\n"
    "                         it (README, \"Two models\")\n"
    "  --state-rate HZ        bag state topics and accelerometer batch rate (default 1000;\n"
    "                         must divide the sample rate)\n"
    "  --active In.2,Ex.2     elements to drive (default: the config's active_elements)\n"
    "  --start-angle-rad A    cam angle at t = 0 (default 0: cylinder 1 firing TDC)\n"
    "  --model NAME           reference (default: the full model, CVODE), realtime (modal\n"
    "                         reduction below --cutoff-hz, fixed step) or kinematic (rigid\n"
    "                         shaft and trains, closed form)\n"
    "  --integrator NAME      reference: cvode-bdf (default), cvode-adams, erk-fixed;\n"
    "                         realtime: matched-verlet (default), verlet or trigonometric\n"
    "                         (fixed steps; README, \"Two models\")\n"
    "  --rtol X               relative tolerance (default 1e-6)\n"
    "  --fixed-step S         step of erk-fixed, or of realtime [s] (default 1e-6; realtime:\n"
    "                         1 / (5 x the highest retained frequency), halved for 0.3 ms\n"
    "                         after each valve opening)\n"
    "  --cutoff-hz F          realtime: keep the modes below F (default 4000)\n"
    "  --opening-window S     realtime: half steps for S seconds after each valve opening\n"
    "                         (default 3e-4; 0: whole steps throughout)\n"
    "  --shaft-support X      realtime: the shaft's bending modes up to X times the cut-off\n"
    "                         kept as support modes (default 1.25; 1: none)\n"
    "  --landing-cutoff-hz F  realtime: each valve's landing on its seat on a base with its\n"
    "                         modes below F (20000: the whole chain), that element sub-stepped\n"
    "                         (default 0: off, the landing an impact; README, \"Two models\")\n"
    "  --seat-impacts KIND    realtime without a landing base: bounce (default: the valve\n"
    "                         bounces off its seat with the reference valve's restitution) or\n"
    "                         plastic\n"
    "  --tappet-flight-steps N  realtime: a tappet flying off its cam with the valve seated for\n"
    "                         N steps or more flies on the tappet-free base (default 4; 0: never)\n"
    "  --can-profile NAME     FILE.candump: fd (default) or classic frames and rates (bus-load --help)\n"
    "  --namespace NS         topic namespace in the bag (default /valvetrain)\n"
    "  --sensors FILE.yaml    virtual sensors (config/virtual_sensors.yaml) into the bag:\n"
    "                         sensors/<name> and the raw model value on sensors/<name>/raw\n"
    "  --stamp-origin S       header stamp of t = 0 [s since the epoch] (default: now)\n"
    "  --quiet                no progress, no summary\n";

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void print_peak(const char* what, const analysis::Peak& p, double scale, const char* unit) {
  if (!p.seen) {
    std::printf("  %-26s n/a\n", what);
    return;
  }
  std::printf("  %-26s %10.4g %-6s", what, p.value * scale, unit);
  if (!p.element.empty()) std::printf(" at %s,", p.element.c_str());
  std::printf(" t = %.5f s, cam angle %.2f deg\n", p.time_s, p.cam_angle_rad * 180.0 / M_PI);
}

}  // namespace

int run_simulate(const std::vector<std::string>& argv) {
  g_interrupted = 0;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const Arguments args(argv,
                       {"--cam-rpm", "--duration", "--out", "--sample-rate", "--state-rate",
                        "--active", "--start-angle-rad", "--model", "--namespace",
                        "--stamp-origin", "--speed-profile", "--integrator", "--rtol",
                        "--fixed-step", "--cutoff-hz", "--opening-window", "--shaft-support", "--seat-impacts", "--landing-cutoff-hz",
                        "--tappet-flight-steps", "--can-profile",
                        "--sensors"},
                       {"--quiet", "--help"});
  if (args.flag("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError(std::string("expected one CONFIG\n") + kHelp);
  const auto rpm = args.number("--cam-rpm", 0.0);
  if (!rpm && !args.has("--speed-profile"))
    throw UsageError("--cam-rpm or --speed-profile is required");
  if (rpm && args.has("--speed-profile"))
    throw UsageError("give either --cam-rpm or --speed-profile, not both");
  const auto duration = args.number("--duration", 0.0);
  if (!duration) throw UsageError("--duration is required");
  const double sample_rate = args.number("--sample-rate", 0.0).value_or(20000.0);
  const double state_rate = args.number("--state-rate", 0.0).value_or(1000.0);
  const double ratio = sample_rate / state_rate;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0)
    throw UsageError("--state-rate " + std::to_string(static_cast<long long>(state_rate)) +
                     " Hz must divide --sample-rate " +
                     std::to_string(static_cast<long long>(sample_rate)) + " Hz");
  runtime::ModelKind kind;
  solver::Settings settings;
  model::RealtimeModelOptions realtime;
  try {
    kind = runtime::model_from_name(args.value("--model").value_or("reference"));
    if (kind == runtime::ModelKind::Realtime) {
      const std::string integrator = args.value("--integrator").value_or(model::to_string(realtime.scheme));
      bool known = false;
      for (const auto scheme : {model::RealtimeScheme::MatchedVerlet, model::RealtimeScheme::Verlet,
                                model::RealtimeScheme::Trigonometric})
        if (integrator == model::to_string(scheme)) {
          realtime.scheme = scheme;
          known = true;
        }
      if (!known)
        throw std::invalid_argument("--integrator '" + integrator +
                                    "': the realtime model steps with matched-verlet, verlet or trigonometric "
                                    "(fixed-step schemes)");
      if (args.has("--rtol")) throw std::invalid_argument("--rtol: the realtime model has no tolerance (fixed step)");
    } else {
      for (const char* option :
           {"--cutoff-hz", "--opening-window", "--shaft-support", "--seat-impacts", "--tappet-flight-steps",
            "--landing-cutoff-hz"})
        if (args.has(option)) throw std::invalid_argument(std::string(option) + ": only with --model realtime");
      settings.method = solver::method_from_name(args.value("--integrator").value_or("cvode-bdf"));
    }
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  settings.relative_tolerance = args.number("--rtol", 0.0).value_or(1e-6);
  settings.fixed_step_s = args.number("--fixed-step", 0.0).value_or(1e-6);
  apply_reduction_arguments(args, realtime);
  if (const auto window = args.number("--opening-window", -HUGE_VAL)) {
    if (*window < 0.0) throw UsageError("--opening-window " + *args.value("--opening-window") + ": expected 0 or more seconds");
    realtime.opening_window_s = *window;
  }
  if (const auto steps = args.number("--tappet-flight-steps", -HUGE_VAL)) {
    if (*steps < 0.0)
      throw UsageError("--tappet-flight-steps " + *args.value("--tappet-flight-steps") + ": expected 0 or more steps");
    realtime.tappet_flight_steps = *steps;
  }
  if (const auto landing = args.number("--landing-cutoff-hz", -HUGE_VAL)) {
    if (*landing < 0.0)
      throw UsageError("--landing-cutoff-hz " + *args.value("--landing-cutoff-hz") + ": expected 0 (none) or a frequency in Hz");
    realtime.landing_cutoff_hz = *landing;
  }
  if (const auto impacts = args.value("--seat-impacts")) {
    if (*impacts != "bounce" && *impacts != "plastic")
      throw UsageError("--seat-impacts '" + *impacts + "': expected bounce or plastic");
    realtime.seat_bounces = *impacts == "bounce";
  }
  if (kind == runtime::ModelKind::Realtime && args.has("--fixed-step")) realtime.step_s = settings.fixed_step_s;
  const auto outs = args.values("--out");
  if (outs.empty()) throw UsageError("--out FILE.bag or FILE.csv is required");
  for (const auto& o : outs)
    if (!ends_with(o, ".bag") && !ends_with(o, ".csv") && !ends_with(o, ".candump"))
      throw UsageError("--out '" + o + "': expected a name ending in .bag, .csv or .candump");

  const std::string path = args.positional()[0];
  const auto maybe_loaded = load_engine_reporting(path);
  if (!maybe_loaded) return 2;
  const config::LoadedEngine& loaded = *maybe_loaded;
  const std::vector<std::string> active = active_elements(args, loaded);
  std::vector<sensors::VirtualSensorParameters> sensor_channels;
  if (const auto file = args.value("--sensors")) {
    try {
      sensor_channels = config::load_sensors_file(*file, active, sample_rate);
    } catch (const config::ConfigError& e) {
      for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.format().c_str());
      return 2;
    }
    if (std::none_of(outs.begin(), outs.end(), [](const std::string& o) { return ends_with(o, ".bag"); }))
      throw UsageError("--sensors: the virtual sensors are written into a bag (--out FILE.bag)");
  }

  const double theta0 = args.number("--start-angle-rad", -INFINITY).value_or(0.0);
  std::optional<model::SpeedProfile> speed;
  if (rpm) {
    speed = model::SpeedProfile::constant(*rpm * M_PI / 30.0, theta0);
  } else {
    try {
      speed = config::load_speed_profile(*args.value("--speed-profile"), theta0);
    } catch (const config::ConfigError& e) {
      for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.format().c_str());
      return 2;
    }
  }
  const double omega = speed->at(0.0).speed_rad_s;
  std::unique_ptr<runtime::Simulation> sim;
  try {
    sim = runtime::make_simulation(kind, loaded.engine, active, *speed, settings, realtime);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "valvetrain simulate: cannot start the model: %s\n", e.what());
    return 2;
  }
  if (g_interrupted) {
    std::fprintf(stderr, "valvetrain simulate: %s before the run started; nothing was written\n", signal_name(g_interrupted));
    return 128 + g_interrupted;
  }
  const model::OutputLayout& layout = sim->layout();

  output::Provenance prov = output::make_provenance(layout, path, loaded.content_sha256, loaded.engine.name,
                                                    sample_rate, sim->integrator_name());
  prov.relative_tolerance = sim->relative_tolerance();
  prov.model_time_origin_s = args.number("--stamp-origin", 0.0).value_or(std::floor(now_s()));

  std::vector<std::unique_ptr<output::SampleSink>> sinks;
  const std::string ns = args.value("--namespace").value_or("/valvetrain");
  for (const auto& o : outs) {
    if (ends_with(o, ".bag")) {
      auto bag = std::make_unique<ros_glue::BagSink>(o, ns, static_cast<int>(std::round(ratio)));
      bag->set_sensors(sensor_channels);
      sinks.push_back(std::move(bag));
    }
    else if (ends_with(o, ".candump"))
      sinks.push_back(std::make_unique<CandumpSink>(o, "vcan0", can_profile(args)));
    else
      sinks.push_back(std::make_unique<output::CsvSink>(o));
  }
  for (auto& s : sinks) s->begin(layout, prov);

  const bool quiet = args.flag("--quiet");
  const bool tty = isatty(STDERR_FILENO) && !quiet;
  const long long n = static_cast<long long>(std::llround(*duration * sample_rate)) + 1;
  analysis::RunSummary summary(layout.element_names);
  model::Sample sample;
  const auto wall0 = std::chrono::steady_clock::now();
  auto last_report = wall0;
  for (long long i = 0; i < n && !g_interrupted; ++i) {
    try {
      sim->sample_at(static_cast<double>(i) / sample_rate, sample);
    } catch (const solver::SolverError& e) {
      if (tty) std::fprintf(stderr, "\n");
      const std::string what = e.what();
      if (what.find("cam angle") != std::string::npos)
        std::fprintf(stderr, "valvetrain simulate: %s; nothing was written\n", what.c_str());
      else
        std::fprintf(stderr, "valvetrain simulate: %s (cam angle %.2f deg); nothing was written\n", what.c_str(),
                     std::fmod(speed->at(e.time_s()).angle_rad, 2 * M_PI) * 180.0 / M_PI);
      return 2;
    }
    for (auto& s : sinks) s->write(sample);
    summary.add(sample);
    if (tty && (i & 1023) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_report > std::chrono::milliseconds(500)) {
        std::fprintf(stderr, "\r  %5.1f %%  model time %.3f of %.3f s", 100.0 * i / n,
                     sample.time_s, *duration);
        last_report = now;
      }
    }
  }
  for (auto& s : sinks) s->finish();
  if (const int sig = g_interrupted) {
    if (tty) std::fprintf(stderr, "\r%60s\r", "");
    std::fprintf(stderr, "valvetrain simulate: %s at model time %.6f s of %.6g s; the outputs are complete up to there:",
                 signal_name(sig), summary.duration_s(), *duration);
    for (const auto& o : outs) std::fprintf(stderr, " %s", o.c_str());
    std::fprintf(stderr, "\n");
    return 128 + sig;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (tty) std::fprintf(stderr, "\r%60s\r", "");
  if (quiet) return 0;

  std::printf("valvetrain simulate: %s\n", path.c_str());
  std::printf("  model: %s\n", layout.model_description.c_str());
  std::printf("  %zu element(s) at %.1f r/min cam%s, %.4g s simulated, %lld samples at %.0f Hz\n",
              active.size(), omega * 30.0 / M_PI, rpm ? "" : " at t = 0 (speed profile)",
              summary.duration_s(), summary.samples(), sample_rate);
  print_peak("peak contact force", summary.peak_normal_force(), 1.0, "N");
  print_peak("peak |valve acceleration|", summary.peak_abs_valve_accel(), 1.0, "m/s^2");
  print_peak("max film thickness", summary.max_film_thickness(), 1e6, "um");
  print_peak("peak |drive torque|", summary.peak_drive_torque(), 1.0, "N m");
  const auto settle = summary.settling();
  if (settle.complete_revolutions < 2)
    std::printf("  settling: %d complete cam revolution(s); two are needed to tell whether the run "
                "has settled from its quasi-static start\n", settle.complete_revolutions);
  else if (settle.settled_from_revolution > 0)
    std::printf("  settling: settled from revolution %d (peak forces and torque repeat within 1 %%)\n",
                settle.settled_from_revolution);
  else
    std::printf("  settling: not settled after %d revolutions (last change %.1f %% between revolutions)\n",
                settle.complete_revolutions, 100 * settle.last_change);
  std::printf("  wall time %.3f s, real-time factor %.3g (simulated / wall time, with output)\n",
              wall, wall > 0 ? summary.duration_s() / wall : INFINITY);
  if (kind == runtime::ModelKind::Realtime) {
    const auto st = sim->statistics();
    std::printf("  solver %s, fixed steps of at most %.2f us: %ld steps (%.2f per output sample), %ld evaluations\n",
                model::to_string(realtime.scheme), st.last_step_s * 1e6, st.steps,
                static_cast<double>(st.steps) / std::max(1.0, std::round(summary.duration_s() * sample_rate)),
                st.rhs_evaluations);
  } else if (sim->integrator_name() != "none") {
    const auto st = sim->statistics();
    std::printf("  solver %s, rtol %g: %ld steps, %ld RHS, %ld Jacobians, %ld linear set-ups, "
                "%ld nonlinear / %ld error-test failures\n",
                sim->integrator_name().c_str(), sim->relative_tolerance(), st.steps,
                st.rhs_evaluations, st.jacobian_evaluations, st.linear_setups,
                st.nonlinear_failures, st.error_test_failures);
  }
  for (const auto& o : outs) std::printf("  wrote %s\n", o.c_str());
  return 0;
}

}  // namespace valvetrain_hil::cli
