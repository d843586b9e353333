#include "engine_validation.h"

#include "valvetrain_hil/model/cam_profile.h"
#include "valvetrain_hil/model/names.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace valvetrain_hil::config::detail {

namespace {
using namespace valvetrain_hil::model;

constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kAngleTol_rad = 1e-6;
constexpr double kLiftTol_m = 1e-9;
constexpr double kCoarseTable_rad = M_PI / 180.0;  // 1 deg

std::string idx(const char* list, std::size_t i) {
  return std::string(list) + "[" + std::to_string(i) + "]";
}

/// An axial extent [lo, hi] of something on the shaft, for overlap checks.
struct Extent {
  std::string what;  // "cam In.1", "journal J2"
  std::string path;
  double lo, hi;
};

void check_segments(const CamshaftParameters& s, const SourceMarks& m, Diagnostics& d) {
  for (std::size_t i = 0; i < s.segments.size(); ++i) {
    const auto& seg = s.segments[i];
    const std::string p = idx("camshaft.segments", i);
    if (!std::isfinite(seg.from_m + seg.to_m + seg.outer_diameter_m + seg.inner_diameter_m))
      continue;  // already reported
    const double expected_from = i == 0 ? 0.0 : s.segments[i - 1].to_m;
    if (std::abs(seg.from_m - expected_from) > 1e-9)
      d.error(m.of(p), p + ".from_m",
              fmt(seg.from_m) + " m leaves a gap or overlap (expected " + fmt(expected_from) +
                  " m: segments are contiguous from the input end at 0)");
    if (!(seg.to_m > seg.from_m))
      d.error(m.of(p), p + ".to_m",
              fmt(seg.to_m) + " m is not beyond from_m = " + fmt(seg.from_m) + " m");
    if (!(seg.inner_diameter_m < seg.outer_diameter_m))
      d.error(m.of(p), p + ".inner_diameter_m",
              fmt(seg.inner_diameter_m) + " m is not below the outer diameter " +
                  fmt(seg.outer_diameter_m) + " m");
  }
}

void check_on_shaft(const Extent& x, double length, const SourceMarks& m, Diagnostics& d) {
  if (x.lo < -1e-12 || x.hi > length + 1e-12)
    d.error(m.of(x.path), x.path + ".position_m",
            x.what + " spans [" + fmt(x.lo) + ", " + fmt(x.hi) +
                "] m, outside the shaft [0, " + fmt(length) + "] m");
}

void check_overlaps(std::vector<Extent> xs, const SourceMarks& m, Diagnostics& d) {
  std::sort(xs.begin(), xs.end(), [](const Extent& a, const Extent& b) { return a.lo < b.lo; });
  for (std::size_t i = 1; i < xs.size(); ++i)
    if (xs[i].lo < xs[i - 1].hi - 1e-12)
      d.error(m.of(xs[i].path), xs[i].path + ".position_m",
              xs[i].what + " [" + fmt(xs[i].lo) + ", " + fmt(xs[i].hi) + "] m overlaps " +
                  xs[i - 1].what + " [" + fmt(xs[i - 1].lo) + ", " + fmt(xs[i - 1].hi) + "] m");
}

/// Names must be unique as people write them and as graph names ("In.1" and "in_1" clash).
void check_unique_names(const std::vector<std::pair<std::string, std::string>>& names_paths,
                        const char* what, const SourceMarks& m, Diagnostics& d) {
  std::map<std::string, std::string> seen;
  for (const auto& [name, path] : names_paths) {
    if (name.empty()) continue;
    const std::string key = to_graph_name(name);
    const auto it = seen.find(key);
    if (it != seen.end())
      d.error(m.of(path), path + ".name",
              std::string("duplicate ") + what + " name '" + name + "' (same as " + it->second +
                  " once mapped to the graph name '" + key + "')");
    else
      seen[key] = path;
  }
}

/// Returns true if the table can be turned into a profile.
bool check_lift_table(const std::string& name, const LiftTable& t, const SourceMarks& m,
                      Diagnostics& d) {
  const std::string p = "profiles." + name;
  const auto& a = t.angle_rad;
  const auto& s = t.lift_m;
  if (a.empty() || s.empty()) return false;  // already reported
  if (a.size() != s.size()) {
    d.error(m.of(p + ".lift_m"), p + ".lift_m",
            std::to_string(s.size()) + " values for " + std::to_string(a.size()) +
                " angles (expected one lift per angle)");
    return false;
  }
  if (a.size() < 9) {
    d.error(m.of(p + ".angle_rad"), p + ".angle_rad",
            std::to_string(a.size()) + " points are too few (expected at least 9; 0.5 deg "
            "steps, 721 points, are recommended)");
    return false;
  }
  for (std::size_t i = 1; i < a.size(); ++i)
    if (!(a[i] > a[i - 1])) {
      d.error(m.of(p + ".angle_rad"), p + ".angle_rad[" + std::to_string(i) + "]",
              fmt(a[i]) + " rad is not above the previous angle " + fmt(a[i - 1]) +
                  " rad (expected strictly increasing angles)");
      return false;
    }
  bool ok = true;
  const double span = a.back() - a.front();
  if (std::abs(span - kTwoPi) > kAngleTol_rad) {
    d.error(m.of(p + ".angle_rad"), p + ".angle_rad",
            "the table spans " + fmt(span) + " rad; expected exactly one period (2 pi = " +
                fmt(kTwoPi) + " rad, the last angle repeating the first plus 2 pi): not periodic");
    ok = false;
  }
  if (std::abs(s.back() - s.front()) > kLiftTol_m) {
    d.error(m.of(p + ".lift_m"), p + ".lift_m",
            "last lift " + fmt(s.back()) + " m differs from the first " + fmt(s.front()) +
                " m (expected the same value one period later): not periodic");
    ok = false;
  }
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i] < -kLiftTol_m) {
      d.error(m.of(p + ".lift_m"), p + ".lift_m[" + std::to_string(i) + "]",
              fmt(s[i]) + " m is negative (expected lift above the base circle, >= 0)");
      ok = false;
      break;
    }
  double max_step = 0.0;
  for (std::size_t i = 1; i < a.size(); ++i) max_step = std::max(max_step, a[i] - a[i - 1]);
  if (max_step > kCoarseTable_rad * (1.0 + 1e-9))
    d.warning(m.of(p + ".angle_rad"), p + ".angle_rad",
              "largest step " + fmt(max_step * 180.0 / M_PI) +
                  " deg is coarser than 1 deg: the pseudo acceleration (second derivative) "
                  "may be poorly resolved (0.5 deg recommended)");
  return ok;
}

}  // namespace

