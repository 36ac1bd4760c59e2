#include "pamc/devices/net/IgtlCodec.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace pamc::devices::igtl {

namespace {

constexpr std::uint64_t kPolynomial = 0x42F0E1EBA9EA3693ULL;

constexpr std::array<std::uint64_t, 256> makeCrcTable() {
  std::array<std::uint64_t, 256> table{};
  for (std::uint64_t i = 0; i < 256; ++i) {
    std::uint64_t c = i << 56;
    for (int k = 0; k < 8; ++k) c = (c & (1ULL << 63)) ? (c << 1) ^ kPolynomial : (c << 1);
    table[i] = c;
  }
  return table;
}
constexpr auto kCrcTable = makeCrcTable();

std::uint64_t readU(std::span<const std::uint8_t> b, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | b[at + i];
  return v;
}
float readF32(std::span<const std::uint8_t> b, std::size_t at) {
  return std::bit_cast<float>(static_cast<std::uint32_t>(readU(b, at, 4)));
}
void writeU(Bytes& out, std::uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void writeF32(Bytes& out, double v) { writeU(out, std::bit_cast<std::uint32_t>(static_cast<float>(v)), 4); }
void writeName(Bytes& out, const std::string& s, std::size_t size) {
  for (std::size_t i = 0; i < size; ++i) out.push_back(i < s.size() ? static_cast<std::uint8_t>(s[i]) : 0);
}

// Fixed-size text field: up to the first NUL. False when a byte before it is not printable.
bool readName(std::span<const std::uint8_t> b, std::size_t at, std::size_t size, std::string& out) {
  out.clear();
  for (std::size_t i = 0; i < size; ++i) {
    const std::uint8_t c = b[at + i];
    if (c == 0) break;
    if (c < 0x20 || c > 0x7e) return false;
    out.push_back(static_cast<char>(c));
  }
  return true;
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

// The 12 floats of TRANSFORM and TDATA: the three rotation columns, then the translation.
bool poseFromMatrix(std::span<const std::uint8_t> b, std::size_t at, core::Pose& X, std::string& error) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 3; ++row) {
      const double v = readF32(b, at + 4 * (3 * col + row));
      if (!std::isfinite(v)) {
        error = "non-finite matrix entry (" + std::to_string(row) + "," + std::to_string(col) + ")";
        return false;
      }
      (col < 3 ? R(row, col) : t(row)) = v;
    }
  // float32 carries about 7 digits: the rotation check of the core applies as is.
  if (const auto defect = core::rotationDefect(R)) {
    error = "rotation block is not a rotation: " + *defect;
    return false;
  }
  X = core::makePose(core::nearestRotation(R), t);
  return true;
}

// Position (3 floats) and quaternion x, y, z[, w] (w derived when only three are sent).
bool poseFromPositionQuaternion(std::span<const std::uint8_t> b, std::size_t at, int quaternion_terms,
                                core::Pose& X, std::string& error) {
  double v[7] = {0, 0, 0, 0, 0, 0, 1};
  for (int i = 0; i < 3 + quaternion_terms; ++i) {
    v[i] = readF32(b, at + 4 * i);
    if (!std::isfinite(v[i])) {
      error = "non-finite number at float " + std::to_string(i);
      return false;
    }
  }
  if (quaternion_terms == 3) {
    const double s = v[3] * v[3] + v[4] * v[4] + v[5] * v[5];
    if (s > 1.0 + 1e-3) {
      error = "quaternion x, y, z have norm " + std::to_string(std::sqrt(s)) + " > 1";
      return false;
    }
    v[6] = std::sqrt(std::max(0.0, 1.0 - s));
  }
  Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > 1e-3) {
    error = "quaternion norm " + std::to_string(norm) + " is not 1";
    return false;
  }
  q.normalize();
  X = core::makePose(q.toRotationMatrix(), Eigen::Vector3d(v[0], v[1], v[2]));
  return true;
}

void writeMatrix(Bytes& out, const core::Pose& X) {
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 3; ++row) writeF32(out, col < 3 ? X.linear()(row, col) : X.translation()(row));
}
void writePositionQuaternion(Bytes& out, const core::Pose& X) {
  const Eigen::Quaterniond q = core::quaternionOf(X.linear());
  for (int i = 0; i < 3; ++i) writeF32(out, X.translation()(i));
  writeF32(out, q.x());
  writeF32(out, q.y());
  writeF32(out, q.z());
  writeF32(out, q.w());
}

}  // namespace

double Header::timeSeconds() const {
  return static_cast<double>(timestamp >> 32) + static_cast<double>(timestamp & 0xffffffffULL) / 4294967296.0;
}

std::uint64_t crc64(std::span<const std::uint8_t> data, std::uint64_t crc) {
  for (const std::uint8_t byte : data) crc = kCrcTable[((crc >> 56) ^ byte) & 0xff] ^ (crc << 8);
  return crc;
}

