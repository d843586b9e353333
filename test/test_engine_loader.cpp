// Engine configuration loader: the shipped file loads and derives its phases; every class of
// bad input is rejected with a message naming the key path and the problem.
#include "valvetrain_hil/config/engine_loader.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

using namespace valvetrain_hil;
using config::ConfigError;
using config::ConfigMessage;

namespace {
const std::string kShipped = std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml";

std::string shipped_text() {
  std::ifstream in(kShipped);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string emit(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

/// Loads `text` expecting failure; returns the messages.
std::vector<ConfigMessage> errors_of(const std::string& text) {
  try {
    config::load_engine_text(text, "bad.yaml");
  } catch (const ConfigError& e) {
    return e.messages();
  }
  ADD_FAILURE() << "configuration was accepted";
  return {};
}

/// Mutates the shipped document, loads it, and expects an error at `path` containing `what`.
void expect_error(const std::function<void(YAML::Node&)>& mutate, const std::string& path,
                  const std::string& what) {
  YAML::Node root = YAML::Load(shipped_text());
  mutate(root);
  const auto msgs = errors_of(emit(root));
  bool found = false;
  std::string all;
  for (const auto& m : msgs) {
    all += m.format() + "\n";
    if (m.key_path == path && m.text.find(what) != std::string::npos) {
      found = true;
      EXPECT_EQ(m.file, "bad.yaml");
      EXPECT_GT(m.line, 0) << m.format();
    }
  }
  EXPECT_TRUE(found) << "expected an error at '" << path << "' containing '" << what
                     << "'; got:\n" << all;
}

double deg(double r) { return r * 180.0 / M_PI; }
}  // namespace

TEST(EngineLoader, ShippedConfigurationLoads) {
  const auto loaded = config::load_engine_file(kShipped);
  const auto& e = loaded.engine;
  EXPECT_TRUE(loaded.warnings.empty());
  EXPECT_EQ(loaded.content_sha256.size(), 64u);
  ASSERT_EQ(e.cams.size(), 8u);
  ASSERT_EQ(e.valve_trains.size(), 8u);
  EXPECT_EQ(e.active_elements.size(), 8u);
  EXPECT_EQ(e.camshaft.journals.size(), 3u);
  EXPECT_NEAR(e.camshaft.length_m(), 0.55, 1e-12);
  EXPECT_NEAR(e.rated_cam_speed_rad_s * 30.0 / M_PI, 1100.0, 1e-3);
  // Phases derived from 1-3-4-2 and the lobe centres (230 deg inlet, 127.5 deg exhaust):
  // In.2 (cylinder 2 fires at 270 deg) -> 500 - 360 = 140 deg; Ex.3 (90 deg) -> 217.5 deg.
  EXPECT_NEAR(deg(e.cams[2].lobe_centre_cam_angle_rad), 140.0, 1e-5);
  EXPECT_NEAR(deg(e.cams[5].lobe_centre_cam_angle_rad), 217.5, 1e-5);
  EXPECT_EQ(e.profiles.size(), 2u);
  EXPECT_EQ(e.profiles.at("inlet").angle_rad.size(), 721u);
}

TEST(EngineLoader, OverridesApplyToOneElementOnly) {
  YAML::Node root = YAML::Load(shipped_text());
  root["valve_train"]["overrides"]["Ex.1"]["spring"]["preload_N"] = 380.0;
  const auto e = config::load_engine_text(emit(root), "x.yaml").engine;
  EXPECT_DOUBLE_EQ(e.valve_trains[1].spring.preload_N, 380.0);
  EXPECT_DOUBLE_EQ(e.valve_trains[1].spring.rate_N_m, 35000.0);  // not overridden: default
  EXPECT_DOUBLE_EQ(e.valve_trains[0].spring.preload_N, 350.0);
}

TEST(EngineLoader, EmptyCamsAndJournalsAreAcceptedWithWarnings) {
  YAML::Node root = YAML::Load(shipped_text());
  root["cams"] = YAML::Load("[]");
  root["camshaft"]["journals"] = YAML::Load("[]");
  const auto loaded = config::load_engine_text(emit(root), "bare.yaml");
  EXPECT_TRUE(loaded.engine.cams.empty());
  ASSERT_EQ(loaded.warnings.size(), 2u);
  std::string all = loaded.warnings[0].format() + loaded.warnings[1].format();
  EXPECT_NE(all.find("camshaft.journals"), std::string::npos);
  EXPECT_NE(all.find("cams"), std::string::npos);
}

TEST(EngineLoader, UnknownKey) {
  expect_error([](YAML::Node& r) { r["camshaft"]["colour"] = "red"; }, "camshaft.colour",
               "unknown key");
  expect_error([](YAML::Node& r) { r["cams"][0]["lift"] = 1; }, "cams[0].lift", "unknown key");
}

TEST(EngineLoader, MissingKey) {
  expect_error([](YAML::Node& r) { r["camshaft"].remove("max_element_length_m"); },
               "camshaft.max_element_length_m", "missing required key");
  expect_error([](YAML::Node& r) { r["valve_train"]["defaults"]["spring"].remove("rate_N_m"); },
               "valve_train.defaults.spring.rate_N_m", "missing required key");
}

TEST(EngineLoader, WrongType) {
  expect_error([](YAML::Node& r) { r["valve_train"]["defaults"]["tappet"]["mass_kg"] = "heavy"; },
               "valve_train.defaults.tappet.mass_kg", "is not a number");
  expect_error([](YAML::Node& r) { r["camshaft"]["max_element_length_m"] = YAML::Load("[1, 2]"); },
               "camshaft.max_element_length_m", "found a list");
  expect_error([](YAML::Node& r) { r["cams"][0]["cylinder"] = 1.5; }, "cams[0].cylinder",
               "is not an integer");
  expect_error([](YAML::Node& r) { r["cams"][0]["kind"] = "intake"; }, "cams[0].kind",
               "is not one of: inlet, exhaust");
}

TEST(EngineLoader, NanAndInfinity) {
  expect_error([](YAML::Node& r) { r["lubricant"]["viscosity_Pa_s"] = YAML::Load(".nan"); },
               "lubricant.viscosity_Pa_s", "not finite");
  expect_error([](YAML::Node& r) { r["camshaft"]["journals"][1]["stiffness_y_N_m"] = YAML::Load(".inf"); },
               "camshaft.journals[1].stiffness_y_N_m", "not finite");
}

TEST(EngineLoader, NonPositiveMassesStiffnessesLengthsRadii) {
  expect_error([](YAML::Node& r) { r["valve_train"]["defaults"]["pushrod"]["mass_kg"] = -0.05; },
               "valve_train.defaults.pushrod.mass_kg", "expected a positive number");
  expect_error([](YAML::Node& r) { r["valve_train"]["defaults"]["contacts"]["cam_tappet_stiffness_N_m"] = 0; },
               "valve_train.defaults.contacts.cam_tappet_stiffness_N_m", "expected a positive number");
  expect_error([](YAML::Node& r) { r["camshaft"]["max_element_length_m"] = 0; },
               "camshaft.max_element_length_m", "expected a positive number");
  expect_error([](YAML::Node& r) { r["cams"][3]["base_circle_radius_m"] = -0.018; },
               "cams[3].base_circle_radius_m", "expected a positive number");
  expect_error([](YAML::Node& r) { r["valve_train"]["defaults"]["pushrod"]["damping_ratio"] = 1.5; },
               "valve_train.defaults.pushrod.damping_ratio", "damping ratio in [0, 1)");
}

TEST(EngineLoader, InnerDiameterNotBelowOuter) {
  expect_error([](YAML::Node& r) { r["camshaft"]["segments"][3]["inner_diameter_m"] = 0.032; },
               "camshaft.segments[3].inner_diameter_m", "not below the outer diameter");
}

TEST(EngineLoader, SegmentsNotContiguous) {
  expect_error([](YAML::Node& r) { r["camshaft"]["segments"][2]["from_m"] = 0.06; },
               "camshaft.segments[2].from_m", "gap or overlap");
}

TEST(EngineLoader, CamsAndJournalsOutsideTheShaft) {
  expect_error([](YAML::Node& r) { r["cams"][7]["position_m"] = 0.548; }, "cams[7].position_m",
               "outside the shaft");
  expect_error([](YAML::Node& r) { r["camshaft"]["journals"][0]["position_m"] = 0.005; },
               "camshaft.journals[0].position_m", "outside the shaft");
}

TEST(EngineLoader, Overlaps) {
  expect_error([](YAML::Node& r) { r["cams"][1]["position_m"] = 0.075; }, "cams[1].position_m",
               "overlaps cam In.1");
  expect_error([](YAML::Node& r) { r["cams"][4]["position_m"] = 0.285; }, "cams[4].position_m",
               "overlaps journal J2");
}

TEST(EngineLoader, DuplicateNames) {
  expect_error([](YAML::Node& r) { r["cams"][1]["name"] = "In.1"; }, "cams[1].name",
               "duplicate cam name 'In.1'");
  // Distinct as written, the same once mapped to a graph name.
  expect_error([](YAML::Node& r) { r["cams"][1]["name"] = "in_1"; }, "cams[1].name",
               "graph name 'in_1'");
  expect_error([](YAML::Node& r) { r["camshaft"]["journals"][2]["name"] = "J1"; },
               "camshaft.journals[2].name", "duplicate journal name");
}

TEST(EngineLoader, DuplicateYamlKey) {
  std::string text = shipped_text();
  const std::string line = "  max_element_length_m: 0.02\n";
  text.replace(text.find(line), line.size(), line + line);
  const auto msgs = errors_of(text);
  ASSERT_FALSE(msgs.empty());
  EXPECT_EQ(msgs[0].key_path, "camshaft.max_element_length_m");
  EXPECT_NE(msgs[0].text.find("duplicate key"), std::string::npos);
}

TEST(EngineLoader, LiftTableNotPeriodic) {
  expect_error([](YAML::Node& r) {
    auto lift = r["profiles"]["inlet"]["lift_m"];
    lift[lift.size() - 1] = 1e-4;
  }, "profiles.inlet.lift_m", "not periodic");
  expect_error([](YAML::Node& r) {
    auto a = r["profiles"]["exhaust"]["angle_rad"];
    a[a.size() - 1] = a[a.size() - 1].as<double>() - 0.001;
  }, "profiles.exhaust.angle_rad", "not periodic");
}

TEST(EngineLoader, LiftTableNotIncreasing) {
  expect_error([](YAML::Node& r) {
    auto a = r["profiles"]["inlet"]["angle_rad"];
    const double a10 = a[10].as<double>();
    a[10] = a[11].as<double>();
    a[11] = a10;
  }, "profiles.inlet.angle_rad[11]", "strictly increasing");
}

TEST(EngineLoader, LiftTableLengthsDiffer) {
  expect_error([](YAML::Node& r) { r["profiles"]["inlet"]["lift_m"].push_back(0.0); },
               "profiles.inlet.lift_m", "one lift per angle");
}

TEST(EngineLoader, UndercutCam) {
  expect_error([](YAML::Node& r) { r["cams"][2]["base_circle_radius_m"] = 0.006; },
               "cams[2].profile", "undercut");
}

TEST(EngineLoader, ReferencesToUnknownNames) {
  expect_error([](YAML::Node& r) { r["cams"][0]["profile"] = "sport"; }, "cams[0].profile",
               "not a profile");
  expect_error([](YAML::Node& r) { r["valve_train"]["overrides"]["In.9"]["lash_m"] = 0.3e-3; },
               "valve_train.overrides.In.9", "no cam of this name");
  expect_error([](YAML::Node& r) { r["active_elements"] = YAML::Load("[In.2, In.7]"); },
               "active_elements[1]", "'In.7' is not a cam");
  expect_error([](YAML::Node& r) { r["cams"][0]["cylinder"] = 5; }, "cams[0].cylinder",
               "not in phasing.firing_order");
}

TEST(EngineLoader, FiringOrderNotAPermutation) {
  expect_error([](YAML::Node& r) { r["phasing"]["firing_order"] = YAML::Load("[1, 3, 3, 2]"); },
               "phasing.firing_order", "exactly once");
}

TEST(EngineLoader, VogelLawNeedsTemperatureAboveC) {
  expect_error([](YAML::Node& r) {
    r["lubricant"]["temperature_law"] = YAML::Load("{type: vogel, b_K: 900, c_K: 400}");
  }, "lubricant.temperature_law.c_K", "Vogel");
}

TEST(EngineLoader, SyntaxErrorNamesTheLine) {
  std::string text = shipped_text();
  const std::string needle = "  max_element_length_m: 0.02\n";
  const auto pos = text.find(needle);
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
  text.replace(pos, needle.size(), "  max_element_length_m: [0.02\n");
  const auto msgs = errors_of(text);
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_NE(msgs[0].text.find("YAML syntax"), std::string::npos);
  EXPECT_GE(msgs[0].line, line);
}

TEST(EngineLoader, ErrorsCarryTheLineOfTheValue) {
  std::string text = shipped_text();
  const std::string needle = "  max_element_length_m: 0.02\n";
  const auto pos = text.find(needle);
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
  text.replace(pos, needle.size(), "  max_element_length_m: -0.02\n");
  const auto msgs = errors_of(text);
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0].line, line);
  EXPECT_EQ(msgs[0].column, 25);
  EXPECT_EQ(msgs[0].format(), "bad.yaml:" + std::to_string(line) +
                                  ":25: error: camshaft.max_element_length_m: -0.02 is out of "
                                  "range (expected a positive number)");
}

