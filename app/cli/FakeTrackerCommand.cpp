#include "CliArgs.h"
#include "CliNumbers.h"
#include "Commands.h"

#include "pamc/devices/DeviceFactory.h"
#include "pamc/devices/net/FakeIgtlServer.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <thread>

namespace pamc::cli {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void onTrackerSignal(int) { g_interrupted = true; }

}  // namespace

// Serves a tracker over OpenIGTLink: the simulated studio's frames (or any tracker source URI),
// or the built-in deterministic motion with --source simple. Runs until SIGINT/SIGTERM or
// --duration; prints {"port": P} on stdout once it listens (useful with --port 0).
int runFakeTracker(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--port", "--host", "--source", "--rate", "--duration"});
  if (!options.positional().empty()) throw UsageError("fake-tracker: unexpected argument " + options.positional().front());
  const double port = parseNumber(options.value("--port").value_or("18944"), "fake-tracker --port");
  if (port < 0 || port > 65535 || port != static_cast<int>(port))
    throw UsageError("fake-tracker --port: expected 0 to 65535, got \"" + *options.value("--port") + "\"");
  const std::string source = options.value("--source").value_or("sim://");
  const double rate = parseNumber(options.value("--rate").value_or("300"), "fake-tracker --rate");
  if (rate <= 0 || rate > 2000) throw UsageError("fake-tracker --rate: expected (0, 2000] Hz");
  const double duration = parseNumber(options.value("--duration").value_or("0"), "fake-tracker --duration");

  devices::FakeIgtlServerOptions server_options;
  server_options.host = options.value("--host").value_or("127.0.0.1");
  server_options.port = static_cast<std::uint16_t>(port);
  server_options.rate_hz = rate;
  devices::DeviceContext context;
  std::shared_ptr<devices::Tracker> tracker;
  if (source == "simple") server_options.source = devices::simpleMotionFrame;
  else tracker = devices::openTracker(source, context);

  devices::FakeIgtlServer server(server_options);
  server.start();
  if (tracker) tracker->start([&server](const devices::TrackerFrame& frame) { server.publish(frame); });
  std::cout << nlohmann::json{{"port", server.port()}}.dump() << '\n' << std::flush;
  std::cerr << "pamc-cli: fake-tracker: serving " << (tracker ? tracker->describe() : "simple motion")
            << " over OpenIGTLink on " << server_options.host << ':' << server.port() << '\n';

  std::signal(SIGINT, onTrackerSignal);
  std::signal(SIGTERM, onTrackerSignal);
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_interrupted &&
         (duration <= 0 || std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < duration))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (tracker) tracker->stop();
  server.stop();
  return 0;
}

}  // namespace pamc::cli
