// bench/results.json is shared by the bench programs: each replaces its own object and keeps
// the others; written to a temporary name and renamed, so a reader never sees half a file.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <string>

inline void write_bench_object(const std::string& results, const std::string& key, const nlohmann::json& value) {
  nlohmann::json all = nlohmann::json::object();
  if (std::ifstream in(results); in) {
    try {
      in >> all;
    } catch (const nlohmann::json::exception&) {
      all = nlohmann::json::object();  // unreadable: start afresh rather than fail the bench
    }
  }
  all[key] = value;
  const std::string tmp = results + ".partial";
  std::ofstream(tmp) << all.dump(2) << "\n";
  std::rename(tmp.c_str(), results.c_str());
  std::printf("wrote %s (object \"%s\")\n", results.c_str(), key.c_str());
}
