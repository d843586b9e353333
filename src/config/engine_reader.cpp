#include "engine_reader.h"

#include "valvetrain_hil/model/names.h"

#include <cmath>
#include <set>

namespace valvetrain_hil::config::detail {

namespace {
using namespace valvetrain_hil::model;

std::string indexed(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

Material read_material(const YAML::Node& n, const std::string& path, Diagnostics& d) {
  MapReader r(n, path, d);
  Material m;
  m.youngs_modulus_Pa = r.number("youngs_modulus_Pa", positive());
  m.shear_modulus_Pa = r.number("shear_modulus_Pa", positive());
  m.density_kg_m3 = r.number("density_kg_m3", positive());
  r.finish();
  return m;
}

void read_segments(const YAML::Node& n, const std::string& path, Diagnostics& d,
                   SourceMarks& marks, CamshaftParameters& shaft) {
  if (!n.IsDefined()) return;
  if (!n.IsSequence() || n.size() == 0) {
    d.error(n.Mark(), path, "expected a non-empty list of shaft segments");
    return;
  }
  std::size_t i = 0;
  for (const auto& item : n) {
    const std::string p = indexed(path, i++);
    marks.at[p] = item.Mark();
    MapReader r(item, p, d);
    ShaftSegment s;
    s.from_m = r.number("from_m", non_negative());
    s.to_m = r.number("to_m", positive());
    s.outer_diameter_m = r.number("outer_diameter_m", positive());
    s.inner_diameter_m = r.number_or("inner_diameter_m", non_negative(), 0.0);
    r.finish();
    shaft.segments.push_back(s);
  }
}

void read_journals(const YAML::Node& n, const std::string& path, Diagnostics& d,
                   SourceMarks& marks, CamshaftParameters& shaft) {
  if (!n.IsDefined()) return;
  if (!n.IsSequence()) {
    d.error(n.Mark(), path, "expected a list of journals (may be empty: [])");
    return;
  }
  if (n.size() == 0)
    d.warning(n.Mark(), path, "no journals: the shaft is free (used to validate the FE model)");
  std::size_t i = 0;
  for (const auto& item : n) {
    const std::string p = indexed(path, i++);
    marks.at[p] = item.Mark();
    MapReader r(item, p, d);
    Journal j;
    j.name = r.string("name");
    j.position_m = r.number("position_m", non_negative());
    j.width_m = r.number("width_m", positive());
    j.stiffness_y_N_m = r.number("stiffness_y_N_m", positive());
    j.stiffness_z_N_m = r.number("stiffness_z_N_m", positive());
    j.damping_y_Ns_m = r.number("damping_y_Ns_m", non_negative());
    j.damping_z_Ns_m = r.number("damping_z_Ns_m", non_negative());
    r.finish();
    shaft.journals.push_back(j);
  }
}

DriveEnd read_drive(const YAML::Node& n, const std::string& path, Diagnostics& d) {
  MapReader r(n, path, d);
  DriveEnd drive;
  const std::string type = r.choice("type", {"prescribed_speed", "compliant"});
  if (type == "compliant") {
    drive.type = DriveType::Compliant;
    drive.stiffness_Nm_rad = r.number("stiffness_Nm_rad", positive());
    drive.damping_Nms_rad = r.number("damping_Nms_rad", non_negative());
    drive.inertia_kg_m2 = r.number("inertia_kg_m2", positive());
  }
  r.finish();
  return drive;
}

CamshaftParameters read_camshaft(const YAML::Node& n, Diagnostics& d, SourceMarks& marks) {
  MapReader r(n, "camshaft", d);
  CamshaftParameters s;
  s.material = read_material(r.child("material"), r.path_of("material"), d);
  read_segments(r.child("segments"), r.path_of("segments"), d, marks, s);
  s.max_element_length_m = r.number("max_element_length_m", positive());
  if (r.has("max_element_length_m")) marks.at["camshaft.max_element_length_m"] = n["max_element_length_m"].Mark();
  {
    MapReader damping(r.child("damping"), r.path_of("damping"), d);
    s.rayleigh_mass_1_s = damping.number("rayleigh_mass_1_s", non_negative());
    s.rayleigh_stiffness_s = damping.number("rayleigh_stiffness_s", non_negative());
    damping.finish();
  }
  read_journals(r.child("journals"), r.path_of("journals"), d, marks, s);
  s.drive = read_drive(r.child("drive"), r.path_of("drive"), d);
  r.finish();
  return s;
}

std::map<std::string, LiftTable> read_profiles(const YAML::Node& n, Diagnostics& d,
                                               SourceMarks& marks) {
  std::map<std::string, LiftTable> out;
  if (!n.IsDefined()) return out;
  if (!n.IsMap() || n.size() == 0) {
    d.error(n.Mark(), "profiles", "expected a map from profile name to lift table");
    return out;
  }
  MapReader all(n, "profiles", d);  // duplicate-name check
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) continue;
    const std::string name = kv.first.Scalar();
    const std::string p = "profiles." + name;
    all.child(name);
    marks.at[p] = kv.second.Mark();
    MapReader r(kv.second, p, d);
    LiftTable t;
    t.smoothing_lambda_rad4 = r.number("smoothing_lambda_rad4", non_negative());
    t.angle_rad = r.number_list("angle_rad", any_finite());
    t.lift_m = r.number_list("lift_m", any_finite());
    if (r.has("angle_rad")) marks.at[p + ".angle_rad"] = kv.second["angle_rad"].Mark();
    if (r.has("lift_m")) marks.at[p + ".lift_m"] = kv.second["lift_m"].Mark();
    r.finish();
    out[name] = std::move(t);
  }
  all.finish();
  return out;
}

struct CamDefaults {
  double base_circle_radius_m = NAN;
  double width_m = NAN;
  double tappet_axis_angle_rad = NAN;
};

CamDefaults read_cam_defaults(const YAML::Node& n, Diagnostics& d) {
  MapReader r(n, "cam_defaults", d);
  CamDefaults c;
  c.base_circle_radius_m = r.number("base_circle_radius_m", positive());
  c.width_m = r.number("width_m", positive());
  c.tappet_axis_angle_rad = r.number("tappet_axis_angle_rad", any_finite());
  r.finish();
  return c;
}

std::vector<CamParameters> read_cams(const YAML::Node& n, const CamDefaults& def, Diagnostics& d,
                                     SourceMarks& marks) {
  std::vector<CamParameters> cams;
  if (!n.IsDefined()) return cams;
  if (!n.IsSequence()) {
    d.error(n.Mark(), "cams", "expected a list of cams (may be empty: [])");
    return cams;
  }
  if (n.size() == 0) d.warning(n.Mark(), "cams", "no cams: a bare shaft (used to validate the FE model)");
  std::size_t i = 0;
  for (const auto& item : n) {
    const std::string p = indexed("cams", i++);
    marks.at[p] = item.Mark();
    MapReader r(item, p, d);
    CamParameters c;
    c.name = r.string("name");
    if (!c.name.empty() && !is_valid_display_name(c.name))
      d.error(item["name"].Mark(), r.path_of("name"),
              "'" + c.name + "' is not a usable name (expected a letter, then letters, digits, "
              "'.' or '_', at most 32 characters, e.g. In.1)");
    c.cylinder = r.integer("cylinder", 1, 64);
    c.kind = r.choice("kind", {"inlet", "exhaust"}) == "exhaust" ? ValveKind::Exhaust
                                                                 : ValveKind::Inlet;
    c.position_m = r.number("position_m", non_negative());
    c.base_circle_radius_m = r.number_or("base_circle_radius_m", positive(), def.base_circle_radius_m);
    c.width_m = r.number_or("width_m", positive(), def.width_m);
    c.tappet_axis_angle_rad = r.number_or("tappet_axis_angle_rad", any_finite(), def.tappet_axis_angle_rad);
    c.profile = r.string("profile");
    r.finish();
    cams.push_back(c);
  }
  return cams;
}

/// Reads one valve-train parameter set. With `base`, every key is optional and falls back to
/// the base value (overrides); without, every key is required (defaults).
ValveTrainParameters read_valve_train(const YAML::Node& n, const std::string& path,
                                      const ValveTrainParameters* base, Diagnostics& d) {
  ValveTrainParameters v = base ? *base : ValveTrainParameters{};
  MapReader r(n, path, d);
  auto num = [&](MapReader& m, const char* key, const Range& range, double& field) {
    field = base ? m.number_or(key, range, field) : m.number(key, range);
  };
  auto group = [&](const char* key, auto&& body) {
    const YAML::Node g = r.child(key, base == nullptr);
    if (base && !g.IsDefined()) return;
    MapReader m(g, r.path_of(key), d);
    body(m);
    m.finish();
  };
  group("tappet", [&](MapReader& m) { num(m, "mass_kg", positive(), v.tappet.mass_kg); });
  group("pushrod", [&](MapReader& m) {
    num(m, "mass_kg", positive(), v.pushrod.mass_kg);
    num(m, "stiffness_N_m", positive(), v.pushrod.stiffness_N_m);
    num(m, "damping_ratio", damping_ratio(), v.pushrod.damping_ratio);
  });
  group("rocker", [&](MapReader& m) {
    num(m, "inertia_kg_m2", positive(), v.rocker.inertia_kg_m2);
    num(m, "ratio", positive(), v.rocker.ratio);
    num(m, "pushrod_arm_m", positive(), v.rocker.pushrod_arm_m);
    num(m, "mass_kg", positive(), v.rocker.mass_kg);
    num(m, "pedestal_stiffness_N_m", positive(), v.rocker.pedestal_stiffness_N_m);
    num(m, "damping_ratio", damping_ratio(), v.rocker.damping_ratio);
    num(m, "return_preload_N", non_negative(), v.rocker.return_preload_N);
  });
  group("valve", [&](MapReader& m) {
    num(m, "upper_mass_kg", positive(), v.valve.upper_mass_kg);
    num(m, "lower_mass_kg", positive(), v.valve.lower_mass_kg);
    num(m, "stem_stiffness_N_m", positive(), v.valve.stem_stiffness_N_m);
    num(m, "damping_ratio", damping_ratio(), v.valve.damping_ratio);
  });
  group("spring", [&](MapReader& m) {
    num(m, "rate_N_m", positive(), v.spring.rate_N_m);
    num(m, "mass_kg", positive(), v.spring.mass_kg);
    num(m, "active_coils", positive(), v.spring.active_coils);
    num(m, "total_coils", positive(), v.spring.total_coils);
    num(m, "preload_N", positive(), v.spring.preload_N);
    v.spring.elements = base ? m.integer_or("elements", 2, 400, v.spring.elements)
                             : m.integer("elements", 2, 400);
    num(m, "damping_ratio", damping_ratio(), v.spring.damping_ratio);
  });
  group("contacts", [&](MapReader& m) {
    num(m, "cam_tappet_stiffness_N_m", positive(), v.contacts.cam_tappet_stiffness_N_m);
    num(m, "tappet_pushrod_stiffness_N_m", positive(), v.contacts.tappet_pushrod_stiffness_N_m);
    num(m, "pushrod_rocker_stiffness_N_m", positive(), v.contacts.pushrod_rocker_stiffness_N_m);
    num(m, "rocker_valve_stiffness_N_m", positive(), v.contacts.rocker_valve_stiffness_N_m);
    num(m, "valve_seat_stiffness_N_m", positive(), v.contacts.valve_seat_stiffness_N_m);
    num(m, "damping_ratio", damping_ratio(), v.contacts.damping_ratio);
  });
  num(r, "lash_m", non_negative(), v.lash_m);
  r.finish();
  return v;
}

void read_valve_trains(const YAML::Node& n, EngineParameters& e, Diagnostics& d,
                       SourceMarks& marks) {
  MapReader r(n, "valve_train", d);
  if (r.has("defaults")) marks.at["valve_train.defaults"] = n["defaults"].Mark();
  const ValveTrainParameters defaults =
      read_valve_train(r.child("defaults"), r.path_of("defaults"), nullptr, d);
  e.valve_trains.assign(e.cams.size(), defaults);
  const YAML::Node overrides = r.child("overrides", false);
  if (overrides.IsDefined() && !overrides.IsNull()) {
    MapReader o(overrides, r.path_of("overrides"), d);
    if (o.is_map()) {
      for (const auto& kv : overrides) {
        if (!kv.first.IsScalar()) continue;
        const std::string cam = kv.first.Scalar();
        const std::string p = o.path_of(cam);
        o.child(cam);
        std::size_t idx = e.cams.size();
        for (std::size_t i = 0; i < e.cams.size(); ++i)
          if (e.cams[i].name == cam) idx = i;
        if (idx == e.cams.size()) {
          d.error(kv.first.Mark(), p, "no cam of this name (overrides name a cam in 'cams')");
          continue;
        }
        marks.at[p] = kv.second.Mark();
        e.valve_trains[idx] = read_valve_train(kv.second, p, &defaults, d);
      }
      o.finish();
    }
  }
  r.finish();
}

LubricantParameters read_lubricant(const YAML::Node& n, Diagnostics& d, SourceMarks& marks) {
  MapReader r(n, "lubricant", d);
  LubricantParameters l;
  l.viscosity_Pa_s = r.number("viscosity_Pa_s", positive());
  l.reference_temperature_K = r.number("reference_temperature_K", positive());
  {
    const YAML::Node lawn = r.child("temperature_law");
    marks.at["lubricant.temperature_law"] = lawn.Mark();
    MapReader law(lawn, r.path_of("temperature_law"), d);
    const std::string type = law.choice("type", {"reynolds", "vogel"});
    if (type == "vogel") {
      l.law = ViscosityTemperatureLaw::Vogel;
      l.vogel_b_K = law.number("b_K", positive());
      l.vogel_c_K = law.number("c_K", any_finite());
    } else if (type == "reynolds") {
      l.law = ViscosityTemperatureLaw::Reynolds;
      l.reynolds_beta_1_K = law.number("beta_1_K", non_negative());
    }
    law.finish();
  }
  l.pressure_viscosity_1_Pa = r.number("pressure_viscosity_1_Pa", positive());
  l.temperature_K = r.number("temperature_K", positive());
  l.limiting_shear_stress_Pa = r.number("limiting_shear_stress_Pa", positive());
  r.finish();
  return l;
}

SurfaceParameters read_surfaces(const YAML::Node& n, Diagnostics& d) {
  MapReader r(n, "surfaces", d);
  SurfaceParameters s;
  const Range poisson = open_interval(-1.0, 0.5, "a Poisson ratio in (-1, 0.5)");
  {
    MapReader cam(r.child("cam"), r.path_of("cam"), d);
    s.cam_youngs_modulus_Pa = cam.number("youngs_modulus_Pa", positive());
    s.cam_poisson_ratio = cam.number("poisson_ratio", poisson);
    cam.finish();
  }
  {
    MapReader tap(r.child("tappet"), r.path_of("tappet"), d);
    s.tappet_youngs_modulus_Pa = tap.number("youngs_modulus_Pa", positive());
    s.tappet_poisson_ratio = tap.number("poisson_ratio", poisson);
    tap.finish();
  }
  s.composite_roughness_m = r.number("composite_roughness_m", positive());
  s.boundary_friction_coefficient = r.number("boundary_friction_coefficient", non_negative());
  {
    MapReader a(r.child("asperity"), r.path_of("asperity"), d);
    s.asperity_eta_beta_sigma = a.number("eta_beta_sigma", positive());
    s.asperity_sigma_over_beta = a.number("sigma_over_beta", positive());
    a.finish();
  }
  r.finish();
  return s;
}

std::vector<std::string> read_active(const YAML::Node& n, const EngineParameters& e,
                                     Diagnostics& d) {
  std::vector<std::string> out;
  if (!n.IsDefined()) return out;
  if (n.IsScalar() && n.Scalar() == "all") {
    for (const auto& c : e.cams) out.push_back(c.name);
    return out;
  }
  if (!n.IsSequence()) {
    d.error(n.Mark(), "active_elements", "expected 'all' or a list of cam names");
    return out;
  }
  if (n.size() == 0)
    d.warning(n.Mark(), "active_elements", "no active elements: the shaft turns unloaded");
  std::set<std::string> seen;
  std::size_t i = 0;
  for (const auto& item : n) {
    const std::string p = indexed("active_elements", i++);
    if (!item.IsScalar()) {
      d.error(item.Mark(), p, "expected a cam name");
      continue;
    }
    const std::string name = item.Scalar();
    bool known = false;
    for (const auto& c : e.cams) known = known || c.name == name;
    if (!known)
      d.error(item.Mark(), p, "'" + name + "' is not a cam in 'cams'");
    else if (!seen.insert(name).second)
      d.error(item.Mark(), p, "'" + name + "' is listed twice");
    else
      out.push_back(name);
  }
  return out;
}

}  // namespace

