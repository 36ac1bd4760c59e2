#pragma once
// Writes every tracker frame and robot state of a session to a pamc-session/1 JSON-lines file as
// it arrives, one flushed line each, so that a session can be replayed or analysed afterwards.
// Wrap a device with recordingTracker()/recordingRobot() to record all it delivers:
//
//   auto recorder = std::make_shared<SessionRecorder>("session.jsonl");
//   auto tracker = recordingTracker(openTracker(uri, context), recorder);
//
// Threading: record() may be called from any thread (a lock keeps lines whole). It never throws:
// after a write error it stops writing and says why in error().

#include "pamc/devices/Robot.h"
#include "pamc/devices/Tracker.h"

#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>

namespace pamc::devices {

class SessionRecorder {
 public:
  // Creates (truncates) the file and writes the header; std::runtime_error naming the path if it
  // cannot be opened.
  explicit SessionRecorder(const std::filesystem::path& path);

  bool record(const TrackerFrame& frame);
  bool record(const RobotState& state);
  std::size_t linesWritten() const;
  std::string error() const;

 private:
  bool writeLine(const std::string& line);

  mutable std::mutex mutex_;
  std::filesystem::path path_;
  std::ofstream out_;
  std::size_t lines_ = 0;
  std::string error_;
};

// Decorators: the device behaves as before and every frame/state also goes to the recorder,
// before the caller's handler sees it.
std::shared_ptr<Tracker> recordingTracker(std::shared_ptr<Tracker> tracker, std::shared_ptr<SessionRecorder> recorder);
std::shared_ptr<Robot> recordingRobot(std::shared_ptr<Robot> robot, std::shared_ptr<SessionRecorder> recorder);

}  // namespace pamc::devices
