// The two buses the simulator speaks (README, CAN interface): CAN FD at 1 / 5 Mbit/s with the
// DBC's cycle times, and classic CAN at 500 kbit/s with its own slower rates and the classic
// frames of the DBC (vt_cam_state_classic + vt_cam_time_classic, vt_accel_classic_*: 3
// samples at 500 Hz). The rates are configuration; the expected bus load follows from them
// and the bitrates, with worst-case bit stuffing, and a profile over its limit is refused
// with the frames to slow down.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace valvetrain_hil::runtime {

enum class CanBusKind { Fd, Classic };

/// Accelerometer samples per frame: vt_accel_* (FD, 64 bytes) and vt_accel_classic_* (8 bytes).
inline constexpr int kFdAccelBatch = 30, kClassicAccelBatch = 3;
/// Virtual sensor samples per vt_sensor_* frame (FD, 64 bytes: 15 floats).
inline constexpr int kSensorBatch = 15;

struct CanRates {
  double cam_state_hz = 1000.0;  ///< classic: the state and time frame pair
  double contact_hz = 200.0;     ///< per element
  double accel_hz = 10000.0;     ///< accelerometer samples per second and element
  double status_hz = 10.0;
  double bench_speed_hz = 1000.0;   ///< what the bench sends (counted in the load, not sent by us)
  double bench_command_hz = 10.0;
  /// The bench's encoder angle (bench_angle), 0 unless the phase lock is on (phase_lock.h);
  /// vt_phase_lock then goes out at the status rate.
  double bench_angle_hz = 0.0;
  /// Output rates of the virtual sensors on CAN (vt_sensor_0.., in order; none by default).
  std::vector<double> sensor_hz;
};

struct CanProfile {
  CanBusKind kind = CanBusKind::Fd;
  double nominal_bitrate = 1e6;
  double data_bitrate = 5e6;  ///< FD data phase (bit-rate switch); unused on classic
  CanRates rates;
  double load_limit = 0.70;

  static CanProfile fd();
  static CanProfile classic();
  /// "fd" or "classic"; throws std::invalid_argument naming the choices.
  static CanProfile from_name(const std::string& name);
  const char* name() const { return kind == CanBusKind::Fd ? "fd" : "classic"; }
  int accel_batch() const { return kind == CanBusKind::Fd ? kFdAccelBatch : kClassicAccelBatch; }
};

/// Bits of one frame on the wire, 11-bit ID, worst-case bit stuffing: classic, 47 + 8n plus
/// one stuff bit per 4 of the 34 + 8n stuffed bits; FD with bit-rate switch, 34 bits at the
/// nominal rate (SOF to BRS with its stuff bits, CRC delimiter, ACK, EOF, intermission) and at
/// the data rate ESI, DLC and data with their stuff bits, the stuff count and the CRC (17 bits
/// up to 16 bytes, else 21) with their fixed stuff bits.
struct FrameBits {
  double nominal = 0.0, data = 0.0;
};
FrameBits frame_bits(CanBusKind kind, int bytes);

struct FrameLoad {
  std::string name;
  int bytes = 0;
  double rate_hz = 0.0;  ///< all frames of this kind per second (all elements)
  double time_s = 0.0;   ///< one frame on the bus
  double load = 0.0;     ///< share of the bus
};
struct BusLoad {
  std::vector<FrameLoad> frames;
  double total = 0.0;
};
BusLoad bus_load(const CanProfile& profile, std::size_t elements);

/// Throws std::invalid_argument when the load is over the profile's limit, naming the frames
/// that take most of the bus and the rates that would fit; returns the load otherwise.
BusLoad check_bus_load(const CanProfile& profile, std::size_t elements);

/// "contacts (vt_contact_*) at 50 frames/s (the DBC's GenMsgCycleTime: 5 ms, 200 frames/s)"
/// for every rate that is not the DBC's cycle time; empty when all are.
std::vector<std::string> rates_unlike_the_dbc(const CanProfile& p);

/// The sample counts between frames at `sample_rate_hz`; throws std::invalid_argument naming
/// a rate that does not divide it.
struct CanCadence {
  int cam_state = 20, contact = 100, status = 2000, accel_decimation = 2;
};
CanCadence can_cadence(const CanProfile& profile, double sample_rate_hz);

}  // namespace valvetrain_hil::runtime
