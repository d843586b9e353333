// make bench, the paced loop as the simulator node runs it (realtime mode, 1 kHz, 20 kHz
// samples drained by a consumer thread): the default engine's eight elements on the real-time
// model, side by side with a trivial model that computes nothing, so the machine's own
// wake-up latency is visible beside the model's cost. Writes the "rt_node" object of
// bench/results.json.
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/runtime/paced_simulation.h"

#include "results_file.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <thread>

using namespace valvetrain_hil;

namespace {
/// A model that only fills the sample's time: the loop's and the machine's overhead alone.
class TrivialSimulation : public runtime::Simulation {
 public:
  explicit TrivialSimulation(model::OutputLayout layout) : layout_(std::move(layout)) {}
  const model::OutputLayout& layout() const override { return layout_; }
  void sample_at(double t, model::Sample& out) override { out.time_s = t; }

 private:
  model::OutputLayout layout_;
};

nlohmann::json run(std::unique_ptr<runtime::Simulation> sim, double seconds, const char* name) {
  runtime::SpeedArbiter speed(1100 * M_PI / 30);
  runtime::PacedOptions o;
  // As the node sets them at its default 1 kHz state rate without virtual sensors.
  o.shaft_nodes_every = o.element_details_every = 20;
  runtime::PacedSimulation loop(std::move(sim), speed, o);
  std::atomic<bool> draining{true};
  std::thread consumer([&] {
    while (draining) {
      while (loop.ring().consumer_slot()) loop.ring().pop();
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
  loop.start();
  for (int s = 0; s < static_cast<int>(seconds); ++s) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    if ((s + 1) % 10 == 0) std::fprintf(stderr, "  %s: %d / %.0f s\n", name, s + 1, seconds);
  }
  const auto st = loop.status();
  loop.stop();
  draining = false;
  consumer.join();
  const double period = st.period_s;
  std::printf("%-10s %8.0f %8llu %9.1f %9.1f %10.1f %12.3f %8llu\n", name, seconds,
              static_cast<unsigned long long>(st.deadline_misses), 1e6 * st.wake_latency.quantile(0.5),
              1e6 * st.wake_latency.quantile(0.99), 1e6 * st.wake_latency.max(), st.compute.quantile(0.99) / period,
              static_cast<unsigned long long>(st.ring_drops));
  return {{"seconds", seconds},
          {"ticks", st.ticks},
          {"deadline_misses", st.deadline_misses},
          {"wake_latency_p50_us", 1e6 * st.wake_latency.quantile(0.5)},
          {"wake_latency_p99_us", 1e6 * st.wake_latency.quantile(0.99)},
          {"wake_latency_max_us", 1e6 * st.wake_latency.max()},
          {"compute_p99_us", 1e6 * st.compute.quantile(0.99)},
          {"compute_p99_over_period", st.compute.quantile(0.99) / period},
          {"ring_drops", st.ring_drops},
          {"degraded_at_end", st.degraded},
          {"real_time_factor", st.real_time_factor}};
}
}  // namespace

int main(int argc, char** argv) {
  const std::string config = argc > 1 ? argv[1] : "config/engine_4cyl_diesel.yaml";
  const std::string results = argc > 2 ? argv[2] : "bench/results.json";
  const double seconds = argc > 3 ? std::atof(argv[3]) : 60.0;
  const auto engine = config::load_engine_file(config).engine;
  auto model = runtime::make_simulation(runtime::ModelKind::Realtime, engine, engine.active_elements,
                                        model::SpeedProfile::constant(1100 * M_PI / 30), solver::Settings());
  auto trivial = std::make_unique<TrivialSimulation>(model->layout());
  std::printf("paced loop, realtime mode, 1 kHz, 20 kHz samples, no real-time privileges:\n");
  std::printf("%-10s %8s %8s %9s %9s %10s %12s %8s\n", "model", "seconds", "misses", "wake p50", "wake p99",
              "wake max", "compute p99", "drops");
  std::printf("%-10s %8s %8s %9s %9s %10s %12s %8s\n", "", "", "", "[us]", "[us]", "[us]", "/ period", "");
  nlohmann::json out;
  out["realtime_model"] = run(std::move(model), seconds, "realtime");
  out["trivial_model"] = run(std::move(trivial), seconds, "trivial");
  out["scenario"] = {{"config", config}, {"elements", engine.active_elements}, {"cam_rpm", 1100},
                     {"loop_rate_hz", 1000}, {"sample_rate_hz", 20000}, {"mode", "realtime"}};
  write_bench_object(results, "rt_node", out);
}
