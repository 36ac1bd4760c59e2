// OpenIGTLink bodies behind a valid header, past the CRC gate: the first 58 bytes are the header
// (its size field patched to the rest), the rest the body, so every body decoder is reached.
#include "pamc/devices/net/IgtlCodec.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pamc::devices::igtl;
  Header header;
  if (!parseHeader(std::span(data, size), header, nullptr)) return 0;
  const std::span<const std::uint8_t> body(data + kHeaderSize, size - kHeaderSize);
  header.body_size = body.size();
  Message m;
  std::string error;
  if (!decodeBody(header, body, m, &error)) {
    if (error.empty()) std::abort();  // a refusal always says why
    return 0;
  }
  for (const ToolPose& t : m.tools) {
    const Eigen::Matrix3d R = t.X_KTool.linear();
    if (!t.X_KTool.matrix().allFinite()) std::abort();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9) std::abort();
  }
  return 0;
}
