#include "valvetrain_hil/config/sensor_loader.h"

#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/sensors/virtual_sensor.h"
#include "yaml_reader.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

namespace valvetrain_hil::config {

namespace {
using detail::Diagnostics;
using detail::MapReader;
using sensors::Quantity;
using sensors::SensorDynamics;

const std::vector<std::pair<std::string, Quantity>> kQuantities = {
    {"valve_acceleration", Quantity::ValveAcceleration}, {"valve_displacement", Quantity::ValveDisplacement},
    {"pushrod_force", Quantity::PushrodForce},           {"cam_normal_force", Quantity::CamNormalForce},
    {"cam_angular_speed", Quantity::CamAngularSpeed}};
// Asked for by benches, not outputs of this model: said so, rather than "unknown".
const std::vector<std::pair<std::string, std::string>> kNotModelled = {
    {"rocker_acceleration", "the rocker is a lever ratio between pushrod and valve in this model, without a mass of its own to accelerate"},
    {"cylinder_head_acceleration", "the cylinder head is rigid ground in this model"}};

bool is_channel_name(const std::string& s) {
  return !s.empty() && s.size() <= 48 && std::islower(static_cast<unsigned char>(s[0])) &&
         std::all_of(s.begin(), s.end(), [](char c) { return std::islower(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_'; });
}

SensorDynamics read_dynamics(const YAML::Node& n, const std::string& path, Diagnostics& d) {
  SensorDynamics dyn;
  MapReader r(n, path, d);
  if (!r.is_map()) return dyn;
  const std::string type = r.choice("type", {"ideal", "resonance", "lowpass"});
  if (type == "resonance") {
    dyn.kind = SensorDynamics::Kind::Resonance;
    dyn.natural_hz = r.number("natural_hz", detail::positive());
    dyn.damping_ratio = r.number("damping_ratio", detail::Range{0.0, 1.0, true, false, "a damping ratio in (0, 1]"});
  } else if (type == "lowpass") {
    dyn.kind = SensorDynamics::Kind::LowPass;
    dyn.order = r.integer("order", 1, 8);
    dyn.corner_hz = r.number("corner_hz", detail::positive());
  }
  r.finish();
  return dyn;
}
}  // namespace

std::vector<sensors::VirtualSensorParameters> load_sensors_text(const std::string& text, const std::string& label,
                                                                const std::vector<std::string>& elements,
                                                                double sample_rate_hz) {
  Diagnostics diag(label);
  std::vector<sensors::VirtualSensorParameters> out;
  const YAML::Node root = detail::parse_document(text, diag);
  try {
    MapReader top(root, "", diag);
    if (top.is_map()) {
      top.integer("schema_version", 1, 1);
      const YAML::Node list = top.child("sensors");
      if (list.IsDefined() && (!list.IsSequence() || list.size() == 0))
        diag.error(list.Mark(), "sensors", "expected a list of sensors (at least one)");
      std::set<std::string> names;
      int can_channels = 0;
      std::size_t i = 0;
      for (const auto& item : list.IsSequence() ? list : YAML::Node()) {
        const std::string p = "sensors[" + std::to_string(i++) + "]";
        MapReader r(item, p, diag);
        if (!r.is_map()) continue;
        sensors::VirtualSensorParameters s;
        s.name = r.string("name");
        if (!s.name.empty() && !is_channel_name(s.name))
          diag.error(item["name"].Mark(), r.path_of("name"),
                     "'" + s.name + "' is not a channel name (expected lower case, digits and '_', e.g. valve_accel_in_2)");
        if (!s.name.empty() && !names.insert(s.name).second)
          diag.error(item["name"].Mark(), r.path_of("name"), "a second sensor named '" + s.name + "'");
        const YAML::Node q = item["quantity"];
        const std::string quantity = q.IsScalar() ? q.Scalar() : "";
        const auto nm = std::find_if(kNotModelled.begin(), kNotModelled.end(), [&](const auto& e) { return e.first == quantity; });
        if (nm != kNotModelled.end()) {
          r.child("quantity");
          diag.error(q.Mark(), r.path_of("quantity"), "'" + quantity + "' is not modelled: " + nm->second);
        } else {
          std::vector<std::string> choices;
          for (const auto& [k, v] : kQuantities) choices.push_back(k);
          const std::string chosen = r.choice("quantity", choices);
          for (const auto& [k, v] : kQuantities)
            if (k == chosen) s.quantity = v;
        }
        s.element = r.string("element");
        if (!s.element.empty() && std::find(elements.begin(), elements.end(), s.element) == elements.end()) {
          std::string known;
          for (const auto& e : elements) known += (known.empty() ? "" : ", ") + e;
          diag.error(item["element"].Mark(), r.path_of("element"),
                     "'" + s.element + "' is not an element the run drives (" + known + ")");
        }
        s.dynamics = read_dynamics(r.child("dynamics"), r.path_of("dynamics"), diag);
        s.sensitivity = r.number("sensitivity", detail::any_finite());
        if (s.sensitivity == 0.0) diag.error(item["sensitivity"].Mark(), r.path_of("sensitivity"), "0: the sensor would read nothing");
        s.unit = r.string("unit");
        s.noise_rms = r.number_or("noise_rms", detail::non_negative(), 0.0);
        s.seed = static_cast<std::uint64_t>(r.integer_or("seed", 0, 2147483647, 1));
        if (r.has("range")) {
          const auto range = r.number_list("range", detail::any_finite());
          if (range.size() != 2 || !(range[0] < range[1]))
            diag.error(item["range"].Mark(), r.path_of("range"), "expected [min, max] with min < max (output units)");
          else {
            s.range_min = range[0];
            s.range_max = range[1];
          }
        }
        s.latency_s = r.number_or("latency_s", detail::non_negative(), 0.0);
        s.output_rate_hz = r.number("output_rate_hz", detail::positive());
        s.on_can = r.boolean_or("can", false);
        if (s.on_can && ++can_channels > sensors::kMaxCanSensors)
          diag.error(item["can"].Mark(), r.path_of("can"),
                     "more than " + std::to_string(sensors::kMaxCanSensors) + " channels on CAN (frames vt_sensor_0..3 of the DBC)");
        r.finish();
        if (diag.errors().empty()) {
          try {  // what needs the sample rate: the chain says
            sensors::VirtualSensor check(s, sample_rate_hz, 0);
          } catch (const std::invalid_argument& e) {
            diag.error(item.Mark(), p, e.what());
          }
        }
        out.push_back(s);
      }
      top.finish();
    }
  } catch (const YAML::Exception& ex) {
    diag.error(ex.mark, "", std::string("unreadable YAML node: ") + ex.msg);
  }
  if (!diag.errors().empty()) throw ConfigError(diag.errors());
  return out;
}

std::vector<sensors::VirtualSensorParameters> load_sensors_file(const std::string& path,
                                                                const std::vector<std::string>& elements,
                                                                double sample_rate_hz) {
  return load_sensors_text(detail::read_config_text(path), path, elements, sample_rate_hz);
}

}  // namespace valvetrain_hil::config
