#include "arguments.h"
#include "engine_arguments.h"
#include "reduction_arguments.h"
#include "commands.h"
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/model/engine_structure.h"
#include "valvetrain_hil/model/realtime_model.h"
#include "valvetrain_hil/output/provenance.h"

#include <Eigen/Sparse>
#include <nlohmann/json.hpp>
#include <unsupported/Eigen/SparseExtra>

#include <sys/stat.h>

#include <cmath>
#include <cstdio>

namespace valvetrain_hil::cli {

namespace {

const char* kHelp =
    "usage: valvetrain modes CONFIG [--json] [--camshaft-only] [--export-matrices DIR]\n"
    "                             [--active In.2,Ex.2] [--max-hz 20000]\n"
    "Natural frequencies of the linearised system: lash taken up, contacts from cam to valve\n"
    "closed, valve off its seat. Camshaft modes are those whose kinetic energy lies mostly in\n"
    "the shaft, split into normal / tangential by the tappet axis; per element: the element on\n"
    "a rigid shaft, its overall mode (tappet, pushrod, rocker and valve in phase, largest valve\n"
    "share) and its spring's surge modes (spring alone, fixed at both ends).\n"
    "  --model realtime [--cutoff-hz 4000] [--shaft-support 1.25]: the real-time model's modes\n"
    "                         (its reduction linearised the same way) beside the reference\n"
    "                         model's (lumped shaft mass, bending and torsion), paired in order,\n"
    "                         with the difference; --shaft-support as valvetrain simulate's.\n";

std::vector<double> below(const std::vector<double>& f, double max_hz) {
  std::vector<double> out;
  for (const double x : f)
    if (x > 1.0 && x <= max_hz) out.push_back(x);  // rigid-body modes of a free shaft: ~0 Hz
  return out;
}

void save_market(const Eigen::MatrixXd& a, const std::string& path) {
  const Eigen::SparseMatrix<double> s = a.sparseView(1e-300, 1.0);
  if (!Eigen::saveMarket(s, path)) throw std::runtime_error("cannot write " + path);
}

std::vector<double> torsion_hz(const model::EngineParameters& e, const model::CamshaftFe& fe) {
  Eigen::MatrixXd m = fe.torsion_mass(), k = fe.torsion_stiffness();
  if (e.camshaft.drive.type == model::DriveType::PrescribedSpeed) {
    m = model::remove_dofs(m, {0});
    k = model::remove_dofs(k, {0});
  } else {
    m(0, 0) += e.camshaft.drive.inertia_kg_m2;
    k(0, 0) += e.camshaft.drive.stiffness_Nm_rad;
  }
  return model::natural_frequencies_hz(m, k);
}

std::string list(const std::vector<double>& f, std::size_t n) {
  std::string s;
  for (std::size_t i = 0; i < f.size() && i < n; ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.1f", i ? ", " : "", f[i]);
    s += buf;
  }
  return s.empty() ? "-" : s;
}

/// The real-time model's linearised modes against the reference model's below the cut-off.
int realtime_modes(const Arguments& args, const config::LoadedEngine& loaded,
                   const std::vector<std::string>& active) {
  const auto& engine = loaded.engine;
  model::RealtimeModelOptions o;
  apply_reduction_arguments(args, o);
  std::unique_ptr<model::RealtimeModel> rt;
  try {
    rt = std::make_unique<model::RealtimeModel>(engine, active, model::SpeedProfile::constant(0.0), o);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  const auto realtime = below(rt->linearised_frequencies_hz(), o.cutoff_hz);
  const model::EngineStructure structure(engine, active, model::MassMatrix::Lumped);
  const Eigen::MatrixXd k = structure.stiffness(model::EngineStructure::modal_contacts());
  std::vector<double> reference = below(model::natural_frequencies_hz(structure.mass(), k), o.cutoff_hz);
  for (const double f : below(torsion_hz(engine, structure.shaft()), o.cutoff_hz)) reference.push_back(f);
  std::sort(reference.begin(), reference.end());
  nlohmann::json j;
  j["config_file"] = args.positional()[0];
  j["config_sha256"] = loaded.content_sha256;
  j["cutoff_hz"] = o.cutoff_hz;
  j["step_s"] = rt->step_s();
  j["coordinates"] = rt->retained().coordinates;
  j["highest_retained_hz"] = rt->retained().highest_hz;
  j["reference_hz"] = reference;
  j["realtime_hz"] = realtime;
  double worst = 0.0;
  const std::size_t n = std::min(reference.size(), realtime.size());
  for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, std::abs(realtime[i] / reference[i] - 1.0));
  j["max_difference_percent"] = 100.0 * worst;
  j["paired"] = n;
  if (args.flag("--json")) {
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("valvetrain modes --model realtime: %s, cut-off %.0f Hz, %d modal coordinates, "
              "step %.1f us\n", args.positional()[0].c_str(), o.cutoff_hz, rt->retained().coordinates,
              rt->step_s() * 1e6);
  std::printf("  %4s %14s %14s %9s\n", "#", "reference Hz", "realtime Hz", "diff %");
  for (std::size_t i = 0; i < std::max(reference.size(), realtime.size()); ++i) {
    const bool both = i < n;
    std::printf("  %4zu %14s %14s %9s\n", i + 1,
                i < reference.size() ? std::to_string(reference[i]).substr(0, 9).c_str() : "-",
                i < realtime.size() ? std::to_string(realtime[i]).substr(0, 9).c_str() : "-",
                both ? std::to_string(100.0 * (realtime[i] / reference[i] - 1.0)).substr(0, 6).c_str() : "");
  }
  std::printf("  largest difference %.3f %% over %zu paired modes\n", 100.0 * worst, n);
  if (reference.size() != realtime.size())
    std::printf("  the counts differ (%zu reference, %zu realtime): modes near the cut-off moved across it\n",
                reference.size(), realtime.size());
  return 0;
}

}  // namespace

int run_modes(const std::vector<std::string>& argv) {
  const Arguments args(argv, {"--export-matrices", "--active", "--max-hz", "--model", "--cutoff-hz", "--shaft-support"},
                       {"--json", "--camshaft-only", "--help"});
  if (args.flag("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError(std::string("expected one CONFIG\n") + kHelp);
  const std::string path = args.positional()[0];
  const auto maybe_loaded = load_engine_reporting(path);
  if (!maybe_loaded) return 2;
  const config::LoadedEngine& loaded = *maybe_loaded;
  const auto& engine = loaded.engine;
  const double max_hz = args.number("--max-hz", 0.0).value_or(20000.0);
  std::vector<std::string> active = active_elements(args, loaded);
  if (args.flag("--camshaft-only")) active.clear();
  const std::string model_name = args.value("--model").value_or("reference");
  if (model_name != "reference" && model_name != "realtime")
    throw UsageError("--model '" + model_name + "' is not one of: reference, realtime");
  if (model_name == "realtime") return realtime_modes(args, loaded, active);

  const model::EngineStructure structure(engine, active);
  const Eigen::MatrixXd k = structure.stiffness(model::EngineStructure::modal_contacts());
  const double axis = engine.cams.empty() ? 0.0 : engine.cams.front().tappet_axis_angle_rad;
  const auto system = model::natural_frequencies_hz(structure.mass(), k);
  const auto bending = model::camshaft_bending_modes(structure, k, axis);
  const auto normal = below(bending.normal_hz, max_hz);
  const auto tangential = below(bending.tangential_hz, max_hz);
  const auto torsion = below(torsion_hz(engine, structure.shaft()), max_hz);

  nlohmann::json j;
  j["config_file"] = path;
  j["config_sha256"] = loaded.content_sha256;
  j["git_revision"] = output::git_revision();
  j["linearisation"] = "lash taken up, contacts from cam to valve closed, valve off its seat, "
                       "shaft at rest (torsion uncoupled)";
  j["camshaft"]["bending_normal_hz"] = normal;
  j["camshaft"]["bending_tangential_hz"] = tangential;
  j["camshaft"]["torsion_hz"] = torsion;
  j["camshaft"]["node_positions_m"] = structure.shaft().node_positions_m();
  j["system"]["frequencies_hz"] = system;
  j["system"]["dof_count"] = structure.dof_count();
  j["valve_trains"] = nlohmann::json::object();
  for (const auto& el : structure.elements()) {
    const auto em = model::element_modes(el.model);
    auto& v = j["valve_trains"][el.name];
    v["frequencies_hz"] = below(em.frequencies_hz, max_hz);
    v["overall_mode_hz"] = em.overall_mode_hz;
    v["spring_surge_hz"] = below(em.spring_surge_hz, max_hz);
  }

  if (const auto dir = args.value("--export-matrices")) {
    ::mkdir(dir->c_str(), 0755);
    save_market(structure.mass(), *dir + "/M.mtx");
    save_market(k, *dir + "/K.mtx");
    save_market(structure.shaft().torsion_mass(), *dir + "/M_torsion.mtx");
    save_market(structure.shaft().torsion_stiffness(), *dir + "/K_torsion.mtx");
    j["exported"] = {{"directory", *dir},
                     {"files", {"M.mtx", "K.mtx", "M_torsion.mtx", "K_torsion.mtx"}},
                     {"torsion_constraint", engine.camshaft.drive.type == model::DriveType::PrescribedSpeed
                                                ? "remove DOF 0 (prescribed input angle)"
                                                : "drive stiffness and inertia not included"}};
  }

  if (args.flag("--json")) {
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("valvetrain modes: %s (%d DOFs, %zu element(s) on the shaft)\n", path.c_str(),
              structure.dof_count(), structure.elements().size());
  std::printf("  camshaft bending, normal      [Hz]: %s\n", list(normal, 6).c_str());
  std::printf("  camshaft bending, tangential  [Hz]: %s\n", list(tangential, 6).c_str());
  std::printf("  camshaft torsion              [Hz]: %s\n", list(torsion, 6).c_str());
  for (const auto& el : structure.elements()) {
    const auto em = model::element_modes(el.model);
    std::printf("  %-5s overall mode %7.1f Hz; modes %s; spring surge %s\n", el.name.c_str(),
                em.overall_mode_hz, list(below(em.frequencies_hz, max_hz), 5).c_str(),
                list(em.spring_surge_hz, 3).c_str());
  }
  return 0;
}

}  // namespace valvetrain_hil::cli
