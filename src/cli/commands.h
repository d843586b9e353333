// The valvetrain subcommands. Each returns the process exit status: 0 success, 2 bad input
// (configuration or command line; the message names the file, key or option), 1 failure.
#pragma once

#include <string>
#include <vector>

namespace valvetrain_hil::cli {

int run_check(const std::vector<std::string>& args);
int run_simulate(const std::vector<std::string>& args);
int run_modes(const std::vector<std::string>& args);
int run_run(const std::vector<std::string>& args);
int run_bus_load(const std::vector<std::string>& args);
int run_compare(const std::vector<std::string>& args);
int run_sweep(const std::vector<std::string>& args);
int run_sensors(const std::vector<std::string>& args);
int run_bench_stub(const std::vector<std::string>& args);

}  // namespace valvetrain_hil::cli