EngineParameters read_engine(const YAML::Node& root, Diagnostics& d, SourceMarks& marks) {
  EngineParameters e;
  if (!root.IsDefined() || root.IsNull()) {
    d.error(root.Mark(), "", "the file is empty (expected an engine description)");
    return e;
  }
  MapReader top(root, "", d);
  if (!top.is_map()) return e;
  top.integer("schema_version", 1, 1);
  {
    MapReader engine(top.child("engine"), "engine", d);
    e.name = engine.string("name");
    e.rated_cam_speed_rad_s = engine.number("rated_cam_speed_rad_s", positive());
    engine.finish();
  }
  {
    const YAML::Node pn = top.child("phasing");
    MapReader ph(pn, "phasing", d);
    const YAML::Node fo = ph.child("firing_order");
    marks.at["phasing.firing_order"] = fo.Mark();
    if (fo.IsDefined()) {
      if (!fo.IsSequence() || fo.size() == 0) {
        d.error(fo.Mark(), "phasing.firing_order", "expected a list of cylinder numbers, e.g. [1, 3, 4, 2]");
      } else {
        for (const auto& c : fo) {
          int v = 0;
          if (!c.IsScalar() || !YAML::convert<int>::decode(c, v))
            d.error(c.Mark(), "phasing.firing_order", "expected cylinder numbers (integers)");
          e.phasing.firing_order.push_back(v);
        }
      }
    }
    e.phasing.inlet_lobe_centre_rad = ph.number("inlet_lobe_centre_rad", any_finite());
    e.phasing.exhaust_lobe_centre_rad = ph.number("exhaust_lobe_centre_rad", any_finite());
    ph.finish();
  }
  e.camshaft = read_camshaft(top.child("camshaft"), d, marks);
  e.profiles = read_profiles(top.child("profiles"), d, marks);
  const CamDefaults defaults = read_cam_defaults(top.child("cam_defaults"), d);
  e.cams = read_cams(top.child("cams"), defaults, d, marks);
  read_valve_trains(top.child("valve_train"), e, d, marks);
  e.lubricant = read_lubricant(top.child("lubricant"), d, marks);
  e.surfaces = read_surfaces(top.child("surfaces"), d);
  e.active_elements = read_active(top.child("active_elements"), e, d);
  top.finish();
  return e;
}

}  // namespace valvetrain_hil::config::detail