std::uint64_t timestampFromSeconds(double t_s) {
  if (!std::isfinite(t_s) || t_s <= 0) return 0;
  if (t_s >= 4294967296.0) return std::numeric_limits<std::uint64_t>::max();
  const double whole = std::floor(t_s);
  const auto fraction = static_cast<std::uint64_t>(std::min((t_s - whole) * 4294967296.0, 4294967295.0));
  return (static_cast<std::uint64_t>(whole) << 32) | fraction;
}

bool parseHeader(std::span<const std::uint8_t> bytes, Header& header, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (bytes.size() < kHeaderSize)
    return fail("header needs " + std::to_string(kHeaderSize) + " bytes, got " + std::to_string(bytes.size()));
  header.version = static_cast<std::uint16_t>(readU(bytes, 0, 2));
  if (header.version < 1 || header.version > 3)
    return fail("unsupported OpenIGTLink version " + std::to_string(header.version));
  if (!readName(bytes, 2, kTypeSize, header.type) || header.type.empty())
    return fail("message type is not printable text");
  if (!readName(bytes, 14, kDeviceNameSize, header.device))
    return fail("device name of a " + header.type + " message is not printable text");
  header.timestamp = readU(bytes, 34, 8);
  header.body_size = readU(bytes, 42, 8);
  header.crc = readU(bytes, 50, 8);
  return true;
}

Kind kindOf(const std::string& type) {
  if (type == "TRANSFORM") return Kind::Transform;
  if (type == "POSITION") return Kind::Position;
  if (type == "TDATA") return Kind::TData;
  if (type == "QTDATA") return Kind::QtData;
  if (type == "STATUS") return Kind::Status;
  if (type == "STT_TDATA") return Kind::StartTData;
  if (type == "STP_TDATA") return Kind::StopTData;
  return Kind::Unknown;
}

bool bodyCrcMatches(const Header& header, std::span<const std::uint8_t> body) {
  return body.size() == header.body_size && crc64(body) == header.crc;
}

bool decodeBody(const Header& header, std::span<const std::uint8_t> body, Message& out, std::string* error) {
  std::string why;
  auto fail = [&](const std::string& reason) {
    if (error) *error = header.type + " \"" + header.device + "\": " + reason;
    return false;
  };
  if (body.size() != header.body_size)
    return fail("body has " + std::to_string(body.size()) + " bytes, header says " + std::to_string(header.body_size));
  out = Message{};
  out.header = header;
  out.kind = kindOf(header.type);

  std::span<const std::uint8_t> content = body;
  if (header.version >= 2) {
    if (body.size() < 12) return fail("version 2 body shorter than its 12-byte extended header");
    const std::uint64_t ext = readU(body, 0, 2);
    const std::uint64_t meta_header = readU(body, 2, 2);
    const std::uint64_t meta = readU(body, 4, 4);
    if (ext < 12 || ext + meta_header + meta > body.size())
      return fail("extended header sizes " + std::to_string(ext) + "+" + std::to_string(meta_header) + "+" +
                  std::to_string(meta) + " exceed the body of " + std::to_string(body.size()) + " bytes");
    content = body.subspan(ext, body.size() - ext - meta_header - meta);
  }
  const std::size_t n = content.size();

  switch (out.kind) {
    case Kind::Transform: {
      if (n != 48) return fail("body of " + std::to_string(n) + " bytes, expected 48");
      ToolPose tool{header.device, core::Pose::Identity()};
      if (!poseFromMatrix(content, 0, tool.X_KTool, why)) return fail(why);
      out.tools.push_back(std::move(tool));
      return true;
    }
    case Kind::Position: {
      const int terms = n == 28 ? 4 : n == 24 ? 3 : n == 12 ? 0 : -1;
      if (terms < 0) return fail("body of " + std::to_string(n) + " bytes, expected 12, 24 or 28");
      ToolPose tool{header.device, core::Pose::Identity()};
      if (!poseFromPositionQuaternion(content, 0, terms, tool.X_KTool, why)) return fail(why);
      out.tools.push_back(std::move(tool));
      return true;
    }
    case Kind::TData:
    case Kind::QtData: {
      const bool matrix = out.kind == Kind::TData;
      const std::size_t element = matrix ? kTDataElementSize : kQtDataElementSize;
      if (n % element != 0)
        return fail("body of " + std::to_string(n) + " bytes is not a whole number of " + std::to_string(element) +
                    "-byte elements");
      for (std::size_t at = 0; at < n; at += element) {
        ToolPose tool{"", core::Pose::Identity()};
        const std::string which = "element " + std::to_string(at / element);
        if (!readName(content, at, 20, tool.name)) return fail(which + ": tool name is not printable text");
        const bool ok = matrix ? poseFromMatrix(content, at + 22, tool.X_KTool, why)
                               : poseFromPositionQuaternion(content, at + 22, 4, tool.X_KTool, why);
        if (!ok) return fail(which + " " + quoted(tool.name) + ": " + why);
        out.tools.push_back(std::move(tool));
      }
      return true;
    }
    case Kind::Status: {
      if (n < 30) return fail("body of " + std::to_string(n) + " bytes, expected at least 30");
      out.status_code = static_cast<int>(readU(content, 0, 2));
      for (std::size_t i = 30; i < n && content[i] != 0; ++i)
        out.status_text.push_back(content[i] >= 0x20 && content[i] <= 0x7e ? static_cast<char>(content[i]) : '?');
      return true;
    }
    case Kind::StartTData: {
      if (n < 4) return fail("body of " + std::to_string(n) + " bytes, expected 36");
      out.resolution_ms = static_cast<std::uint32_t>(readU(content, 0, 4));
      return true;
    }
    case Kind::StopTData:
    case Kind::Unknown:
      return true;
  }
  return true;
}

