#include "pamc/devices/Tracker.h"

namespace pamc::devices {

std::optional<core::Pose> bodyInReference(const TrackerFrame& frame, const std::string& body,
                                          const std::string& reference) {
  const auto b = frame.bodies.find(body);
  const auto w = frame.bodies.find(reference);
  if (b == frame.bodies.end() || w == frame.bodies.end() || !b->second || !w->second) return std::nullopt;
  const core::Pose& X_KW = w->second->X_KBody;
  const core::Pose& X_KBody = b->second->X_KBody;
  return X_KW.inverse() * X_KBody;
}

}  // namespace pamc::devices
