// libFuzzer target: the CAN receive path (CanBridge::receive: the bench speed with its watchdog
// and priority, run/pause/reset commands, error frames). The input is a sequence of frames,
// each: identifier (2 bytes), flags (1: bit 0 FD, bit 1 error frame), length (1, any value),
// that many data bytes (as far as the input goes), then the time to the next frame in 0.1 ms
// (1). Checked after every frame: the speed command in force changes only through a frame the
// bench-speed decoder accepted or the watchdog's fallback, and then to that frame's speed or
// the fallback's; it is always finite. The loop is not started (its model a stand-in).
#include "valvetrain_hil/can/in_memory_bus.h"
#include "valvetrain_hil/runtime/can_bridge.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>

using namespace valvetrain_hil;

namespace {
class StandIn : public runtime::Simulation {
 public:
  StandIn() { layout_.element_names = {"In.2"}; }
  const model::OutputLayout& layout() const override { return layout_; }
  void sample_at(double t, model::Sample& out) override {
    out.time_s = t;
    out.elements.resize(1);
  }
  bool command_speed(double, double, double) override { return true; }
  bool reset() override { return true; }

 private:
  model::OutputLayout layout_;
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  runtime::SpeedArbiter speed(700 * M_PI / 30);
  can::InMemoryBus bus;
  runtime::PacedOptions o;
  o.mode = runtime::RunMode::Fast;
  o.ring_seconds = 0.01;
  runtime::PacedSimulation loop(std::make_unique<StandIn>(), speed, o);
  runtime::CanBridge bridge(loop, speed, bus.a(), runtime::CanBridgeOptions());
  double now = 1000.0;
  std::size_t i = 0;
  while (i + 4 <= size) {
    can::CanFrame f;
    f.id = static_cast<std::uint32_t>(data[i] << 8 | data[i + 1]);
    f.fd = data[i + 2] & 1;
    f.error_frame = data[i + 2] & 2;
    f.length = data[i + 3];  // any byte: lengths over 64 must be refused, not read
    i += 4;
    const std::size_t n = std::min<std::size_t>({f.length, f.data.size(), size - i});
    for (std::size_t k = 0; k < n; ++k) f.data[k] = data[i + k];
    i += n;
    if (i < size) now += 1e-4 * data[i++];
    f.receive_time_s = now;
    const double before = speed.current().speed_rad_s;
    const auto accepted = bridge.bench_speed().counts().accepted, timeouts = bridge.bench_speed().counts().timeouts;
    bus.b().send(f);
    bridge.receive(now);
    const double after = speed.current().speed_rad_s;
    if (!std::isfinite(after)) std::abort();
    const bool took = bridge.bench_speed().counts().accepted > accepted;
    const bool fell_back = bridge.bench_speed().counts().timeouts > timeouts;
    if (after != before && !took && !fell_back) std::abort();  // a bad frame moved the speed
    if (took && !fell_back && after != bridge.bench_speed().cam_speed_rad_s()) std::abort();
    if (fell_back && after != bridge.bench_speed().fallback_speed_rad_s()) std::abort();
  }
  return 0;
}
