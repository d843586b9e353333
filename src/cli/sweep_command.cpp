// valvetrain sweep: the model at a range of cam speeds, each speed one self-contained
// `valvetrain simulate` process (run here N at a time; the same lines, in DIR/commands.txt,
// run as well from GNU parallel or a Slurm array), the linearised modes once, then the merge
// (scripts/sweep_report.py): sweep.json, a Campbell diagram, a waterfall of the valve
// acceleration spectra, and the peaks, film, float, bounce and seating velocity against speed.
// Built under DIR.partial and renamed at the end: a whole sweep or none.
#include "arguments.h"
#include "commands.h"
#include "engine_arguments.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace valvetrain_hil::cli {

namespace {
const char* const kHelp =
    "usage: valvetrain sweep CONFIG --cam-rpm FROM:TO:STEP --out DIR [options]\n"
    "  --cam-rpm FROM:TO:STEP camshaft speeds [r/min], both ends included\n"
    "  --out DIR              sweep.json, the PNG plots, points/ and commands.txt (replaced)\n"
    "  --jobs N               simulations at a time (default: the number of cores)\n"
    "  --model NAME           realtime (default) or reference\n"
    "  --active In.2,Ex.2     elements (default: the config's active_elements)\n"
    "  --revolutions R        per speed; the last one is evaluated (default 3)\n"
    "  --lubrication-limit X  flag a cam where slope x lobe width / minimum film exceeds X (default 1)\n"
    "  --no-plots             sweep.json only\n"
    "  --commands-only        write DIR/commands.txt and DIR/modes.json and stop: run the points\n"
    "                         elsewhere (GNU parallel, Slurm), then scripts/sweep_report.py DIR\n";

namespace fs = std::filesystem;

std::vector<double> speeds_of(const std::string& spec) {
  double from = 0, to = 0, step = 0;
  char c1 = 0, c2 = 0;
  std::istringstream in(spec);
  if (!(in >> from >> c1 >> to >> c2 >> step) || c1 != ':' || c2 != ':' || !in.eof() || !(from > 0) || !(to >= from) ||
      !(step > 0))
    throw UsageError("--cam-rpm '" + spec + "': expected FROM:TO:STEP with 0 < FROM <= TO and STEP > 0 [r/min]");
  std::vector<double> out;
  for (double v = from; v <= to + 1e-9 * to; v += step) out.push_back(v);
  if (out.size() > 1000) throw UsageError("--cam-rpm '" + spec + "': over 1000 speeds");
  return out;
}

/// Runs the commands, `jobs` at a time; returns the exit status of each.
std::vector<int> run_all(const std::vector<std::vector<std::string>>& commands, int jobs, bool quiet) {
  std::vector<int> status(commands.size(), -1);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0;
  while (done < commands.size()) {
    while (next < commands.size() && static_cast<int>(running.size()) < jobs) {
      std::vector<char*> argv;
      for (const auto& a : commands[next]) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      pid_t pid = 0;
      if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0)
        throw std::runtime_error("cannot start " + commands[next][0]);
      running[pid] = next++;
    }
    int ws = 0;
    const pid_t pid = ::wait(&ws);
    if (pid < 0) throw std::runtime_error("wait failed");
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    status[it->second] = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
    running.erase(it);
    ++done;
    if (!quiet) std::fprintf(stderr, "valvetrain sweep: %zu of %zu runs done (the speeds and the modes)\n", done, commands.size());
  }
  return status;
}

std::string quoted(const std::vector<std::string>& argv) {
  std::string line;
  for (const auto& a : argv) line += (line.empty() ? "" : " ") + ("'" + a + "'");
  return line;
}
}  // namespace

