// valvetrain compare: a recorded accelerometer bag against a simulation of it, per channel in
// the angle domain (analysis/channel_comparison.h), written as DIR/report.json (every metric,
// both sides' sources), CSV curves and PNG plots (scripts/plot_comparison.py), with a short
// verdict per channel on stdout. The report directory is built under DIR.partial and renamed
// at the end: there is a whole report or none.
#include "arguments.h"
#include "commands.h"
#include "engine_arguments.h"
#include "simulate_on_recording.h"
#include "valvetrain_hil/model/kinematic_engine.h"
#include "valvetrain_hil/model/names.h"
#include "valvetrain_hil/analysis/channel_comparison.h"
#include "valvetrain_hil/ros/bag_channels.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace valvetrain_hil::cli {

namespace {
const char* const kHelp =
    "usage: valvetrain compare --measured BAG (--simulated BAG | --model CONFIG) --report DIR [options]\n"
    "  --measured BAG         the bench recording\n"
    "  --simulated BAG        the simulation (valvetrain simulate --out x.bag, or the node's record.launch)\n"
    "  --model CONFIG         or simulate now, on the recording's speed profile (needs its reference)\n"
    "  --model-kind NAME      realtime (default: seconds) or reference (the full model: minutes per\n"
    "                         second of recording)\n"
    "  --element NAME         the element the channel measures (default: from the topic, .../in_2 -> In.2)\n"
    "  --config CONFIG        with --simulated: the engine whose cam lift goes under the averages\n"
    "                         (default: the simulated bag's own configuration, if it is there unchanged)\n"
    "  --report DIR           where report.json, the CSV curves and the PNG plots go (replaced)\n"
    "  --topic T | M=S        accelerometer topic, the same in both bags, or measured=simulated;\n"
    "                         repeat for several channels (default /valvetrain/valve_acceleration/in_2)\n"
    "  --reference TOPIC      the measurement's cam state (default /valvetrain/cam_state when the bag\n"
    "                         has it; without one the simulation's mean speed is used and the phase\n"
    "                         found by correlation, and the report says so)\n"
    "  --reference-type T     cam_state (default: our CamState), pulse (sensor_msgs/TimeReference once\n"
    "                         per cam revolution, stamped when the cam passes --pulse-angle-deg, default 0)\n"
    "                         or tdc (the same once per crank revolution: the half turn is resolved by\n"
    "                         correlation with the simulation, and the report says so)\n"
    "  --simulated-reference TOPIC   the simulation's cam state (default /valvetrain/cam_state)\n"
    "  --axis x|y|z           axis of sensor_msgs/Imu channels (default z)\n"
    "  --points-per-cycle N   angle grid (default 1024)\n"
    "  --no-plots             report.json and CSV only\n";

namespace fs = std::filesystem;
using nlohmann::json;

/// `coherence_of(frequency)`: the measured cycles' coherence with the simulation there.
template <typename CoherenceOf>
json peaks_json(const std::vector<analysis::PeakMatch>& peaks, CoherenceOf coherence_of) {
  json out = json::array();
  for (const auto& p : peaks) {
    json j = {{"measured", {{"frequency", p.measured.frequency}, {"value", p.measured.value}}},
              {"coherence", coherence_of(p.measured.frequency)}};
    if (p.simulated)
      j["simulated"] = {{"frequency", p.simulated->frequency}, {"value", p.simulated->value}};
    else
      j["simulated"] = nullptr;
    out.push_back(j);
  }
  return out;
}

json gaps_json(const std::vector<analysis::Gap>& gaps) {
  json out = json::array();
  for (const auto& g : gaps) out.push_back({{"start_s", g.start_s}, {"length_s", g.length_s}, {"missing_samples", g.missing}});
  return out;
}

json mode_json(const analysis::ResonanceFit& f, double hz) {
  if (!f.found) return nullptr;
  return {{"frequency_hz", hz}, {"order", f.order}, {"damping_ratio", f.damping_ratio}, {"amplitude", f.amplitude},
          {"window_start_deg", f.start_rad * 180 / M_PI}, {"r_squared", f.r_squared}};
}

std::string channel_name(const std::string& topic) {
  const auto slash = topic.find_last_of('/');
  return slash == std::string::npos ? topic : topic.substr(slash + 1);
}

std::string mode_text(const analysis::ChannelComparison& c) {
  if (!c.measured_mode.found || !c.simulated_mode.found) return "; valve-train mode: not found on both sides";
  char text[120];
  std::snprintf(text, sizeof text, "; valve-train mode %.0f Hz measured, %.0f Hz simulated (%+.1f %%)", c.measured_mode_hz,
                c.simulated_mode_hz, 100.0 * (c.simulated_mode_hz / c.measured_mode_hz - 1.0));
  return text;
}

void write_csv(const fs::path& path, const std::string& head, const std::vector<std::vector<double>>& cols) {
  std::ofstream f(path);
  f << head << "\n";
  std::size_t rows = 0;
  for (const auto& c : cols) rows = std::max(rows, c.size());
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t c = 0; c < cols.size(); ++c) f << (c ? "," : "") << (i < cols[c].size() ? cols[c][i] : NAN);
    f << "\n";
  }
  if (!f) throw std::runtime_error("cannot write " + path.string());
}
}  // namespace

