#include "simulate_on_recording.h"

#include "valvetrain_hil/analysis/order_tracking.h"
#include "valvetrain_hil/model/speed_profile.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace valvetrain_hil::cli {

analysis::ChannelAnalysis simulate_on_recording(const config::LoadedEngine& loaded, const std::string& element,
                                                runtime::ModelKind kind, const analysis::AngleReference& ref, double t_first,
                                                double t_last, int points_per_cycle, std::size_t welch_segment,
                                                bool progress) {
  // The speed every 10 ms from the recording's angle (between pulses: their mean speed),
  // relative to its first sample.
  const analysis::SpeedTable table = analysis::speed_profile(ref, 0.01);
  std::vector<double> t, w;
  for (std::size_t i = 0; i < table.time_s.size(); ++i) {
    t.push_back(table.time_s[i] - t_first);
    w.push_back(table.speed_rad_s[i]);
  }
  if (t.front() > 0.0) {  // held before the first estimate
    t.insert(t.begin(), 0.0);
    w.insert(w.begin(), w.front());
  }
  const double start_angle = std::fmod(analysis::cam_angle_at(ref, {t_first})[0], 2 * M_PI);
  auto sim = runtime::make_simulation(kind, loaded.engine, {element},
                                      model::SpeedProfile(t, w, start_angle < 0 ? start_angle + 2 * M_PI : start_angle),
                                      solver::Settings());
  analysis::ChannelAnalysis out("model " + loaded.engine.name + " (" + sim->integrator_name() + ") on the recording's speed",
                                "simulation", points_per_cycle, welch_segment);
  const double rate = 20000.0;
  out.set_sample_rate(rate);
  model::Sample s;
  const long long n = static_cast<long long>(std::floor((t_last - t_first) * rate));
  double theta = 0.0, last_angle = 0.0;  // the model's angle, unwrapped
  for (long long i = 0; i <= n; ++i) {
    const double tm = static_cast<double>(i) / rate;
    sim->sample_at(tm, s);
    theta = i == 0 ? s.cam_angle_rad : theta + std::remainder(s.cam_angle_rad - last_angle, 2 * M_PI);
    last_angle = s.cam_angle_rad;
    out.sample(t_first + tm, theta, s.elements.at(0).valve_accel_mps2);
    if (progress && n >= 10 && i % (n / 10) == 0)
      std::fprintf(stderr, "valvetrain compare: simulating %s: %3.0f %% of %.2f s\n", element.c_str(), 100.0 * i / n,
                   t_last - t_first);
  }
  out.end_run();
  return out;
}

}  // namespace valvetrain_hil::cli
