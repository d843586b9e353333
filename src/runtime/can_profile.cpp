#include "valvetrain_hil/runtime/can_profile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace valvetrain_hil::runtime {

CanProfile CanProfile::fd() { return CanProfile(); }

CanProfile CanProfile::classic() {
  CanProfile p;
  p.kind = CanBusKind::Classic;
  p.nominal_bitrate = 500e3;
  p.data_bitrate = 500e3;
  // 61 % of 500 kbit/s with eight elements (README): the accelerometers take 36 %.
  p.rates.cam_state_hz = 200.0;
  p.rates.contact_hz = 50.0;
  p.rates.accel_hz = 500.0;
  p.rates.status_hz = 10.0;
  p.rates.bench_speed_hz = 100.0;
  p.rates.bench_command_hz = 10.0;
  return p;
}

CanProfile CanProfile::from_name(const std::string& name) {
  if (name == "fd") return fd();
  if (name == "classic") return classic();
  throw std::invalid_argument("CAN profile '" + name + "': expected fd or classic");
}

FrameBits frame_bits(CanBusKind kind, int n) {
  if (kind == CanBusKind::Classic) {
    const int stuffed = 34 + 8 * n;
    return {static_cast<double>(47 + 8 * n + (stuffed - 1) / 4), 0.0};
  }
  const int crc = n <= 16 ? 17 : 21;
  const int dynamic = 5 + 8 * n;  // ESI, DLC, data
  const double data = dynamic + dynamic / 4 + 4 + crc + std::ceil((4.0 + crc) / 4.0);
  const double nominal = 17 + 4 + 1 + 12;  // SOF..BRS, its stuff bits, CRC delimiter, ACK..IFS
  return {nominal, data};
}

BusLoad bus_load(const CanProfile& p, std::size_t elements) {
  const bool fd = p.kind == CanBusKind::Fd;
  const double e = static_cast<double>(elements);
  struct Row {
    std::string name;
    int bytes;
    double rate;
  };
  std::vector<Row> rows;
  if (fd) {
    rows.push_back({"vt_cam_state", 12, p.rates.cam_state_hz});
    rows.push_back({"vt_accel_*", 64, e * p.rates.accel_hz / p.accel_batch()});
  } else {
    rows.push_back({"vt_cam_state_classic", 8, p.rates.cam_state_hz});
    rows.push_back({"vt_cam_time_classic", 8, p.rates.cam_state_hz});
    rows.push_back({"vt_accel_classic_*", 8, e * p.rates.accel_hz / p.accel_batch()});
  }
  rows.push_back({"vt_contact_*", 8, e * p.rates.contact_hz});
  rows.push_back({"vt_status", 8, p.rates.status_hz});
  rows.push_back({"bench_speed", 8, p.rates.bench_speed_hz});
  rows.push_back({"bench_command", 8, p.rates.bench_command_hz});
  for (std::size_t k = 0; fd && k < p.rates.sensor_hz.size(); ++k)  // classic: refused by the bridge
    rows.push_back({"vt_sensor_" + std::to_string(k), 64, p.rates.sensor_hz[k] / kSensorBatch});
  // Only with the phase lock on (CanRates): the bench's angle frames and our lock report.
  if (p.rates.bench_angle_hz > 0.0) {
    rows.push_back({"bench_angle", 8, p.rates.bench_angle_hz});
    rows.push_back({"vt_phase_lock", 8, p.rates.status_hz});
  }
  BusLoad out;
  for (const Row& r : rows) {
    const FrameBits b = frame_bits(p.kind, r.bytes);
    FrameLoad f;
    f.name = r.name;
    f.bytes = r.bytes;
    f.rate_hz = r.rate;
    f.time_s = b.nominal / p.nominal_bitrate + (fd ? b.data / p.data_bitrate : 0.0);
    f.load = f.time_s * r.rate;
    out.total += f.load;
    out.frames.push_back(f);
  }
  return out;
}

BusLoad check_bus_load(const CanProfile& p, std::size_t elements) {
  BusLoad load = bus_load(p, elements);
  if (load.total <= p.load_limit) return load;
  std::vector<FrameLoad> by_load = load.frames;
  std::sort(by_load.begin(), by_load.end(), [](const FrameLoad& a, const FrameLoad& b) { return a.load > b.load; });
  char head[200];
  std::snprintf(head, sizeof head, "CAN bus load %.1f %% with %zu element(s) on the %s profile is over the limit of %.0f %%; ",
                100.0 * load.total, elements, p.name(), 100.0 * p.load_limit);
  std::string msg = head;
  msg += "slow down the frames that take most of it:";
  for (std::size_t i = 0; i < by_load.size() && i < 3; ++i) {
    char line[160];
    std::snprintf(line, sizeof line, " %s %.0f frames/s (%.1f %%)%s", by_load[i].name.c_str(), by_load[i].rate_hz,
                  100.0 * by_load[i].load, i + 1 < 3 ? "," : "");
    msg += line;
  }
  throw std::invalid_argument(msg);
}

CanCadence can_cadence(const CanProfile& p, double fs) {
  const auto every = [&](double rate, const char* what) {
    const double n = fs / rate;
    if (!(rate > 0.0) || n < 1.0 || std::abs(n - std::round(n)) > 1e-9) {
      char msg[200];
      std::snprintf(msg, sizeof msg, "CAN %s rate %g Hz: expected a rate that divides the %g Hz sample rate", what,
                    rate, fs);
      throw std::invalid_argument(msg);
    }
    return static_cast<int>(std::lround(n));
  };
  CanCadence c;
  c.cam_state = every(p.rates.cam_state_hz, "cam state");
  c.contact = every(p.rates.contact_hz, "contact");
  c.status = every(p.rates.status_hz, "status");
  c.accel_decimation = every(p.rates.accel_hz, "accelerometer");
  return c;
}

std::vector<std::string> rates_unlike_the_dbc(const CanProfile& p) {
  // The DBC's GenMsgCycleTime of the frames each rate drives (test_can_profile.py checks
  // these against config/valvetrain_hil.dbc).
  const bool fd = p.kind == CanBusKind::Fd;
  struct Row {
    const char* what;
    double rate, dbc_ms;
  };
  const Row rows[] = {{fd ? "cam state (vt_cam_state)" : "cam state (vt_cam_state_classic, vt_cam_time_classic)",
                       p.rates.cam_state_hz, fd ? 1.0 : 5.0},
                      {"contacts (vt_contact_*)", p.rates.contact_hz, 5.0},
                      {fd ? "accelerometers (vt_accel_*)" : "accelerometers (vt_accel_classic_*)",
                       p.rates.accel_hz / p.accel_batch(), fd ? 3.0 : 6.0},
                      {"status (vt_status)", p.rates.status_hz, 100.0}};
  std::vector<std::string> out;
  for (const Row& r : rows) {
    const double dbc_hz = 1000.0 / r.dbc_ms;
    if (std::abs(r.rate - dbc_hz) > 1e-6 * dbc_hz) {
      char line[200];
      std::snprintf(line, sizeof line, "%s at %g frames/s (the DBC's GenMsgCycleTime: %g ms, %g frames/s)", r.what,
                    r.rate, r.dbc_ms, dbc_hz);
      out.push_back(line);
    }
  }
  return out;
}

}  // namespace valvetrain_hil::runtime
