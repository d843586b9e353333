#include "arguments.h"
#include "engine_arguments.h"
#include "commands.h"
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/model/cam_profile.h"

#include <cmath>
#include <cstdio>
#include <map>

namespace valvetrain_hil::cli {

namespace {
double deg(double rad) { return rad * 180.0 / M_PI; }
}  // namespace

int run_check(const std::vector<std::string>& argv) {
  const Arguments args(argv, {}, {"--quiet"});
  if (args.positional().size() != 1) throw UsageError("usage: valvetrain check CONFIG [--quiet]");
  const std::string path = args.positional()[0];
  const auto maybe_loaded = load_engine_reporting(path);
  if (!maybe_loaded) return 2;
  const config::LoadedEngine& loaded = *maybe_loaded;
  if (args.flag("--quiet")) return 0;
  const auto& e = loaded.engine;
  std::printf("%s: OK (%zu warning(s))\n", path.c_str(), loaded.warnings.size());
  std::printf("  engine        %s\n", e.name.c_str());
  std::printf("  sha256        %s\n", loaded.content_sha256.c_str());
  std::printf("  rated speed   %.1f r/min cam (%.4g rad/s)\n", e.rated_cam_speed_rad_s * 30.0 / M_PI,
              e.rated_cam_speed_rad_s);
  std::printf("  camshaft      %.4g m, %zu segments, %zu journals\n", e.camshaft.length_m(),
              e.camshaft.segments.size(), e.camshaft.journals.size());
  std::map<std::string, model::CamProfile> profiles;
  for (const auto& [name, table] : e.profiles) {
    const auto& p = profiles.emplace(name, model::CamProfile(table)).first->second;
    std::printf("  profile %-8s %zu points, smoothing moved it by %.3g um RMS (%.3g um max)\n",
                name.c_str(), table.angle_rad.size(), p.smoothing_residual_rms_m() * 1e6,
                p.smoothing_residual_max_m() * 1e6);
  }
  std::printf("  %-6s %8s %10s %12s %14s\n", "cam", "pos_m", "cylinder", "centre_deg",
              "min_rho_mm");
  for (const auto& c : e.cams) {
    const auto& p = profiles.at(c.profile);
    const double rho = c.base_circle_radius_m + p.min_lift_plus_pseudo_accel().value;
    std::printf("  %-6s %8.4f %10d %12.2f %14.2f\n", c.name.c_str(), c.position_m, c.cylinder,
                deg(c.lobe_centre_cam_angle_rad), rho * 1e3);
  }
  std::string active;
  for (const auto& a : e.active_elements) active += (active.empty() ? "" : ", ") + a;
  std::printf("  active        %s\n", active.empty() ? "(none)" : active.c_str());
  return 0;
}

}  // namespace valvetrain_hil::cli
