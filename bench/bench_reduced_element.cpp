// The real-time model's reduced element against the reference model, by cut-off: In.2 at
// 700 r/min on a rigid shaft, RK4 at a fixed step. Prints peak normal force error, normal
// force RMS difference over the lift event, and the wall-time ratio of the reduced element
// alone. Exploratory: it measures what issue 4's fidelity tests will require.
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/model/cam_profile.h"
#include "valvetrain_hil/model/reduced_element.h"
#include "valvetrain_hil/model/reference_model.h"
#include "valvetrain_hil/solver/integrator.h"

#include <chrono>
#include <cmath>
#include <cstdio>

using namespace valvetrain_hil;
using namespace valvetrain_hil::model;

int main(int argc, char** argv) {
  auto e = config::load_engine_file(argc > 1 ? argv[1] : "config/engine_4cyl_diesel.yaml").engine;
  e.camshaft.material.youngs_modulus_Pa *= 1e4;  // rigid shaft: the element alone
  e.camshaft.material.shear_modulus_Pa *= 1e4;
  for (auto& j : e.camshaft.journals) j.stiffness_y_N_m = j.stiffness_z_N_m = 2e12;
  const double omega = 700 * M_PI / 30, duration = 0.055, rate = 20000;
  const int n = static_cast<int>(duration * rate);
  std::vector<double> ref_force(n), lift(n);
  {
    ReferenceModel ref(e, {"In.2"}, SpeedProfile::constant(omega, 0.0));
    solver::Settings s;
    s.relative_tolerance = 1e-8;
    auto y = ref.initial_state(0.0);
    std::vector<double> ydot(y.size());
    solver::Integrator integ(ref, 0.0, y, s);
    Sample out;
    for (int k = 0; k < n; ++k) {
      integ.advance((k + 1) / rate, y.data(), ydot.data());
      ref.output((k + 1) / rate, y.data(), ydot.data(), out);
      ref_force[k] = out.elements[0].normal_force_N;
      lift[k] = out.elements[0].lift_kin_m;
    }
  }
  const CamProfile prof(e.profiles.at("inlet"));
  const double centre = e.cams[2].lobe_centre_cam_angle_rad;
  std::printf("%10s %7s %10s %12s %14s %12s\n", "cutoff_Hz", "modes", "step_us", "peak_err_%", "rms_diff_%", "RTF(1 el.)");
  for (const double cutoff : {4000.0, 6000.0, 8000.0, 1e6}) {
    for (const double h : {25e-6, 10e-6, 2e-6}) {
      const ReducedElement el(e.valve_trains[2], cutoff);
      const int m = el.modes();
      auto input = [&](double t, double& u, double& ud, double& udd) {
        const CamLift l = prof.at(omega * t - centre);
        u = l.lift_m;
        ud = l.velocity_m_rad * omega;
        udd = l.pseudo_accel_m_rad2 * omega * omega;
      };
      double u, ud, udd;
      input(0, u, ud, udd);
      Eigen::VectorXd x = el.equilibrium(u), v = Eigen::VectorXd::Zero(m);
      const int per = static_cast<int>(std::lround(1 / (rate * h)));
      const int steps = static_cast<int>(std::lround(duration / h));
      double peak_red = 0, peak_ref = 0, ss = 0, ds = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (int s = 0; s < steps; ++s) {
        const auto f = el.rk4_step(s * h, h, input, x, v);
        if (s % per == 0 && s > 0 && s / per - 1 < n) {
          const int k = s / per - 1;
          if (lift[k] > 0.2e-3) {
            ss += ref_force[k] * ref_force[k];
            ds += (ref_force[k] - f.contact_N[0]) * (ref_force[k] - f.contact_N[0]);
            peak_ref = std::max(peak_ref, ref_force[k]);
            peak_red = std::max(peak_red, f.contact_N[0]);
          }
        }
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%10.0f %7d %10.1f %12.2f %14.2f %12.1f\n", cutoff, m, h * 1e6,
                  100 * (peak_red / peak_ref - 1), 100 * std::sqrt(ds / ss), duration / wall);
    }
  }
  return 0;
}
