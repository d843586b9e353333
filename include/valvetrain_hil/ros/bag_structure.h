// A structural check of a ROS bag (format 2.0) before the rosbag API reads it. rosbag trusts
// the lengths in the file: a record or chunk whose length field is corrupt makes it allocate
// what the field says (gigabytes; found by fuzz_bag_reader) or read past the record. This walks
// the records, checks every length against the bytes that are there (and an uncompressed
// chunk's records against the chunk), and says where the file stops being a bag. Only the
// layout is checked; what the records mean is rosbag's.
#pragma once

#include <cstdint>
#include <string>

namespace valvetrain_hil::ros_glue {

struct BagStructure {
  bool ok = true;
  std::string problem;       ///< what is wrong and where (byte offset), when !ok
  std::uint64_t records = 0;  ///< top-level records walked
  bool indexed = false;       ///< the bag header points at an index
};

/// The serialized layout of a message we read, for serialized_fits(): roscpp resizes a string
/// or array to the length its prefix says before it checks the bytes are there, so a corrupt
/// prefix allocates up to 16 GiB. Letters: H std_msgs/Header, 8 a 64-bit field, s string,
/// S string[], F float32[].
namespace layouts {
inline constexpr const char* kAccelerometerBatch = "H88sssF";
inline constexpr const char* kCamState = "H8888";
inline constexpr const char* kSimulationMetadata = "Hssssssss8888SSSS";
inline constexpr const char* kTimeReference = "H8s";
/// Header, orientation (4), its covariance (9), angular velocity (3) and covariance (9),
/// linear acceleration (3) and covariance (9): 37 float64.
inline constexpr const char* kImu = "H8888888888888888888888888888888888888";
}  // namespace layouts
/// Whether the n serialized bytes hold a message of `layout` with every length within them.
bool serialized_fits(const std::uint8_t* data, std::size_t n, const char* layout);

/// Walks the bag at `path` (its whole size is read record by record, not loaded at once).
BagStructure check_bag_structure(const std::string& path);

}  // namespace valvetrain_hil::ros_glue