int run_compare(const std::vector<std::string>& argv) {
  if (!argv.empty() && (argv[0] == "--help" || argv[0] == "-h")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const Arguments args(argv, {"--measured", "--simulated", "--report", "--topic", "--reference", "--simulated-reference",
                              "--axis", "--points-per-cycle", "--model", "--model-kind", "--element",
                              "--reference-type", "--pulse-angle-deg", "--config"},
                       {"--no-plots", "--quiet"});
  for (const char* required : {"--measured", "--report"})
    if (!args.has(required)) throw UsageError(std::string(required) + " is required\n" + kHelp);
  if (args.has("--simulated") == args.has("--model"))
    throw UsageError("give one of --simulated BAG and --model CONFIG\n" + std::string(kHelp));
  std::optional<config::LoadedEngine> loaded;
  runtime::ModelKind kind = runtime::ModelKind::Realtime;
  if (args.has("--model")) {
    loaded = load_engine_reporting(*args.value("--model"));
    if (!loaded) return 2;
    try {
      kind = runtime::model_from_name(args.value("--model-kind").value_or("realtime"));
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--model-kind: ") + e.what());
    }
  }
  if (!args.positional().empty()) throw UsageError("compare takes no positional argument\n" + std::string(kHelp));
  const std::string measured_bag = *args.value("--measured");
  const std::string simulated_bag = args.value("--simulated").value_or("");
  const fs::path report = *args.value("--report");
  analysis::ComparisonOptions o;
  o.points_per_cycle = static_cast<int>(args.number("--points-per-cycle", 7.5).value_or(o.points_per_cycle));
  std::vector<std::pair<std::string, std::string>> topics;
  for (const auto& t : args.values("--topic")) {
    const auto eq = t.find('=');
    topics.emplace_back(eq == std::string::npos ? t : t.substr(0, eq), eq == std::string::npos ? t : t.substr(eq + 1));
  }
  if (topics.empty()) topics.emplace_back("/valvetrain/valve_acceleration/in_2", "/valvetrain/valve_acceleration/in_2");

  const fs::path partial = report.string() + ".partial";
  // A failure leaves no half-written report: the partial directory goes, the old report stays.
  const auto fail = [&](const char* what) {
    std::error_code ec;
    fs::remove_all(partial, ec);
    std::fprintf(stderr, "valvetrain compare: %s\n", what);
    return 2;
  };
  try {
    const std::string sim_ref_topic = args.value("--simulated-reference").value_or("/valvetrain/cam_state");
    std::string meas_ref_topic = args.value("--reference").value_or("");
    if (meas_ref_topic.empty())
      for (const auto& t : ros_glue::bag_topics(measured_bag))
        if (t.rfind("/valvetrain/cam_state ", 0) == 0) meas_ref_topic = "/valvetrain/cam_state";
    const std::string axis = args.value("--axis").value_or("z");
    ros_glue::ReferenceTopic meas_ref{meas_ref_topic, false, 0.0};
    const std::string ref_type = args.value("--reference-type").value_or("cam_state");
    if (ref_type != "cam_state" && ref_type != "pulse" && ref_type != "tdc")
      throw UsageError("--reference-type '" + ref_type + "': expected cam_state, pulse or tdc");
    meas_ref.pulse = ref_type == "pulse" || ref_type == "tdc";
    meas_ref.tdc = ref_type == "tdc";
    if (meas_ref.pulse && meas_ref_topic.empty()) throw UsageError("--reference-type pulse needs --reference TOPIC");
    meas_ref.pulse_angle_rad = args.number("--pulse-angle-deg", -1e9).value_or(0.0) * M_PI / 180;

    fs::remove_all(partial);
    fs::create_directories(partial);
    json j;
    j["measured_bag"] = measured_bag;
    j["simulated_bag"] = loaded ? nlohmann::json(nullptr) : nlohmann::json(simulated_bag);
    if (loaded) j["model"] = {{"config", loaded->source}, {"config_sha256", loaded->content_sha256}};
    j["points_per_cycle"] = o.points_per_cycle;
    // The engine for the cam lift under the averages (the seed's Figure 8): the model's, or the
    // simulated bag's configuration when it is still what produced the bag.
    std::optional<config::LoadedEngine> lift_engine;
    std::string lift_note;
    if (loaded) {
      lift_engine = loaded;
    } else if (args.has("--config")) {
      lift_engine = load_engine_reporting(*args.value("--config"));
      if (!lift_engine) return fail("--config: the engine for the cam lift does not load (above)");
    } else if (const auto prov = ros_glue::read_provenance(simulated_bag); !prov || prov->config_file.empty()) {
      lift_note = "the simulated bag names no configuration: give --config for the cam lift";
    } else {
      try {
        auto e = config::load_engine_file(prov->config_file);
        if (e.content_sha256 == prov->config_sha256)
          lift_engine = std::move(e);
        else
          lift_note = prov->config_file + " has changed since the simulation: give --config for the cam lift";
      } catch (const std::exception&) {
        lift_note = prov->config_file + " (the simulated bag's configuration) cannot be loaded here: give --config";
      }
    }
    j["cam_lift"] = lift_engine ? json{{"config", lift_engine->source}, {"config_sha256", lift_engine->content_sha256}}
                                : json{{"config", nullptr}, {"why_not", lift_note}};
    j["welch"] = {{"window", "hann"}, {"overlap", 0.5}, {"segment", o.welch_segment}};
    j["channels"] = json::array();
    for (const auto& [mt, st] : topics) {
      // Each side in one streaming pass (memory bounded whatever the recording's length); the
      // measurement first when it has its own reference (--model needs its span and speed),
      // else the simulation first (its mean speed turns the measured stamps into angles).
      const int N = o.points_per_cycle;
      std::optional<analysis::ChannelAnalysis> measured, simulated;
      std::string element;  // with --model: the element simulated
      const auto element_of = [&](const config::LoadedEngine& e, const std::string& topic) {
        std::string name = args.value("--element").value_or("");
        if (name.empty())
          for (const auto& cam : e.engine.cams)
            if (model::to_graph_name(cam.name) == channel_name(topic)) name = cam.name;
        return name;
      };
      const auto simulate_side = [&] {
        if (!loaded) {
          simulated = ros_glue::analyse_accelerometer(simulated_bag, st, "z", {sim_ref_topic, false, 0.0}, 0.0, N,
                                                      o.welch_segment);
          return;
        }
        if (meas_ref_topic.empty())
          throw std::invalid_argument("--model needs the recording's cam reference (--reference TOPIC)");
        element = element_of(*loaded, st);
        if (element.empty())
          throw std::invalid_argument("topic " + st + " names no element of " + loaded->source + ": give --element");
        const auto ref = ros_glue::read_reference(measured_bag, meas_ref);
        simulated = simulate_on_recording(*loaded, element, kind, ref, measured->first_time_s(), measured->last_time_s(), N,
                                          o.welch_segment, !args.flag("--quiet"));
      };
      if (!meas_ref_topic.empty()) {
        measured = ros_glue::analyse_accelerometer(measured_bag, mt, axis, meas_ref, 0.0, N, o.welch_segment);
        simulate_side();
      } else {
        if (loaded) throw std::invalid_argument("--model needs the recording's cam reference (--reference TOPIC)");
        simulate_side();
        measured = ros_glue::analyse_accelerometer(measured_bag, mt, axis, {}, simulated->mean_speed_rpm() * M_PI / 30.0, N,
                                                   o.welch_segment);
      }
      const analysis::ChannelComparison c = analysis::compare_analyses(
          *measured, *simulated,
          meas_ref_topic.empty() ? ""
                                 : "cam angle from " + measured_bag + ":" + meas_ref_topic +
                                       (meas_ref.tdc     ? " (TDC pulse, once per crank revolution)"
                                        : meas_ref.pulse ? " (once-per-revolution pulse)"
                                                         : " (cam_state)"),
          o, meas_ref.tdc);
      const std::string name = channel_name(mt);
      const auto& m = c.metrics;
      const auto order_coherence = [&](double order) {
        const long long k = std::llround(order);
        return k >= 0 && k < static_cast<long long>(c.coherence.value.size()) ? c.coherence.value[static_cast<std::size_t>(k)]
                                                                               : NAN;
      };
      json ch = {{"name", name},
                 {"measured", {{"source", c.measured_source}, {"type", measured->type()}, {"sample_rate_hz", measured->sample_rate_hz()},
                               {"samples", measured->samples()}, {"cycles", c.measured.cycles}, {"scatter", c.measured.scatter},
                               {"gaps", gaps_json(c.measured_gaps)}}},
                 {"simulated", {{"source", c.simulated_source}, {"type", simulated->type()}, {"sample_rate_hz", simulated->sample_rate_hz()},
                                {"samples", simulated->samples()}, {"cycles", c.simulated.cycles}, {"scatter", c.simulated.scatter},
                                {"gaps", gaps_json(c.simulated_gaps)}}},
                 {"alignment", c.alignment},
                 {"aligned_by_correlation", c.aligned_by_correlation},
                 {"mean_speed_rpm", c.mean_speed_rpm},
                 {"partial", !c.measured_gaps.empty()},
                 {"metrics", {{"pearson_r", m.pearson_r}, {"nrmse", m.nrmse}, {"peak_to_peak_ratio", m.peak_to_peak_ratio},
                              {"sprague_geers_magnitude", m.sg_magnitude}, {"sprague_geers_phase", m.sg_phase},
                              {"sprague_geers_comprehensive", m.sg_comprehensive}, {"shift_deg", m.shift_rad * 180 / M_PI},
                              {"pearson_r_at_shift", m.pearson_r_shifted}}},
                 {"psd_peaks_hz", peaks_json(c.psd_peaks, [&](double hz) { return c.coherence_at_hz(hz); })},
                 {"valve_train_mode",
                  {{"method", "damped sinusoid fitted to the free ringing of the synchronous average"},
                   {"measured", mode_json(c.measured_mode, c.measured_mode_hz)},
                   {"simulated", mode_json(c.simulated_mode, c.simulated_mode_hz)},
                   {"simulated_minus_measured_percent",
                    c.measured_mode.found && c.simulated_mode.found ? json(100.0 * (c.simulated_mode_hz / c.measured_mode_hz - 1.0))
                                                                    : json(nullptr)}}},
                 {"order_peaks", peaks_json(c.order_peaks, order_coherence)},
                 {"coherence",
                  {{"method", "magnitude-squared coherence of the measured cycles with the simulated synchronous "
                              "average, per cam order, over the measured cycles paired in cam angle: "
                              "|mean X_i|^2 / mean |X_i|^2 (1: the order repeats every cycle, ~1/cycles: noise)"},
                   {"cycles", c.measured.cycles},
                   {"order", c.coherence.frequency},
                   {"measured", c.coherence.value},
                   {"simulated_periodicity", c.simulated_periodicity.value},
                   {"at_valve_train_mode",
                    c.measured_mode.found ? json(c.coherence_at_hz(c.measured_mode_hz)) : json(nullptr)}}},
                 {"verdict", std::string(analysis::verdict(m))}};
      j["channels"].push_back(ch);
      std::vector<double> angle(static_cast<std::size_t>(N));
      for (int k = 0; k < N; ++k) angle[static_cast<std::size_t>(k)] = 360.0 * k / N;
      std::vector<double> lift_mm;  // the element's kinematic cam lift at the same angles (Figure 8's lower panel)
      if (const std::string lifted = lift_engine ? element_of(*lift_engine, st) : ""; !lifted.empty()) {
        const model::KinematicEngine kinematic(lift_engine->engine, {lifted});
        model::Sample s;
        for (int k = 0; k < N; ++k) {
          kinematic.sample(0.0, 2 * M_PI * k / N, 2 * M_PI, s);
          lift_mm.push_back(1e3 * s.elements.at(0).lift_kin_m);
        }
      }
      write_csv(partial / (name + "_average.csv"), "cam_angle_deg,measured,measured_std,simulated,simulated_std,cam_lift_mm",
                {angle, c.measured.mean, c.measured.std_dev, c.simulated.mean, c.simulated.std_dev, lift_mm});
      write_csv(partial / (name + "_psd.csv"), "measured_frequency_hz,measured_psd,simulated_frequency_hz,simulated_psd",
                {c.measured_psd.frequency, c.measured_psd.value, c.simulated_psd.frequency, c.simulated_psd.value});
      write_csv(partial / (name + "_orders.csv"), "order,measured_amplitude,simulated_amplitude,coherence,simulated_periodicity",
                {c.measured_orders.frequency, c.measured_orders.value, c.simulated_orders.value, c.coherence.value,
                 c.simulated_periodicity.value});
      std::printf("%s: %s (r %.3f, NRMSE %.3f, p2p %.2f, Sprague-Geers M %+.3f P %.3f C %.3f, shift %+.2f deg) over %d "
                  "measured / %d simulated cycles at %.0f r/min%s%s%s\n",
                  name.c_str(), analysis::verdict(m), m.pearson_r, m.nrmse, m.peak_to_peak_ratio, m.sg_magnitude, m.sg_phase,
                  m.sg_comprehensive, m.shift_rad * 180 / M_PI, c.measured.cycles, c.simulated.cycles, c.mean_speed_rpm,
                  c.aligned_by_correlation ? "; aligned by correlation (no cam reference)" : "",
                  c.measured_gaps.empty() ? "" : "; PARTIAL: the recording has gaps (report.json)", mode_text(c).c_str());
    }
    {
      std::ofstream f(partial / "report.json");
      f << j.dump(2) << "\n";
      if (!f) throw std::runtime_error("cannot write " + (partial / "report.json").string());
    }
    if (!args.flag("--no-plots")) {
      const char* env = std::getenv("VALVETRAIN_SCRIPTS");
      const std::string script = std::string(env ? env : VT_SCRIPTS_DIR) + "/plot_comparison.py";
      const std::string cmd = "/usr/bin/python3 '" + script + "' '" + partial.string() + "'";
      if (std::system(cmd.c_str()) != 0) throw std::runtime_error("the plots failed: " + cmd);
    }
    fs::remove_all(report);
    fs::rename(partial, report);
    std::printf("report: %s/report.json\n", report.c_str());
  } catch (const ros_glue::BagReadError& e) {
    return fail(e.what());
  } catch (const std::invalid_argument& e) {
    return fail(e.what());
  } catch (const std::exception& e) {
    fail(e.what());
    return 1;
  }
  return 0;
}

}  // namespace valvetrain_hil::cli
