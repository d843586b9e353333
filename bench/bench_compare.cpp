// make bench, "compare": `valvetrain compare` on one hour of one 20 kHz accelerometer channel
// in AccelerometerBatch messages (1 ms batches, as the simulator records them) with its cam
// state at 1 kHz, against the floor: merely reading the same messages with the rosbag C++ API
// (deserialised, samples summed). Wall time and peak resident memory of each, measured on
// child processes (wait4), at 6 and 60 minutes so that growth with length shows. The bags are
// synthetic (an order-63 tone on the 3rd and 7th cam orders at 700 r/min) and deleted after.
// Writes the "compare" object of bench/results.json.
//
// usage: bench_compare VALVETRAIN_BIN [bench/results.json] [SCRATCH_DIR]
//        bench_compare --floor BAG   (the child that reads)
#include "results_file.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <valvetrain_hil/AccelerometerBatch.h>
#include <valvetrain_hil/CamState.h>

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

extern char** environ;

namespace {

void write_bag(const std::string& path, double seconds) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const double omega = 700 * M_PI / 30, fs = 20000.0, t0 = 1700000000.0;
  const long long batches = static_cast<long long>(seconds * 1000);
  valvetrain_hil::AccelerometerBatch b;
  b.sample_rate = fs;
  b.channel = "in_2";
  b.unit = "m/s^2";
  b.samples.resize(20);
  valvetrain_hil::CamState c;
  for (long long k = 0; k < batches; ++k) {
    const double t = k * 1e-3;
    const ros::Time stamp(t0 + t);
    c.header.stamp = stamp;
    c.model_time = t;
    c.angle = std::fmod(omega * t, 2 * M_PI);
    c.speed = omega;
    bag.write("/valvetrain/cam_state", stamp, c);
    b.header.stamp = stamp;
    b.first_sample_index = static_cast<std::uint64_t>(k * 20);
    for (int i = 0; i < 20; ++i) {
      const double th = omega * (t + i / fs);
      b.samples[static_cast<std::size_t>(i)] =
          static_cast<float>(100 * std::sin(63 * th) + 50 * std::cos(3 * th) + 30 * std::sin(7 * th + 1.0));
    }
    bag.write("/valvetrain/valve_acceleration/in_2", stamp, b);
  }
  bag.close();
}

int floor_read(const std::string& path) {
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"/valvetrain/valve_acceleration/in_2", "/valvetrain/cam_state"}));
  double sum = 0.0;
  std::size_t n = 0;
  for (const rosbag::MessageInstance& m : view) {
    if (const auto b = m.instantiate<valvetrain_hil::AccelerometerBatch>()) {
      for (float v : b->samples) sum += v;
      n += b->samples.size();
    } else if (const auto c = m.instantiate<valvetrain_hil::CamState>()) {
      sum += c->angle;
    }
  }
  std::printf("floor: %zu samples read (checksum %.3g)\n", n, sum);
  return 0;
}

struct Run {
  double wall_s = 0.0, peak_rss_MB = 0.0;
  int status = 0;
};

Run run(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  if (posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) throw std::runtime_error("cannot start " + argv[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  Run r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.peak_rss_MB = static_cast<double>(usage.ru_maxrss) / 1024.0;  // kB on Linux
  r.status = status;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--floor") return floor_read(argv[2]);
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_compare VALVETRAIN_BIN [bench/results.json] [SCRATCH_DIR]\n");
    return 2;
  }
  const std::string valvetrain = argv[1];
  const std::string results = argc > 2 ? argv[2] : "bench/results.json";
  const std::filesystem::path scratch = argc > 3 ? argv[3] : "build/bench_compare";
  std::filesystem::create_directories(scratch);
  const std::string self = std::filesystem::canonical("/proc/self/exe").string();
  const std::string sim = (scratch / "simulated.bag").string();
  write_bag(sim, 10.0);
  nlohmann::json out = nlohmann::json::object();
  out["what"] = "valvetrain compare on one 20 kHz AccelerometerBatch channel (1 ms batches) + CamState 1 kHz, against "
                "reading the same messages with the rosbag C++ API; peak RSS of each child process";
  for (const double minutes : {6.0, 60.0}) {
    const std::string bag = (scratch / "measured.bag").string();
    std::printf("compare bench: writing %.0f min of a 20 kHz channel ...\n", minutes);
    std::fflush(stdout);
    write_bag(bag, minutes * 60.0);
    const auto size_MB = static_cast<double>(std::filesystem::file_size(bag)) / 1e6;
    const Run floor = run({self, "--floor", bag});
    const Run compare = run({valvetrain, "compare", "--measured", bag, "--simulated", sim, "--report",
                             (scratch / "report").string(), "--no-plots", "--quiet"});
    std::printf("  %.0f min (%.0f MB): read floor %.1f s, %.0f MB; compare %.1f s, %.0f MB (%.2fx the floor's time)%s\n",
                minutes, size_MB, floor.wall_s, floor.peak_rss_MB, compare.wall_s, compare.peak_rss_MB,
                compare.wall_s / floor.wall_s, compare.status == 0 ? "" : " (compare FAILED)");
    out[std::to_string(static_cast<int>(minutes)) + "_min"] = {
        {"bag_MB", size_MB}, {"floor_s", floor.wall_s}, {"floor_peak_rss_MB", floor.peak_rss_MB},
        {"compare_s", compare.wall_s}, {"compare_peak_rss_MB", compare.peak_rss_MB},
        {"time_ratio", compare.wall_s / floor.wall_s}, {"compare_exit_status", compare.status}};
    std::filesystem::remove(bag);
  }
  std::filesystem::remove_all(scratch);
  write_bench_object(results, "compare", out);
  return 0;
}
