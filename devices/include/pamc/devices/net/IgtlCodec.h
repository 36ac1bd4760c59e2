#pragma once
// The OpenIGTLink wire format (protocol versions 1 to 3) as pure functions on byte buffers: the
// 58-byte big-endian header, the CRC-64 of the body, the tracking bodies PAMC Studio reads
// (TRANSFORM, POSITION, TDATA, QTDATA, STATUS) and the few it writes (STT_TDATA, STP_TDATA).
// No sockets here, so the parsers can be fuzzed and tested on bytes; IgtlTracker and
// FakeIgtlServer put them on TCP.
//
// Use IgtlStreamParser on a byte stream: feed() whatever a read returned (any split), collect
// the decoded messages; it skips unknown types by their body size, drops messages whose CRC does
// not match, and declares the stream unusable (the caller drops the connection) on a header
// that cannot be OpenIGTLink or a body larger than it is willing to hold.
//
// Threading: none; every function is reentrant, a parser belongs to one thread.

#include "pamc/core/Geometry.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pamc::devices::igtl {

inline constexpr std::size_t kHeaderSize = 58;
inline constexpr std::size_t kTypeSize = 12;
inline constexpr std::size_t kDeviceNameSize = 20;
inline constexpr std::size_t kTDataElementSize = 70;
inline constexpr std::size_t kQtDataElementSize = 50;
inline constexpr std::size_t kSttTDataSize = 36;
inline constexpr std::size_t kDefaultMaxBodyBytes = 1u << 20;

using Bytes = std::vector<std::uint8_t>;

struct Header {
  std::uint16_t version = 1;
  std::string type;    // e.g. "TRANSFORM", without the NUL padding
  std::string device;  // e.g. "StylusToTracker"
  std::uint64_t timestamp = 0;  // upper 32 bits seconds, lower 32 bits fraction of a second
  std::uint64_t body_size = 0;
  std::uint64_t crc = 0;

  double timeSeconds() const;
};

// CRC-64 ECMA-182 as OpenIGTLink computes it (polynomial 0x42F0E1EBA9EA3693, no reflection,
// initial value 0, no final xor); pass a previous value to continue over several buffers.
std::uint64_t crc64(std::span<const std::uint8_t> data, std::uint64_t crc = 0);

std::uint64_t timestampFromSeconds(double t_s);

// Reads the first kHeaderSize bytes. Returns false and says why in *error when the bytes cannot
// be an OpenIGTLink header (too short, unknown version, type or device name not printable text).
bool parseHeader(std::span<const std::uint8_t> bytes, Header& header, std::string* error);

enum class Kind { Transform, Position, TData, QtData, Status, StartTData, StopTData, Unknown };

struct ToolPose {
  std::string name;     // the header's device name for TRANSFORM/POSITION, the element's for TDATA
  core::Pose X_KTool;   // the tool in the server's tracker frame (mm)
};

struct Message {
  Header header;
  Kind kind = Kind::Unknown;
  std::vector<ToolPose> tools;       // TRANSFORM/POSITION: one; TDATA/QTDATA: one per element
  int status_code = 0;               // STATUS
  std::string status_text;           // STATUS
  std::uint32_t resolution_ms = 0;   // STT_TDATA
};

Kind kindOf(const std::string& type);

// Decodes a body whose header has been read (CRC not checked here: see bodyCrcMatches). For
// version 2 and later the extended header and the metadata are removed first. Returns false and
// the reason in *error for a malformed body: wrong size, non-finite numbers, a matrix that is not
// a rotation, a quaternion that is not a unit one. Unknown types decode to Kind::Unknown.
bool decodeBody(const Header& header, std::span<const std::uint8_t> body, Message& out,
                std::string* error);

bool bodyCrcMatches(const Header& header, std::span<const std::uint8_t> body);

// Whole messages (header + body, CRC filled in), protocol version 1.
Bytes encodeMessage(const std::string& type, const std::string& device, double t_s,
                    std::span<const std::uint8_t> body);
Bytes encodeTransform(const std::string& device, const core::Pose& X, double t_s);
Bytes encodePosition(const std::string& device, const core::Pose& X, double t_s);
Bytes encodeTData(const std::string& device, const std::vector<ToolPose>& tools, double t_s);
Bytes encodeQtData(const std::string& device, const std::vector<ToolPose>& tools, double t_s);
Bytes encodeStartTData(const std::string& device, std::uint32_t resolution_ms,
                       const std::string& coordinate_name);
Bytes encodeStopTData(const std::string& device);
Bytes encodeStatus(const std::string& device, int code, const std::string& text);

class StreamParser {
 public:
  explicit StreamParser(std::size_t max_body_bytes = kDefaultMaxBodyBytes);

  // Consumes bytes and appends each complete, valid, known message to out. Returns false once
  // the stream is unusable (fatalError() says why); later calls then do nothing.
  bool feed(std::span<const std::uint8_t> bytes, std::vector<Message>& out);
  void reset();

  bool failed() const { return !fatal_.empty(); }
  // True between the first byte of a message and the last one of its body.
  bool midMessage() const { return !buffer_.empty() || have_header_ || skip_left_ > 0; }
  const std::string& fatalError() const { return fatal_; }
  const std::string& lastProblem() const { return last_problem_; }  // latest dropped message
  std::size_t crcMismatches() const { return crc_mismatches_; }
  std::size_t unknownSkipped() const { return unknown_skipped_; }
  std::size_t badBodies() const { return bad_bodies_; }

 private:
  std::size_t max_body_;
  Bytes buffer_;             // header bytes, then body bytes of a known type
  Header header_;
  bool have_header_ = false;
  std::uint64_t skip_left_ = 0;  // bytes still to discard of an unknown type's body
  std::string fatal_;
  std::string last_problem_;
  std::size_t crc_mismatches_ = 0;
  std::size_t unknown_skipped_ = 0;
  std::size_t bad_bodies_ = 0;
};

}  // namespace pamc::devices::igtl
