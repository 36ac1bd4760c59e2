#pragma once
// The event log: what happened to the robot and why, as JSON lines, one per event, flushed as it
// happens so that a crash loses nothing already said (frames-and-formats.md, "Events"):
//   {"time": "2026-12-15T18:00:00.123Z", "t": 12.5, "kind": "halt", "detail": "tracker data stale"}
// The CLI writes one with --events FILE; the studio one per session under the XDG state
// directory, and shows its halts from it.
//
//   auto log = std::make_shared<EventLog>("events.jsonl");
//   log->record(EventKind::Halt, "emergency stop");
//
// Threading: record() may be called from any thread (it locks); a write failure is kept in
// lastError() and never throws out of record().

#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pamc::devices {

enum class EventKind { Arm, Disarm, Engage, Release, Halt, EStop, Mode, Calibration, Device, Take };
std::string_view eventKindName(EventKind kind);
std::optional<EventKind> eventKindFromName(std::string_view name);

struct Event {
  std::string time;  // ISO 8601 UTC, milliseconds
  double t_s = 0.0;  // seconds since the log was opened
  EventKind kind = EventKind::Device;
  std::string detail;
};

class EventLog {
 public:
  // Opens path for appending (creating its folder); throws std::runtime_error naming the path
  // when it cannot be opened.
  explicit EventLog(const std::filesystem::path& path);
  const std::filesystem::path& path() const { return path_; }

  void record(EventKind kind, std::string_view detail);
  std::vector<Event> events() const;  // everything recorded through this object, in order
  std::string lastError() const;

 private:
  std::filesystem::path path_;
  std::chrono::steady_clock::time_point opened_;
  mutable std::mutex mutex_;
  std::ofstream out_;
  std::vector<Event> events_;
  std::string last_error_;
};

// Now in ISO 8601 UTC with milliseconds, as the log writes it: "2026-12-15T18:00:00.123Z".
std::string utcNowWithMilliseconds();

// Reads a JSON-lines event file; throws pamc::core::InputError naming the file, the line and
// the key of the first bad line.
std::vector<Event> readEventLog(const std::filesystem::path& path);

}  // namespace pamc::devices
