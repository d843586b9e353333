// The model's outputs as the frames of the bus contract (config/valvetrain_hil.dbc), and the
// bench's frames as inputs, through the C code cantools generates from that DBC. Physical
// values are rounded to the signal's resolution and saturated at its range (never wrapped);
// the protected frames get their alive counter and CRC here, and received ones are checked.
#pragma once

#include "valvetrain_hil/can/can_bus.h"
#include "valvetrain_hil/can/crc8_j1850.h"
#include "valvetrain_hil/model/simulation_output.h"
#include "valvetrain_hil/runtime/can_profile.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace valvetrain_hil::runtime {

/// Data IDs of the protected frames (the DBC's comments).
inline constexpr std::uint8_t kCamStateDataId = 0x01, kStatusDataId = 0x02, kCamStateClassicDataId = 0x03,
                              kCamTimeClassicDataId = 0x04, kBenchSpeedDataId = 0x10, kBenchCommandDataId = 0x11,
                              kBenchAngleDataId = 0x12, kBenchStatusDataId = 0x13;


/// What the status frame says.
struct CanStatus {
  std::uint8_t state = 0;  ///< 0 running, 1 paused, 2 stopped, 3 solver error
  bool degraded = false;
  std::uint8_t degraded_reason = 0;  ///< the DBC's value table
  std::uint8_t speed_source = 0;
  std::uint64_t deadline_misses = 0, solver_errors = 0, ring_drops = 0;
};

/// What the phase-lock frame (vt_phase_lock) says.
struct CanPhaseLock {
  std::uint8_t state = 0;  ///< PhaseLock::State
  std::uint64_t reindexes = 0;
  double phase_error_rad = 0.0, correction_rad_s = 0.0, bench_speed_rad_s = 0.0;
};

class CanFrameEncoder {
 public:
  /// Element frames follow the layout's element names (In.1 -> vt_contact_in_1 ...); `kind`
  /// picks the FD frames or the classic ones (vt_cam_state_classic, vt_accel_classic_*).
  /// @throws std::invalid_argument for an element the DBC has no frame for
  explicit CanFrameEncoder(const model::OutputLayout& layout, CanBusKind kind = CanBusKind::Fd);

  /// With the model's drive torque as it is (a log of the run)...
  can::CanFrame cam_state(const model::Sample& s);
  /// ... or with the torque for the bench drive and its valid flag (SafeTorque).
  can::CanFrame cam_state(const model::Sample& s, double drive_torque_Nm, bool torque_valid);
  /// Classic profile: the model time of the last cam_state(), with its alive counter.
  can::CanFrame cam_time() const;
  CanBusKind kind() const { return kind_; }
  can::CanFrame contact(const model::Sample& s, std::size_t element) const;
  can::CanFrame status(const CanStatus& st);
  can::CanFrame phase_lock(const CanPhaseLock& p) const;
  /// A virtual sensor's frame (vt_sensor_<channel>, FD): `count` (<= 15) samples in its unit,
  /// the first at `first` on its output grid.
  static can::CanFrame sensor(std::size_t channel, std::uint64_t first, const float* samples, int count, bool clipped);
  /// Adds one accelerometer sample of `element` (index on the accelerometer grid); true when a
  /// frame is complete in `out` (30 samples on FD, 3 on classic).
  bool accelerometer(std::size_t element, std::uint64_t index, double accel_mps2, can::CanFrame& out);

 private:
  struct AccelBatch {
    std::uint64_t first = 0;
    int count = 0;
    bool saturated = false;
    std::array<double, kFdAccelBatch> samples{};
  };
  std::vector<std::uint32_t> contact_ids_, accel_ids_;
  std::vector<AccelBatch> accel_;
  CanBusKind kind_;
  std::uint8_t cam_counter_ = 0, status_counter_ = 0, last_cam_counter_ = 0;
  std::uint32_t last_model_time_us_ = 0;
};

/// A received bench frame, checked.
enum class RxVerdict { Ok, WrongLength, BadCrc, BadCounter, NotOurs };
const char* to_string(RxVerdict v);

struct BenchSpeed {
  double motor_speed_rpm = 0.0;
  bool valid = false;
};
enum class BenchCommand : std::uint8_t { None = 0, Run = 1, Pause = 2, Reset = 3 };
struct BenchAngle {
  double cam_angle_rad = 0.0;
  bool valid = false;
};
/// What a bench controller reports of our frames (bench_status).
struct BenchStatus {
  bool heartbeat_lost = false, bad_crc = false, counter = false, cam_state_late = false;
  std::uint16_t frames_checked = 0, faults_seen = 0;
};

class BenchFrameDecoder {
 public:
  RxVerdict speed(const can::CanFrame& f, BenchSpeed& out);
  RxVerdict command(const can::CanFrame& f, BenchCommand& out);
  RxVerdict angle(const can::CanFrame& f, BenchAngle& out);
  RxVerdict bench_status(const can::CanFrame& f, BenchStatus& out);
  static bool is_speed(const can::CanFrame& f);
  static bool is_command(const can::CanFrame& f);
  static bool is_angle(const can::CanFrame& f);
  static bool is_bench_status(const can::CanFrame& f);

 private:
  can::AliveCounterCheck speed_counter_, command_counter_, angle_counter_, status_counter_;
};

}  // namespace valvetrain_hil::runtime
