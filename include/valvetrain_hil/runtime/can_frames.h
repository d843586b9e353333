// The model's outputs as the frames of the bus contract (config/valvetrain_hil.dbc), and the
// bench's frames as inputs, through the C code cantools generates from that DBC. Physical
// values are rounded to the signal's resolution and saturated at its range (never wrapped);
// the protected frames get their alive counter and CRC here, and received ones are checked.
#pragma once

#include "valvetrain_hil/can/can_bus.h"
#include "valvetrain_hil/can/crc8_j1850.h"
#include "valvetrain_hil/model/simulation_output.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace valvetrain_hil::runtime {

/// Data IDs of the protected frames (the DBC's comments).
inline constexpr std::uint8_t kCamStateDataId = 0x01, kStatusDataId = 0x02, kBenchSpeedDataId = 0x10,
                              kBenchCommandDataId = 0x11;

/// What the status frame says.
struct CanStatus {
  std::uint8_t state = 0;  ///< 0 running, 1 paused, 2 stopped, 3 solver error
  bool degraded = false;
  std::uint8_t degraded_reason = 0;  ///< the DBC's value table
  std::uint8_t speed_source = 0;
  std::uint64_t deadline_misses = 0, solver_errors = 0, ring_drops = 0;
};

class CanFrameEncoder {
 public:
  /// Element frames follow the layout's element names (In.1 -> vt_contact_in_1 ...).
  /// @throws std::invalid_argument for an element the DBC has no frame for
  explicit CanFrameEncoder(const model::OutputLayout& layout);

  /// With the model's drive torque as it is (a log of the run)...
  can::CanFrame cam_state(const model::Sample& s);
  /// ... or with the torque for the bench drive and its valid flag (SafeTorque).
  can::CanFrame cam_state(const model::Sample& s, double drive_torque_Nm, bool torque_valid);
  can::CanFrame contact(const model::Sample& s, std::size_t element) const;
  can::CanFrame status(const CanStatus& st);
  /// Adds one 10 kHz accelerometer sample of `element` (index on the 10 kHz grid); true when a
  /// frame of 20 samples is complete in `out`.
  bool accelerometer(std::size_t element, std::uint64_t index, double accel_mps2, can::CanFrame& out);

 private:
  struct AccelBatch {
    std::uint64_t first = 0;
    int count = 0;
    bool saturated = false;
    std::array<double, 20> samples{};
  };
  std::vector<std::uint32_t> contact_ids_, accel_ids_;
  std::vector<AccelBatch> accel_;
  std::uint8_t cam_counter_ = 0, status_counter_ = 0;
};

/// A received bench frame, checked.
enum class RxVerdict { Ok, WrongLength, BadCrc, BadCounter, NotOurs };
const char* to_string(RxVerdict v);

struct BenchSpeed {
  double motor_speed_rpm = 0.0;
  bool valid = false;
};
enum class BenchCommand : std::uint8_t { None = 0, Run = 1, Pause = 2, Reset = 3 };

class BenchFrameDecoder {
 public:
  RxVerdict speed(const can::CanFrame& f, BenchSpeed& out);
  RxVerdict command(const can::CanFrame& f, BenchCommand& out);
  static bool is_speed(const can::CanFrame& f);
  static bool is_command(const can::CanFrame& f);

 private:
  can::AliveCounterCheck speed_counter_, command_counter_;
};

}  // namespace valvetrain_hil::runtime
