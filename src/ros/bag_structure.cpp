#include "valvetrain_hil/ros/bag_structure.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <vector>

namespace valvetrain_hil::ros_glue {

namespace {
// The bag format 2.0 (wiki.ros.org/Bags/Format/2.0): "#ROSBAG V2.0\n", then records of
// <header_len u32><header: fields <len u32><name>=<value>><data_len u32><data>.
constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicLength = sizeof kMagic - 1;
constexpr std::uint8_t kOpBagHeader = 0x03, kOpIndexData = 0x04, kOpChunk = 0x05, kOpChunkInfo = 0x06;
// No real chunk is near this when uncompressed (rosbag's default chunk threshold is 768 KiB).
constexpr std::uint64_t kMaxChunkBytes = 1ull << 30;

std::uint32_t u32(const unsigned char* p) { return p[0] | p[1] << 8 | p[2] << 16 | static_cast<std::uint32_t>(p[3]) << 24; }

struct Header {
  int op = -1;
  std::string compression;
  std::uint64_t size = 0, index_pos = 0, chunk_pos = 0, count = 0;
  bool has_size = false, has_count = false;
};

/// Parses a record header's fields; "" or what is wrong.
std::string parse_header(const unsigned char* h, std::uint32_t n, Header& out) {
  std::uint32_t at = 0;
  while (at < n) {
    if (n - at < 4) return "a header field's length is cut off";
    const std::uint32_t len = u32(h + at);
    at += 4;
    if (len > n - at) return "a header field of " + std::to_string(len) + " bytes overruns its header";
    const auto* f = h + at;
    const auto* eq = static_cast<const unsigned char*>(std::memchr(f, '=', len));
    if (!eq) return "a header field without '='";
    const std::string name(reinterpret_cast<const char*>(f), static_cast<std::size_t>(eq - f));
    const unsigned char* v = eq + 1;
    const std::size_t vlen = len - static_cast<std::size_t>(v - f);
    if (name == "op" && vlen == 1) out.op = v[0];
    if (name == "compression") out.compression.assign(reinterpret_cast<const char*>(v), vlen);
    if (name == "size" && vlen == 4) {
      out.size = u32(v);
      out.has_size = true;
    }
    if (name == "index_pos" && vlen == 8) out.index_pos = u32(v) | static_cast<std::uint64_t>(u32(v + 4)) << 32;
    if (name == "chunk_pos" && vlen == 8) out.chunk_pos = u32(v) | static_cast<std::uint64_t>(u32(v + 4)) << 32;
    if (name == "count" && vlen == 4) {
      out.count = u32(v);
      out.has_count = true;
    }
    at += len;
  }
  return "";
}

/// Records in [p, p + n): each header and data length within the span; their offsets into
/// `starts`. "" or what is wrong.
std::string walk_records(const unsigned char* p, std::uint64_t n, std::uint64_t base, std::vector<std::uint64_t>& starts) {
  std::uint64_t at = 0;
  starts.clear();
  while (at < n) {
    starts.push_back(at);
    const std::string where = " at byte " + std::to_string(base + at);
    if (n - at < 4) return "a record's header length is cut off" + where;
    const std::uint32_t hl = u32(p + at);
    if (hl > n - at - 4) return "a record header of " + std::to_string(hl) + " bytes overruns its chunk" + where;
    Header h;
    if (std::string e = parse_header(p + at + 4, hl, h); !e.empty()) return e + where;
    at += 4 + static_cast<std::uint64_t>(hl);
    if (n - at < 4) return "a record's data length is cut off" + where;
    const std::uint32_t dl = u32(p + at);
    if (dl > n - at - 4) return "record data of " + std::to_string(dl) + " bytes overruns its chunk" + where;
    at += 4 + static_cast<std::uint64_t>(dl);
  }
  return "";
}
}  // namespace

bool serialized_fits(const std::uint8_t* data, std::size_t n, const char* layout) {
  std::size_t at = 0;
  const auto take = [&](std::uint64_t bytes) {
    if (bytes > n - at) return false;
    at += static_cast<std::size_t>(bytes);
    return true;
  };
  const auto length = [&](std::uint64_t& len) {
    if (n - at < 4) return false;
    len = u32(data + at);
    at += 4;
    return true;
  };
  const auto string = [&] {
    std::uint64_t len = 0;
    return length(len) && take(len);
  };
  for (const char* c = layout; *c; ++c) {
    std::uint64_t len = 0;
    switch (*c) {
      case 'H':  // seq, stamp (sec, nsec), frame_id
        if (!take(12) || !string()) return false;
        break;
      case '8':
        if (!take(8)) return false;
        break;
      case 's':
        if (!string()) return false;
        break;
      case 'S':
        if (!length(len) || len > (n - at) / 4) return false;  // each at least its own prefix
        for (std::uint64_t i = 0; i < len; ++i)
          if (!string()) return false;
        break;
      case 'F':
        if (!length(len) || !take(4 * len)) return false;
        break;
      default:
        return false;
    }
  }
  return true;
}

BagStructure check_bag_structure(const std::string& path) {
  BagStructure out;
  const auto fail = [&](const std::string& what) {
    out.ok = false;
    out.problem = what;
    return out;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot be opened for reading");
  in.seekg(0, std::ios::end);
  const auto end = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  char magic[kMagicLength];
  if (end < kMagicLength || !in.read(magic, kMagicLength) || std::memcmp(magic, kMagic, kMagicLength) != 0)
    return fail(end == 0 ? "the file is empty" : "it does not start with \"#ROSBAG V2.0\" (not a bag of format 2.0)");
  std::uint64_t at = kMagicLength;
  std::vector<unsigned char> buf;
  // The last chunk's record offsets (uncompressed) or size (compressed): rosbag reads a message
  // at the offset its index entry gives, unchecked; and where every chunk starts.
  std::vector<std::uint64_t> chunk_records, chunk_starts;
  std::uint64_t chunk_size = 0;
  bool chunk_compressed = false;
  while (at < end) {
    const std::string where = " at byte " + std::to_string(at);
    unsigned char len[4];
    if (end - at < 4 || !in.read(reinterpret_cast<char*>(len), 4)) return fail("the file ends inside a record" + where);
    const std::uint32_t hl = u32(len);
    if (hl > end - at - 4) return fail("a record header of " + std::to_string(hl) + " bytes runs past the end of the file" + where);
    buf.resize(hl);
    if (!in.read(reinterpret_cast<char*>(buf.data()), hl)) return fail("the file ends inside a record header" + where);
    Header h;
    if (std::string e = parse_header(buf.data(), hl, h); !e.empty()) return fail(e + where);
    if (h.op < 0) return fail("a record without an op field" + where);
    at += 4 + static_cast<std::uint64_t>(hl);
    if (end - at < 4 || !in.read(reinterpret_cast<char*>(len), 4)) return fail("the file ends before a record's data" + where);
    const std::uint32_t dl = u32(len);
    at += 4;
    if (dl > end - at) return fail("record data of " + std::to_string(dl) + " bytes runs past the end of the file" + where);
    if (h.op == kOpBagHeader) {
      out.indexed = h.index_pos != 0;
      if (h.index_pos > end) return fail("the bag header's index position " + std::to_string(h.index_pos) + " is past the end of the file");
    }
    if (h.op == kOpChunkInfo && std::find(chunk_starts.begin(), chunk_starts.end(), h.chunk_pos) == chunk_starts.end())
      return fail("a chunk info points at byte " + std::to_string(h.chunk_pos) + ", where no chunk starts" + where);
    if (h.op == kOpIndexData) {
      // Version 1: count entries of (time sec, nsec, offset into the chunk), 12 bytes each.
      if (!h.has_count || h.count * 12 != dl)
        return fail("an index record's " + std::to_string(h.count) + " entries do not fill its " + std::to_string(dl) +
                    " bytes" + where);
      buf.resize(dl);
      if (!in.read(reinterpret_cast<char*>(buf.data()), dl)) return fail("the file ends inside an index record" + where);
      for (std::uint64_t e = 0; e < h.count; ++e) {
        const std::uint64_t offset = u32(buf.data() + 12 * e + 8);
        const bool ok = chunk_compressed ? offset < chunk_size
                                         : std::binary_search(chunk_records.begin(), chunk_records.end(), offset);
        if (!ok)
          return fail("an index entry points at offset " + std::to_string(offset) +
                      " of its chunk, where no message record starts" + where);
      }
      at += dl;
      ++out.records;
      continue;
    }
    if (h.op == kOpChunk) {
      chunk_starts.push_back(at - 8 - hl);
      chunk_size = h.size;
      chunk_compressed = h.compression != "none";
      chunk_records.clear();
      if (!h.has_size || h.size > kMaxChunkBytes)
        return fail("a chunk's uncompressed size " + std::to_string(h.size) + " is missing or implausible" + where);
      if (h.compression == "none") {
        if (h.size != dl) return fail("an uncompressed chunk says " + std::to_string(h.size) + " bytes but holds " + std::to_string(dl) + where);
        buf.resize(dl);
        if (!in.read(reinterpret_cast<char*>(buf.data()), dl)) return fail("the file ends inside a chunk" + where);
        if (std::string e = walk_records(buf.data(), dl, at, chunk_records); !e.empty()) return fail(e);
        at += dl;
        ++out.records;
        continue;
      }
    }
    in.seekg(static_cast<std::streamoff>(at + dl));
    at += dl;
    ++out.records;
  }
  return out;
}

}  // namespace valvetrain_hil::ros_glue