TEST(EngineLoader, ReportsEveryErrorNotOnlyTheFirst) {
  YAML::Node root = YAML::Load(shipped_text());
  root["valve_train"]["defaults"]["tappet"]["mass_kg"] = -1;
  root["lubricant"]["temperature_K"] = "hot";
  root["surfaces"]["rough"] = 1;
  EXPECT_EQ(errors_of(emit(root)).size(), 3u);
}

TEST(EngineLoader, UnreadableFileNamesTheFile) {
  try {
    config::load_engine_file("/nonexistent/engine.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/engine.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(EngineLoader, EmptyDocumentAndNonMapRoot) {
  EXPECT_NE(errors_of("").at(0).text.find("empty"), std::string::npos);
  EXPECT_NE(errors_of("[1, 2]").at(0).text.find("expected a map"), std::string::npos);
}

TEST(EngineLoader, DeepNestingIsAnErrorNotACrash) {
  const std::string deep = "schema_version: " + std::string(20000, '[') + std::string(20000, ']');
  const auto msgs = errors_of(deep);
  ASSERT_FALSE(msgs.empty());
}

TEST(EngineLoader, ValuesThatWouldBreakTheModelLater) {
  expect_error([](YAML::Node& r) { r["valve_train"]["defaults"]["spring"]["elements"] = 1; },
               "valve_train.defaults.spring.elements", "expected an integer in [2, 400]");
  expect_error([](YAML::Node& r) { r["valve_train"]["defaults"]["spring"]["preload_N"] = 0; },
               "valve_train.defaults.spring.preload_N", "expected a positive number");
  expect_error([](YAML::Node& r) { r["lubricant"]["pressure_viscosity_1_Pa"] = 0; },
               "lubricant.pressure_viscosity_1_Pa", "expected a positive number");
  expect_error([](YAML::Node& r) { r["camshaft"]["max_element_length_m"] = 1e-4; },
               "camshaft.max_element_length_m", "more than 500 elements");
  expect_error([](YAML::Node& r) {
    r["valve_train"]["overrides"]["Ex.3"]["spring"]["total_coils"] = 4.0;
  }, "valve_train.overrides.Ex.3.spring.total_coils", "below active_coils");
}

TEST(EngineLoader, UnusedProfileIsAWarning) {
  YAML::Node root = YAML::Load(shipped_text());
  root["profiles"]["spare"] = root["profiles"]["inlet"];
  const auto loaded = config::load_engine_text(emit(root), "x.yaml");
  ASSERT_EQ(loaded.warnings.size(), 1u);
  EXPECT_EQ(loaded.warnings[0].key_path, "profiles.spare");
}
