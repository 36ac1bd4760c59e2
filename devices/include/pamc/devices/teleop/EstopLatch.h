#pragma once
// The emergency-stop latch of a loop that streams joint targets (teleoperation, take playback).
// The operator's thread latches it before the stop command is sent, and the loop checks it
// immediately before every stream call, so no target follows an e-stop whatever the loop was
// doing. Arming opens it again only when no e-stop came after the operator asked to arm.
//
//   const std::uint64_t seen = latch.count();             // operator: asks to arm
//   if (latch.rearm(seen)) robot->enableStreaming();      // loop thread, arming
//   latch.latch(); robot->stopMotion(Immediate);          // operator: e-stop
//   if (latch.open()) robot->streamJoints(q);             // loop thread, every target
//
// Threading: count() and latch() from any thread; rearm() and open() from the loop thread.

#include <atomic>
#include <cstdint>

namespace pamc::devices {

class EstopLatch {
 public:
  // E-stops so far: taken when the operator asks to arm.
  std::uint64_t count() const { return estops_.load(); }
  // An e-stop: from here on open() is false until the next rearm() with a newer count.
  void latch() { estops_.fetch_add(1); }
  // Arms at the count seen when arming was asked; true when no e-stop has come since.
  bool rearm(std::uint64_t seen) {
    armed_ = seen;
    return seen == estops_.load();
  }
  // Streaming is allowed: armed, and no e-stop since.
  bool open() const { return estops_.load() == armed_; }

 private:
  std::atomic<std::uint64_t> estops_{0};
  std::uint64_t armed_ = ~std::uint64_t{0};  // the count when last armed; none yet
};

}  // namespace pamc::devices
