#include "CliArgs.h"
#include "CliNumbers.h"
#include "Commands.h"

#include "pamc/devices/DeviceFactory.h"
#include "pamc/devices/net/FakeIgtlServer.h"
#include "pamc/devices/sim/SimulatedDevices.h"

#include "pamc/core/Formats.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <mutex>
#include <thread>

namespace pamc::cli {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void onTrackerSignal(int) { g_interrupted = true; }

}  // namespace

// Serves a tracker over OpenIGTLink: the simulated studio's frames (or any tracker source URI),
// or the built-in deterministic motion with --source simple. Runs until SIGINT/SIGTERM or
// --duration; prints {"port": P} on stdout once it listens (useful with --port 0).
//   --follow-robot URI  the simulated studio's arm stands where that robot reports (a fake-robot:
//                       realman://...), so the tracker sees the CRBM on the arm being driven
//   --separate-bodies   each frame sends one body in turn: every body in its own message with its
//                       own timestamp, as trackers that stream their tools apart
//   --truth FILE        writes the simulated studio's hidden answer (pamc-sim-truth/1) at start
int runFakeTracker(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--port", "--host", "--source", "--rate", "--duration", "--follow-robot", "--truth"},
                        {"--separate-bodies"});
  if (!options.positional().empty()) throw UsageError("fake-tracker: unexpected argument " + options.positional().front());
  const double port = parseNumber(options.value("--port").value_or("18944"), "fake-tracker --port");
  if (port < 0 || port > 65535 || port != static_cast<int>(port))
    throw UsageError("fake-tracker --port: expected 0 to 65535, got \"" + *options.value("--port") + "\"");
  const std::string source = options.value("--source").value_or("sim://");
  const double rate = parseNumber(options.value("--rate").value_or("300"), "fake-tracker --rate");
  if (rate <= 0 || rate > 2000) throw UsageError("fake-tracker --rate: expected (0, 2000] Hz");
  const double duration = parseNumber(options.value("--duration").value_or("0"), "fake-tracker --duration");
  const bool separate = options.has("--separate-bodies");

  devices::FakeIgtlServerOptions server_options;
  server_options.host = options.value("--host").value_or("127.0.0.1");
  server_options.port = static_cast<std::uint16_t>(port);
  server_options.rate_hz = rate;
  devices::DeviceContext context;
  std::shared_ptr<devices::Tracker> tracker;
  std::shared_ptr<devices::SimulatedStudioRunner> studio;
  if (source == "simple") server_options.source = devices::simpleMotionFrame;
  else tracker = devices::openTracker(source, context);
  const bool simulated = source != "simple" && devices::parseDeviceUri(source).scheme == "sim";
  if (simulated) studio = context.simulatedStudio(devices::parseDeviceUri(source));
  if ((options.value("--follow-robot") || options.value("--truth")) && !studio)
    throw UsageError("fake-tracker: --follow-robot and --truth need a sim:// source");
  if (const auto path = options.value("--truth")) {
    const devices::StudioTruth truth = studio->withStudio([](devices::SimulatedStudio& s) { return s.truth(); });
    core::writeFileAtomically(*path, studioTruthJson(truth).dump(1) + "\n");
  }
  std::shared_ptr<devices::Robot> followed;
  if (const auto uri = options.value("--follow-robot")) {
    followed = devices::openRobot(*uri, context);
    if (devices::parseDeviceUri(*uri).scheme == "sim")
      throw UsageError("fake-tracker --follow-robot: expected another robot than the simulated studio's own");
  }

  devices::FakeIgtlServer server(server_options);
  server.start();
  std::mutex turn_mutex;
  std::size_t turn = 0;  // --separate-bodies: whose turn it is
  if (tracker)
    tracker->start([&](const devices::TrackerFrame& frame) {
      if (!separate) return server.publish(frame);
      std::lock_guard lock(turn_mutex);
      if (frame.bodies.empty()) return;
      auto it = frame.bodies.begin();
      std::advance(it, static_cast<std::ptrdiff_t>(turn++ % frame.bodies.size()));
      if (!it->second) return;  // not visible: nothing of it is sent
      devices::TrackerFrame one;
      one.t_s = frame.t_s;
      one.bodies[it->first] = it->second;
      server.publish(one);
    });
  if (followed) followed->start([](const devices::RobotState&) {});
  std::cout << nlohmann::json{{"port", server.port()}}.dump() << '\n' << std::flush;
  std::cerr << "pamc-cli: fake-tracker: serving " << (tracker ? tracker->describe() : "simple motion")
            << " over OpenIGTLink on " << server_options.host << ':' << server.port()
            << (followed ? ", the arm following " + followed->describe() : std::string()) << '\n';

  std::signal(SIGINT, onTrackerSignal);
  std::signal(SIGTERM, onTrackerSignal);
  const auto t0 = std::chrono::steady_clock::now();
  double placed_t = -1e300;
  bool mismatch_reported = false;
  while (!g_interrupted &&
         (duration <= 0 || std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < duration)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(followed ? 2 : 20));
    if (!followed) continue;
    const auto state = followed->latestState();
    if (!state || state->t_s == placed_t) continue;
    placed_t = state->t_s;
    const Eigen::Map<const core::JointVector> q(state->joints_rad.data(), static_cast<Eigen::Index>(state->joints_rad.size()));
    const bool placed = studio->withStudio([&](devices::SimulatedStudio& s) {
      if (q.size() != s.robotModel().dof() || !q.allFinite()) return false;
      s.placeRobot(q);
      return true;
    });
    if (!placed && !mismatch_reported) {
      mismatch_reported = true;
      std::cerr << "pamc-cli: fake-tracker --follow-robot: " << followed->describe() << " reports "
                << state->joints_rad.size() << " joints (or non-finite ones) that do not fit the simulated arm; not followed\n";
    }
  }
  if (followed) followed->stop();
  if (tracker) tracker->stop();
  server.stop();
  return 0;
}

}  // namespace pamc::cli
