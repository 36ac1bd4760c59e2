#include "CliArgs.h"
#include "CliNumbers.h"
#include "Commands.h"

#include "pamc/core/Formats.h"
#include "pamc/devices/DeviceFactory.h"
#include "pamc/devices/session/SessionRecorder.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <iostream>
#include <mutex>

namespace pamc::cli {

// Prints tracker frames as JSON lines, {"t": s, "bodies": {"name": 4x4 (camera frame, mm) or null}}.
int runTrack(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--source", "--count", "--timeout", "--record"});
  if (!options.positional().empty()) throw UsageError("track: unexpected argument " + options.positional().front());
  const std::string source = options.required("--source");
  const int count = parseCount(options.value("--count").value_or("10"), "track --count");
  const double timeout_s = parseNumber(options.value("--timeout").value_or("10"), "track --timeout");

  devices::DeviceContext context;
  std::shared_ptr<devices::Tracker> tracker = devices::openTracker(source, context);
  if (const auto record = options.value("--record"))
    tracker = devices::recordingTracker(tracker, std::make_shared<devices::SessionRecorder>(*record));

  std::mutex mutex;
  std::condition_variable arrived;
  std::deque<devices::TrackerFrame> queue;
  tracker->start([&](const devices::TrackerFrame& frame) {
    {
      std::lock_guard lock(mutex);
      queue.push_back(frame);
    }
    arrived.notify_one();
  });
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(timeout_s));
  int printed = 0;
  while (printed < count) {
    std::unique_lock lock(mutex);
    if (!arrived.wait_until(lock, deadline, [&] { return !queue.empty(); })) break;
    const devices::TrackerFrame frame = std::move(queue.front());
    queue.pop_front();
    lock.unlock();
    nlohmann::json bodies = nlohmann::json::object();
    for (const auto& [name, observation] : frame.bodies)
      bodies[name] = observation ? core::poseToJson(observation->X_KBody) : nlohmann::json(nullptr);
    std::cout << nlohmann::json{{"t", frame.t_s}, {"bodies", std::move(bodies)}}.dump() << '\n' << std::flush;
    ++printed;
  }
  const devices::DeviceStatus status = tracker->status();
  tracker->stop();
  if (printed < count) {
    std::cerr << "pamc-cli: track: " << source << ": got " << printed << " of " << count << " frames in "
              << timeout_s << " s" << (status.last_error.empty() ? "" : " (" + status.last_error + ")") << '\n';
    return 1;
  }
  return 0;
}

}  // namespace pamc::cli
