#include "simulate_on_recording.h"

#include "valvetrain_hil/analysis/order_tracking.h"
#include "valvetrain_hil/model/speed_profile.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace valvetrain_hil::cli {

SimulatedRecording simulate_on_recording(const config::LoadedEngine& loaded, const std::string& element,
                                         runtime::ModelKind kind, const analysis::AngleReference& ref, double t_first,
                                         double t_last, bool progress) {
  if (ref.kind != "cam_state") throw std::invalid_argument("--model needs the recording's cam state (--reference)");
  // The speed every 10 ms from the recording's angle, relative to its first sample.
  const analysis::SpeedTable table = analysis::speed_from_readings(ref.stamp_s, ref.angle_rad, 0.01);
  std::vector<double> t, w;
  for (std::size_t i = 0; i < table.time_s.size(); ++i) {
    t.push_back(table.time_s[i] - t_first);
    w.push_back(table.speed_rad_s[i]);
  }
  if (t.front() > 0.0) {  // held before the first estimate
    t.insert(t.begin(), 0.0);
    w.insert(w.begin(), w.front());
  }
  const double start_angle = std::fmod(analysis::cam_angle_from_readings(ref.stamp_s, ref.angle_rad, {t_first})[0], 2 * M_PI);
  auto sim = runtime::make_simulation(kind, loaded.engine, {element},
                                      model::SpeedProfile(t, w, start_angle < 0 ? start_angle + 2 * M_PI : start_angle),
                                      solver::Settings());
  SimulatedRecording out;
  out.channel.source = "model " + loaded.engine.name + " (" + sim->integrator_name() + ") on the recording's speed";
  out.channel.type = "simulation";
  out.channel.unit = "m/s^2";
  out.channel.sample_rate_hz = 20000.0;
  out.channel.runs.emplace_back();
  auto& run = out.channel.runs.back();
  out.reference.source = out.channel.source;
  out.reference.kind = "cam_state";
  model::Sample s;
  const long long n = static_cast<long long>(std::floor((t_last - t_first) * out.channel.sample_rate_hz));
  for (long long i = 0; i <= n; ++i) {
    const double tm = static_cast<double>(i) / out.channel.sample_rate_hz;
    sim->sample_at(tm, s);
    run.time_s.push_back(t_first + tm);
    run.value.push_back(s.elements.at(0).valve_accel_mps2);
    if (i % 20 == 0) {
      out.reference.stamp_s.push_back(t_first + tm);
      out.reference.angle_rad.push_back(s.cam_angle_rad);
    }
    if (progress && n >= 10 && i % (n / 10) == 0)
      std::fprintf(stderr, "valvetrain compare: simulating %s: %3.0f %% of %.2f s\n", element.c_str(), 100.0 * i / n,
                   t_last - t_first);
  }
  return out;
}

}  // namespace valvetrain_hil::cli
