// valvetrain sensors: checks a virtual sensors file against an engine (its elements, the sample
// grid) and lists the channels, each with how far its digital chain departs from its
// configured dynamics; --response DIR writes each channel's frequency response, the configured
// (analog) one beside the chain's (latency included), for plots and for checking by hand.
#include "arguments.h"
#include "commands.h"
#include "engine_arguments.h"
#include "valvetrain_hil/config/sensor_loader.h"
#include "valvetrain_hil/output/atomic_file.h"
#include "valvetrain_hil/sensors/sensor_filter.h"

#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace valvetrain_hil::cli {

namespace {
const char* kHelp =
    "usage: valvetrain sensors SENSORS.yaml --config ENGINE.yaml [--active LIST] [--sample-rate HZ]\n"
    "                          [--response DIR]\n"
    "  checks the virtual sensors file against the engine and the sample grid and lists each\n"
    "  channel with the largest departure of its digital chain from its configured dynamics\n"
    "  (gain and phase, up to 0.3 x the sample rate or the channel's output Nyquist frequency)\n"
    "  --config ENGINE.yaml    the engine whose elements the sensors sit at\n"
    "  --active LIST           the elements the run drives (default: the engine's active_elements)\n"
    "  --sample-rate HZ        the model's sample grid (default 20000)\n"
    "  --response DIR          DIR/<name>.csv: frequency_hz, configured and chain gain [dB] and\n"
    "                          phase [deg], latency included, 1 Hz to the output Nyquist frequency\n";

double db(std::complex<double> h) { return 20 * std::log10(std::abs(h)); }
double deg(std::complex<double> h) { return std::arg(h) * 180 / M_PI; }
}  // namespace

int run_sensors(const std::vector<std::string>& argv) {
  const Arguments args(argv, {"--config", "--active", "--sample-rate", "--response"}, {"--help"});
  if (args.flag("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError(std::string("expected one SENSORS.yaml\n") + kHelp);
  const auto engine_path = args.value("--config");
  if (!engine_path) throw UsageError("--config ENGINE.yaml is required (the sensors sit at its elements)");
  const auto loaded = load_engine_reporting(*engine_path);
  if (!loaded) return 2;
  const double fs = args.number("--sample-rate", 0.0).value_or(20000.0);
  const std::string path = args.positional()[0];
  std::vector<sensors::VirtualSensorParameters> channels;
  try {
    channels = config::load_sensors_file(path, active_elements(args, *loaded), fs);
  } catch (const config::ConfigError& e) {
    for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.format().c_str());
    std::fprintf(stderr, "%s: %zu error(s); the sensors were not accepted\n", path.c_str(), e.messages().size());
    return 2;
  }
  const auto dir = args.value("--response");
  if (dir) std::filesystem::create_directories(*dir);
  std::printf("%s: %zu virtual sensor(s) on a %.0f Hz grid\n", path.c_str(), channels.size(), fs);
  for (const auto& c : channels) {
    const sensors::SensorFilter filter(c.dynamics, fs);
    const double top = std::min(sensors::SensorFilter::kFitBand * fs, 0.5 * c.output_rate_hz);
    double worst_db = 0, worst_deg = 0;
    std::ofstream csv;
    std::unique_ptr<output::AtomicFile> file;
    if (dir) {
      file = std::make_unique<output::AtomicFile>(*dir + "/" + c.name + ".csv");
      csv.open(file->temporary_path());
      csv << "# " << c.name << ": " << sensors::to_string(c.quantity) << " at " << c.element << ", output " << c.unit
          << " per " << sensors::unit_of(c.quantity) << " x " << c.sensitivity << ", latency " << c.latency_s
          << " s; gains relative to the sensitivity\n"
          << "frequency_hz,configured_gain_db,configured_phase_deg,chain_gain_db,chain_phase_deg\n";
    }
    for (int i = 0; i <= 400; ++i) {
      const double f = std::pow(0.5 * c.output_rate_hz, i / 400.0);  // 1 Hz to the output Nyquist
      const std::complex<double> lag = std::exp(std::complex<double>(0.0, -2 * M_PI * f * c.latency_s));
      const auto a = filter.analog_response(f) * lag, d = filter.digital_response(f) * lag;
      if (f <= top && std::abs(filter.analog_response(f)) > 1e-5) {
        worst_db = std::max(worst_db, std::abs(db(d) - db(a)));
        worst_deg = std::max(worst_deg, std::abs(deg(d / a)));
      }
      if (dir) csv << f << ',' << db(a) << ',' << deg(a) << ',' << db(d) << ',' << deg(d) << '\n';
    }
    if (dir) {
      csv.close();
      file->commit();
    }
    std::printf("  %-20s %s at %s: %s x %g, noise %g %s RMS, range [%g, %g], latency %g ms, %g Hz; chain within "
                "%.3f dB / %.2f deg of the configured dynamics to %.0f Hz\n",
                c.name.c_str(), sensors::to_string(c.quantity), c.element.c_str(), c.unit.c_str(), c.sensitivity,
                c.noise_rms, c.unit.c_str(), c.range_min, c.range_max, c.latency_s * 1e3, c.output_rate_hz, worst_db,
                worst_deg, top);
  }
  return 0;
}

}  // namespace valvetrain_hil::cli