int run_sweep(const std::vector<std::string>& argv) {
  if (!argv.empty() && (argv[0] == "--help" || argv[0] == "-h")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const Arguments args(argv, {"--cam-rpm", "--out", "--jobs", "--model", "--active", "--revolutions",
                              "--lubrication-limit"},
                       {"--no-plots", "--quiet", "--commands-only"});
  if (args.positional().size() != 1) throw UsageError(std::string("give one CONFIG\n") + kHelp);
  for (const char* required : {"--cam-rpm", "--out"})
    if (!args.has(required)) throw UsageError(std::string(required) + " is required\n" + kHelp);
  const std::string config = args.positional()[0];
  const auto loaded = load_engine_reporting(config);
  if (!loaded) return 2;
  const std::vector<double> speeds = speeds_of(*args.value("--cam-rpm"));
  const std::string model = args.value("--model").value_or("realtime");
  if (model != "realtime" && model != "reference")
    throw UsageError("--model '" + model + "': expected realtime or reference");
  const std::vector<std::string> active = active_elements(args, *loaded);
  std::string active_list;
  for (const auto& a : active) active_list += (active_list.empty() ? "" : ",") + a;
  const double revolutions = args.number("--revolutions", 1.0).value_or(3.0);
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  const int jobs = static_cast<int>(args.number("--jobs", 1.0).value_or(static_cast<double>(cores > 0 ? cores : 1)));
  const bool quiet = args.flag("--quiet");

  const fs::path out = *args.value("--out");
  const fs::path partial = out.string() + ".partial";
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  try {
    fs::remove_all(partial);
    fs::create_directories(partial / "points");
    std::vector<std::vector<std::string>> commands;
    std::ofstream lines(partial / "commands.txt");
    lines << "# one self-contained command per speed (GNU parallel, a Slurm array: README, \"Speed sweeps\")\n";
    for (double rpm : speeds) {
      char name[64], rpm_text[32], duration[32];
      std::snprintf(name, sizeof name, "cam_rpm_%07.1f.csv", rpm);
      std::snprintf(rpm_text, sizeof rpm_text, "%.6g", rpm);
      std::snprintf(duration, sizeof duration, "%.6f", revolutions * 60.0 / rpm);
      const auto point = [&](const fs::path& dir) {
        return std::vector<std::string>{self, "simulate", config, "--model", model, "--active", active_list, "--cam-rpm",
                                        rpm_text, "--duration", duration, "--out", (dir / "points" / name).string(),
                                        "--quiet"};
      };
      commands.push_back(point(partial));
      lines << quoted(point(out)) << "\n";  // where the points end up
    }
    lines.close();
    {  // What the merge needs of the engine: the lobe widths (the lubrication margin).
      std::ofstream e(partial / "engine.json");
      e << "{\"config\": \"" << config << "\", \"lubrication_limit\": "
        << args.number("--lubrication-limit", 0.0).value_or(1.0) << ", \"cam_width_m\": {";
      bool first = true;
      for (const auto& cam : loaded->engine.cams) {
        e << (first ? "" : ", ") << "\"" << cam.name << "\": " << cam.width_m;
        first = false;
      }
      e << "}}\n";
    }
    if (!quiet) std::fprintf(stderr, "valvetrain sweep: %zu speeds, %d at a time\n", speeds.size(), jobs);
    commands.push_back({"/bin/sh", "-c", quoted({self, "modes", config, "--json", "--active", active_list}) + " > '" +
                                             (partial / "modes.json").string() + "'"});
    if (args.flag("--commands-only")) commands.erase(commands.begin(), commands.end() - 1);  // the modes only
    const std::vector<int> status = run_all(commands, jobs, quiet);
    for (std::size_t i = 0; i < status.size(); ++i)
      if (status[i] != 0)
        throw std::runtime_error("this command failed with status " + std::to_string(status[i]) + ": " +
                                 quoted(commands[i]));
    if (args.flag("--commands-only")) {
      fs::remove_all(out);
      fs::rename(partial, out);
      std::printf("sweep: %s/commands.txt (%zu points; then scripts/sweep_report.py %s)\n", out.c_str(), speeds.size(),
                  out.c_str());
      return 0;
    }
    const char* env = std::getenv("VALVETRAIN_SCRIPTS");
    const std::string script = std::string(env ? env : VT_SCRIPTS_DIR) + "/sweep_report.py";
    const std::string cmd = "/usr/bin/python3 '" + script + "' '" + partial.string() + "'" +
                            (args.flag("--no-plots") ? " --no-plots" : "") + (quiet ? " > /dev/null" : "");
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("the merge failed: " + cmd);
    fs::remove_all(out);
    fs::rename(partial, out);
    std::printf("sweep: %s/sweep.json\n", out.c_str());
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove_all(partial, ec);
    std::fprintf(stderr, "valvetrain sweep: %s\n", e.what());
    return 2;
  }
  return 0;
}

}  // namespace valvetrain_hil::cli
