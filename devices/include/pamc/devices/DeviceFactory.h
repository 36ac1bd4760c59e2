#pragma once
// Opens a tracker or a robot from a source URI, the one place that knows every kind of device:
//   sim://[?seed=N&rate=HZ&motion=NAME&grbm=1&speed=X&noise_mm=S&noise_deg=S&occlusions=R&glitches=R]
//                                                         the simulated studio (R per body per second)
//   replay://PATH[?speed=S]                               a recorded pamc-session/1 file
//   igtl://HOST[:PORT][?tdata=1&map=DEV:BODY,...]         an OpenIGTLink tracking server (net/IgtlTracker.h)
//   realman://HOST[:PORT][?poll_ms=N]                     a Realman arm over JSON/TCP (net/RealmanRobot.h)
// A DeviceContext shared by the calls lets a sim:// tracker and a sim:// robot observe the same
// studio (the first sim:// URI's options create it). Adding a kind of device means one branch
// in openTracker()/openRobot() in DeviceFactory.cpp.
// Errors in a URI (unknown scheme, bad option) throw core::InputError naming the URI; opening does
// not connect: devices connect in start() and report link trouble through status().
// Threading: use a DeviceContext from one thread at a time.

#include "pamc/devices/Robot.h"
#include "pamc/devices/Tracker.h"

#include <map>
#include <memory>
#include <optional>
#include <string>

namespace pamc::devices {

class SimulatedStudioRunner;

struct DeviceUri {
  std::string text;                          // as given
  std::string scheme;                        // "sim", "replay", ...
  std::string target;                        // between "://" and "?": a path or host:port
  std::map<std::string, std::string> query;  // "?a=1&b=2"

  std::optional<std::string> option(const std::string& key) const;
  // The query value as a finite number; InputError naming the URI and key when it is not one.
  std::optional<double> number(const std::string& key) const;
};

DeviceUri parseDeviceUri(const std::string& uri);
// "host:port" of target, the port defaulting when absent; InputError when it is malformed.
std::pair<std::string, int> hostAndPort(const DeviceUri& uri, int default_port);

class DeviceContext {
 public:
  DeviceContext();
  ~DeviceContext();
  // The simulated studio of this context, created from the first sim:// URI's options.
  std::shared_ptr<SimulatedStudioRunner> simulatedStudio(const DeviceUri& uri);

 private:
  std::shared_ptr<SimulatedStudioRunner> studio_;
};

std::shared_ptr<Tracker> openTracker(const std::string& uri, DeviceContext& context);
std::shared_ptr<Robot> openRobot(const std::string& uri, DeviceContext& context);

}  // namespace pamc::devices
