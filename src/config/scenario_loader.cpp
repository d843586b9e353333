#include "valvetrain_hil/config/scenario.h"

#include "yaml_reader.h"

#include <algorithm>

namespace valvetrain_hil::config {

namespace {
using detail::Diagnostics;
using detail::MapReader;

// Each action names one of these (and nothing else besides its time and the fault's options).
const std::vector<std::string> kActionKeys = {"speed_rpm", "ramp_to_rpm", "oil_temperature_C", "pause_s",
                                              "reset",     "deactivate",  "activate",          "fault"};
const std::vector<std::string> kFaultOptions = {"frame", "for_s", "for_cycles", "rate", "once",
                                                "delay_ms", "length", "load", "filler_id"};

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::vector<std::string> element_list(MapReader& r, const std::string& key, const std::vector<std::string>& known,
                                      Diagnostics& d) {
  std::vector<std::string> out;
  const YAML::Node n = r.child(key);
  if (!n.IsSequence() || n.size() == 0) {
    d.error(n.Mark(), r.path_of(key), "expected a list of element names, e.g. [Ex.2]");
    return out;
  }
  for (const auto& e : n) {
    const std::string name = e.IsScalar() ? e.Scalar() : "";
    if (std::find(known.begin(), known.end(), name) == known.end())
      d.error(e.Mark(), r.path_of(key), "'" + name + "' is not an element of the engine (" + joined(known) + ")");
    else
      out.push_back(name);
  }
  return out;
}

void read_fault(MapReader& r, const YAML::Node& item, ScenarioAction& a, Diagnostics& d) {
  OutputFaultSpec& f = a.fault;
  const std::string kind = r.choice("fault", output_fault_names());
  for (std::size_t i = 0; i < output_fault_names().size(); ++i)
    if (output_fault_names()[i] == kind) f.kind = static_cast<OutputFaultKind>(i);
  if (r.has("frame")) f.frame = r.string("frame");
  if (r.has("for_s") && r.has("for_cycles"))
    d.error(item["for_cycles"].Mark(), r.path_of("for_cycles"), "give for_s or for_cycles, not both");
  if (r.has("for_s")) f.duration = {r.number("for_s", detail::positive()), false};
  if (r.has("for_cycles")) f.duration = {r.number("for_cycles", detail::positive()), true};
  f.rate = r.number_or("rate", detail::Range{0.0, 1.0, true, false, "a share of the frames in (0, 1]"}, 1.0);
  f.once = r.boolean_or("once", false);
  const bool delay = f.kind == OutputFaultKind::Delay, length = f.kind == OutputFaultKind::WrongLength,
             load = f.kind == OutputFaultKind::BusLoad;
  const auto only_for = [&](const char* key, bool allowed, const char* kind_name) {
    if (r.has(key) && !allowed)
      d.error(item[key].Mark(), r.path_of(key), std::string("only a ") + kind_name + " fault takes " + key);
  };
  only_for("delay_ms", delay, "delay");
  only_for("length", length, "wrong_length");
  only_for("load", load, "bus_load");
  only_for("filler_id", load, "bus_load");
  if (delay) f.delay_s = 1e-3 * r.number("delay_ms", detail::positive());
  if (length && r.has("length")) f.length = r.integer("length", 0, 64);
  if (load) {
    f.load = r.number("load", detail::open_interval(0.0, 1.0, "a share of the bus in (0, 1)"));
    if (r.has("filler_id")) f.filler_id = static_cast<std::uint32_t>(r.integer("filler_id", 1, 0x7FF));
  }
  if (f.kind == OutputFaultKind::Silence || load)
    for (const char* key : {"frame", "rate", "once"}) only_for(key, false, "frame-selecting (not silence / bus_load)");
}
}  // namespace

const char* to_string(OutputFaultKind k) {
  return output_fault_names()[static_cast<std::size_t>(k)].c_str();
}

const std::vector<std::string>& output_fault_names() {
  static const std::vector<std::string> names = {"heartbeat_stop", "freeze_counter", "bad_crc",  "delay",
                                                 "drop",           "wrong_length",   "bus_load", "silence"};
  return names;
}

Scenario load_scenario_text(const std::string& text, const std::string& label,
                            const std::vector<std::string>& engine_elements) {
  Diagnostics diag(label);
  Scenario out;
  out.file = label;
  const YAML::Node root = detail::parse_document(text, diag);
  try {
    MapReader top(root, "", diag);
    if (top.is_map()) {
      top.integer("schema_version", 1, 1);
      out.name = top.has("name") ? top.string("name") : label;
      out.seed = static_cast<std::uint64_t>(top.integer_or("seed", 0, 2147483647, 0));
      if (top.has("elements")) out.elements = element_list(top, "elements", engine_elements, diag);
      if (top.has("end_s")) out.end_s = top.number("end_s", detail::positive());
      const YAML::Node list = top.child("actions");
      if (list.IsDefined() && (!list.IsSequence() || list.size() == 0))
        diag.error(list.Mark(), "actions", "expected a list of actions (at least one)");
      std::size_t i = 0;
      for (const auto& item : list.IsSequence() ? list : YAML::Node()) {
        const std::string p = "actions[" + std::to_string(i++) + "]";
        MapReader r(item, p, diag);
        if (!r.is_map()) continue;
        ScenarioAction a;
        a.where = label + ":" + std::to_string(item.Mark().line + 1);
        if (r.has("at_s") == r.has("at_cycle"))
          diag.error(item.Mark(), p, "give the time of the action: at_s (model time) or at_cycle (cam revolutions), one of them");
        else if (r.has("at_s"))
          a.at = {r.number("at_s", detail::non_negative()), false};
        else
          a.at = {r.number("at_cycle", detail::non_negative()), true};
        std::vector<std::string> given;
        for (const auto& k : kActionKeys)
          if (r.has(k)) given.push_back(k);
        if (given.size() != 1) {
          diag.error(item.Mark(), p,
                     (given.empty() ? std::string("no action") : "more than one action (" + joined(given) + ")") +
                         ": expected one of " + joined(kActionKeys));
          r.finish(kActionKeys);
          continue;
        }
        const std::string& key = given[0];
        const double rpm = M_PI / 30.0;
        if (key == "speed_rpm") {
          a.kind = ScenarioActionKind::Speed;
          a.speed_rad_s = rpm * r.number("speed_rpm", detail::non_negative());
        } else if (key == "ramp_to_rpm") {
          a.kind = ScenarioActionKind::Ramp;
          a.speed_rad_s = rpm * r.number("ramp_to_rpm", detail::non_negative());
          a.ramp_rad_s2 = rpm * r.number("ramp_rpm_per_s", detail::positive());
        } else if (key == "oil_temperature_C") {
          a.kind = ScenarioActionKind::OilTemperature;
          a.temperature_K = 273.15 + r.number("oil_temperature_C", detail::open_interval(-40.0, 200.0, "an oil temperature in (-40, 200) C"));
        } else if (key == "pause_s") {
          a.kind = ScenarioActionKind::Pause;
          a.pause_s = r.number("pause_s", detail::open_interval(0.0, 3600.0, "a pause in (0, 3600) s"));
        } else if (key == "reset") {
          a.kind = ScenarioActionKind::Reset;
          const YAML::Node n = r.child("reset");
          if (!n.IsScalar() || n.Scalar() != "true") diag.error(n.Mark(), r.path_of("reset"), "expected true");
        } else if (key == "deactivate" || key == "activate") {
          a.kind = key == "deactivate" ? ScenarioActionKind::Deactivate : ScenarioActionKind::Activate;
          a.elements = element_list(r, key, engine_elements, diag);
        } else {
          a.kind = ScenarioActionKind::Fault;
          read_fault(r, item, a, diag);
        }
        r.finish(a.kind == ScenarioActionKind::Fault ? kFaultOptions : std::vector<std::string>{});
        out.actions.push_back(a);
      }
      top.finish();
    }
  } catch (const YAML::Exception& ex) {
    diag.error(ex.mark, "", std::string("unreadable YAML node: ") + ex.msg);
  }
  if (!diag.errors().empty()) throw ConfigError(diag.errors());
  return out;
}

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& engine_elements) {
  return load_scenario_text(detail::read_config_text(path), path, engine_elements);
}

}  // namespace valvetrain_hil::config
