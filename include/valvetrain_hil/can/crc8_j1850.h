// End-to-end protection of the safety-relevant frames (config/valvetrain_hil.dbc): CRC-8 SAE
// J1850 (polynomial 0x1D, initial value 0xFF, final XOR 0xFF; check value 0x4B for the ASCII
// bytes "123456789") over the frame's data ID and its bytes 1..n-1, and a 4-bit alive counter.
#pragma once

#include <cstddef>
#include <cstdint>

namespace valvetrain_hil::can {

inline std::uint8_t crc8_j1850_update(std::uint8_t crc, std::uint8_t byte) {
  crc ^= byte;
  for (int bit = 0; bit < 8; ++bit) crc = static_cast<std::uint8_t>((crc & 0x80u) ? (crc << 1) ^ 0x1Du : crc << 1);
  return crc;
}

inline std::uint8_t crc8_j1850(const std::uint8_t* data, std::size_t n) {
  std::uint8_t crc = 0xFF;
  for (std::size_t i = 0; i < n; ++i) crc = crc8_j1850_update(crc, data[i]);
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

/// The CRC of a protected frame: over its data ID, then bytes 1..length-1 (byte 0 holds it).
inline std::uint8_t frame_crc(std::uint8_t data_id, const std::uint8_t* frame, std::size_t length) {
  std::uint8_t crc = crc8_j1850_update(0xFF, data_id);
  for (std::size_t i = 1; i < length; ++i) crc = crc8_j1850_update(crc, frame[i]);
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

/// The receiving side of an alive counter: the next frame must carry the previous value + 1
/// (mod 16). The first frame is accepted as it comes.
class AliveCounterCheck {
 public:
  /// True when `counter` follows the last accepted one (and accepts it).
  bool accept(std::uint8_t counter) {
    counter &= 0x0F;
    const bool ok = !seen_ || counter == ((last_ + 1) & 0x0F);
    last_ = counter;
    seen_ = true;
    return ok;
  }
  void reset() { seen_ = false; }

 private:
  std::uint8_t last_ = 0;
  bool seen_ = false;
};

}  // namespace valvetrain_hil::can