void validate_engine(const EngineParameters& e, const SourceMarks& m, Diagnostics& d) {
  const auto& shaft = e.camshaft;
  check_segments(shaft, m, d);
  const double length = shaft.length_m();
  constexpr double kMaxElements = 500;  // the structure matrices are dense: keep them small
  if (length > 0 && shaft.max_element_length_m > 0 && length / shaft.max_element_length_m > kMaxElements)
    d.error(m.of("camshaft.max_element_length_m"), "camshaft.max_element_length_m",
            fmt(shaft.max_element_length_m) + " m would cut the " + fmt(length) +
                " m shaft into more than 500 elements (expected at least " +
                fmt(length / kMaxElements) + " m)");

  // Firing order: a permutation of 1..n.
  {
    const auto& fo = e.phasing.firing_order;
    std::vector<int> sorted = fo;
    std::sort(sorted.begin(), sorted.end());
    bool perm = !fo.empty();
    for (std::size_t i = 0; i < sorted.size(); ++i) perm = perm && sorted[i] == int(i) + 1;
    if (!fo.empty() && !perm)
      d.error(m.of("phasing.firing_order"), "phasing.firing_order",
              "expected each cylinder 1.." + std::to_string(fo.size()) + " exactly once");
  }

  std::vector<Extent> extents;
  std::vector<std::pair<std::string, std::string>> journal_names, cam_names;
  for (std::size_t i = 0; i < shaft.journals.size(); ++i) {
    const auto& j = shaft.journals[i];
    const std::string p = idx("camshaft.journals", i);
    journal_names.emplace_back(j.name, p);
    if (!std::isfinite(j.position_m + j.width_m)) continue;
    extents.push_back({"journal " + j.name, p, j.position_m - 0.5 * j.width_m,
                       j.position_m + 0.5 * j.width_m});
    if (length > 0) check_on_shaft(extents.back(), length, m, d);
  }
  std::set<int> cylinders(e.phasing.firing_order.begin(), e.phasing.firing_order.end());
  for (std::size_t i = 0; i < e.cams.size(); ++i) {
    const auto& c = e.cams[i];
    const std::string p = idx("cams", i);
    cam_names.emplace_back(c.name, p);
    if (!e.phasing.firing_order.empty() && c.cylinder > 0 && !cylinders.count(c.cylinder))
      d.error(m.of(p), p + ".cylinder",
              "cylinder " + std::to_string(c.cylinder) + " is not in phasing.firing_order");
    if (!c.profile.empty() && !e.profiles.empty() && !e.profiles.count(c.profile))
      d.error(m.of(p), p + ".profile", "'" + c.profile + "' is not a profile in 'profiles'");
    if (!std::isfinite(c.position_m + c.width_m)) continue;
    extents.push_back({"cam " + c.name, p, c.position_m - 0.5 * c.width_m,
                       c.position_m + 0.5 * c.width_m});
    if (length > 0) check_on_shaft(extents.back(), length, m, d);
  }
  check_unique_names(journal_names, "journal", m, d);
  check_unique_names(cam_names, "cam", m, d);
  check_overlaps(extents, m, d);

  for (const auto& [name, table] : e.profiles) {
    bool used = false;
    for (const auto& c : e.cams) used = used || c.profile == name;
    if (!used && !e.cams.empty())
      d.warning(m.of("profiles." + name), "profiles." + name, "no cam uses this profile");
  }

  // Lift tables, then each cam's radius of curvature with its own base circle.
  std::map<std::string, CamProfile> profiles;
  for (const auto& [name, table] : e.profiles) {
    if (!check_lift_table(name, table, m, d)) continue;
    try {
      profiles.emplace(name, CamProfile(table));
    } catch (const std::exception& ex) {
      d.error(m.of("profiles." + name), "profiles." + name, ex.what());
    }
  }
  for (std::size_t i = 0; i < e.cams.size(); ++i) {
    const auto& c = e.cams[i];
    const auto it = profiles.find(c.profile);
    if (it == profiles.end() || !std::isfinite(c.base_circle_radius_m)) continue;
    const auto lowest = it->second.min_lift_plus_pseudo_accel();
    const double rho_min = c.base_circle_radius_m + lowest.value;
    if (!(rho_min > 0.0)) {
      const std::string p = idx("cams", i);
      d.error(m.of(p), p + ".profile",
              "cam " + c.name + " with profile '" + c.profile + "' is undercut: the radius of "
              "curvature r_b + s + s'' reaches " + fmt(rho_min * 1e3) + " mm at " +
                  fmt(lowest.angle_rad * 180.0 / M_PI) +
                  " deg from the lobe centre (expected > 0 everywhere; raise the base circle "
                  "radius or soften the nose)");
    }
  }

  // Spring coils: the active ones are part of the total. Reported once per source (the
  // defaults, or the override that sets it).
  std::set<std::string> reported;
  for (std::size_t i = 0; i < e.valve_trains.size() && i < e.cams.size(); ++i) {
    const auto& s = e.valve_trains[i].spring;
    if (!std::isfinite(s.active_coils + s.total_coils) || s.total_coils >= s.active_coils) continue;
    const std::string over = "valve_train.overrides." + e.cams[i].name;
    const std::string src = m.at.count(over) ? over : "valve_train.defaults";
    if (!reported.insert(src).second) continue;
    d.error(m.of(src), src + ".spring.total_coils",
            fmt(s.total_coils) + " is below active_coils = " + fmt(s.active_coils) +
                " (expected total coils >= active coils)");
  }

  const auto& lub = e.lubricant;
  if (lub.law == ViscosityTemperatureLaw::Vogel && std::isfinite(lub.vogel_c_K)) {
    const double t_min = std::min(lub.temperature_K, lub.reference_temperature_K);
    if (!(t_min > lub.vogel_c_K))
      d.error(m.of("lubricant.temperature_law"), "lubricant.temperature_law.c_K",
              fmt(lub.vogel_c_K) + " K is not below the oil and reference temperatures (the "
              "Vogel law needs T > c_K)");
  }
}

}  // namespace valvetrain_hil::config::detail
