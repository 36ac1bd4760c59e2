#pragma once
// The health of one device as the operator sees it: connected or not, how fast data arrives,
// how late it is, and the last error in words.

#include <string>

namespace pamc::devices {

enum class Link { Disconnected, Connecting, Connected, Failed };

struct DeviceStatus {
  Link link = Link::Disconnected;
  double rate_hz = 0.0;        // frames or states per second over the last second
  double latency_ms = 0.0;     // age of the newest data when it was handed out
  std::string last_error;      // empty when there is none
};

}  // namespace pamc::devices