Bytes encodeMessage(const std::string& type, const std::string& device, double t_s,
                    std::span<const std::uint8_t> body) {
  Bytes out;
  out.reserve(kHeaderSize + body.size());
  writeU(out, 1, 2);
  writeName(out, type, kTypeSize);
  writeName(out, device, kDeviceNameSize);
  writeU(out, timestampFromSeconds(t_s), 8);
  writeU(out, body.size(), 8);
  writeU(out, crc64(body), 8);
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

Bytes encodeTransform(const std::string& device, const core::Pose& X, double t_s) {
  Bytes body;
  writeMatrix(body, X);
  return encodeMessage("TRANSFORM", device, t_s, body);
}

Bytes encodePosition(const std::string& device, const core::Pose& X, double t_s) {
  Bytes body;
  writePositionQuaternion(body, X);
  return encodeMessage("POSITION", device, t_s, body);
}

Bytes encodeTData(const std::string& device, const std::vector<ToolPose>& tools, double t_s) {
  Bytes body;
  for (const ToolPose& tool : tools) {
    writeName(body, tool.name, 20);
    body.push_back(2);  // 6D instrument
    body.push_back(0);
    writeMatrix(body, tool.X_KTool);
  }
  return encodeMessage("TDATA", device, t_s, body);
}

Bytes encodeQtData(const std::string& device, const std::vector<ToolPose>& tools, double t_s) {
  Bytes body;
  for (const ToolPose& tool : tools) {
    writeName(body, tool.name, 20);
    body.push_back(2);
    body.push_back(0);
    writePositionQuaternion(body, tool.X_KTool);
  }
  return encodeMessage("QTDATA", device, t_s, body);
}

Bytes encodeStartTData(const std::string& device, std::uint32_t resolution_ms, const std::string& coordinate_name) {
  Bytes body;
  writeU(body, resolution_ms, 4);
  writeName(body, coordinate_name, 32);
  return encodeMessage("STT_TDATA", device, 0.0, body);
}

Bytes encodeStopTData(const std::string& device) { return encodeMessage("STP_TDATA", device, 0.0, {}); }

Bytes encodeStatus(const std::string& device, int code, const std::string& text) {
  Bytes body;
  writeU(body, static_cast<std::uint64_t>(code), 2);
  writeU(body, 0, 8);
  writeName(body, "", 20);
  for (const char c : text) body.push_back(static_cast<std::uint8_t>(c));
  body.push_back(0);
  return encodeMessage("STATUS", device, 0.0, body);
}

StreamParser::StreamParser(std::size_t max_body_bytes) : max_body_(max_body_bytes) {}

void StreamParser::reset() {
  buffer_.clear();
  have_header_ = false;
  skip_left_ = 0;
  fatal_.clear();
}

bool StreamParser::feed(std::span<const std::uint8_t> bytes, std::vector<Message>& out) {
  while (!bytes.empty() && fatal_.empty()) {
    if (skip_left_ > 0) {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(skip_left_, bytes.size()));
      skip_left_ -= n;
      bytes = bytes.subspan(n);
      continue;
    }
    const std::size_t want = have_header_ ? static_cast<std::size_t>(header_.body_size) : kHeaderSize;
    const std::size_t take = std::min(want - buffer_.size(), bytes.size());
    buffer_.insert(buffer_.end(), bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(take));
    bytes = bytes.subspan(take);
    if (buffer_.size() < want) break;

    if (!have_header_) {
      std::string why;
      if (!parseHeader(buffer_, header_, &why)) {
        fatal_ = "not an OpenIGTLink stream: " + why;
        break;
      }
      buffer_.clear();
      if (header_.body_size > max_body_) {
        fatal_ = header_.type + " \"" + header_.device + "\" announces a body of " + std::to_string(header_.body_size) +
                 " bytes, more than the " + std::to_string(max_body_) + " accepted";
        break;
      }
      if (kindOf(header_.type) == Kind::Unknown) {
        ++unknown_skipped_;
        skip_left_ = header_.body_size;
        continue;
      }
      have_header_ = true;
      if (header_.body_size > 0) continue;
    }
    // A whole body of a known type is in buffer_.
    have_header_ = false;
    if (!bodyCrcMatches(header_, buffer_)) {
      ++crc_mismatches_;
      last_problem_ = header_.type + " \"" + header_.device + "\": CRC mismatch, message dropped";
    } else {
      Message message;
      std::string why;
      if (decodeBody(header_, buffer_, message, &why)) {
        out.push_back(std::move(message));
      } else {
        ++bad_bodies_;
        last_problem_ = why + ", message dropped";
      }
    }
    buffer_.clear();
  }
  return fatal_.empty();
}

}  // namespace pamc::devices::igtl
