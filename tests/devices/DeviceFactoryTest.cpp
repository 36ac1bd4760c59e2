#include "pamc/core/Errors.h"
#include "pamc/devices/DeviceFactory.h"
#include "pamc/devices/sim/SimulatedDevices.h"

#include <gtest/gtest.h>

using namespace pamc;
using namespace pamc::devices;

TEST(DeviceFactory, ParsesUris) {
  const DeviceUri a = parseDeviceUri("igtl://tracker.local:18944?tdata=1");
  EXPECT_EQ(a.scheme, "igtl");
  EXPECT_EQ(a.target, "tracker.local:18944");
  EXPECT_EQ(a.option("tdata"), "1");
  EXPECT_EQ(hostAndPort(a, 1), (std::pair<std::string, int>{"tracker.local", 18944}));
  EXPECT_EQ(hostAndPort(parseDeviceUri("realman://192.168.1.18"), 8080).second, 8080);
  EXPECT_THROW(hostAndPort(parseDeviceUri("realman://host:99999"), 8080), core::InputError);
  EXPECT_EQ(parseDeviceUri("replay:///tmp/a b.jsonl?speed=4").target, "/tmp/a b.jsonl");
  EXPECT_DOUBLE_EQ(*parseDeviceUri("sim://?seed=4&rate=100").number("rate"), 100.0);
  EXPECT_THROW(parseDeviceUri("sim://?rate=fast").number("rate"), core::InputError);
  EXPECT_THROW(parseDeviceUri("no-scheme"), core::InputError);
}

TEST(DeviceFactory, SimTrackerAndRobotShareTheContextsStudio) {
  DeviceContext context;
  auto tracker = openTracker("sim://?seed=9&motion=circle", context);
  auto robot = openRobot("sim://", context);
  ASSERT_TRUE(tracker && robot);
  EXPECT_NE(robot->describe().find("rm65b"), std::string::npos);
  const DeviceUri uri = parseDeviceUri("sim://");
  const auto studio = context.simulatedStudio(uri);
  EXPECT_EQ(studio->withStudio([](SimulatedStudio& s) { return s.config().seed; }), 9u);
  EXPECT_EQ(studio->withStudio([](SimulatedStudio& s) { return s.config().gripper_motion; }), GripperMotion::Circle);
}

TEST(DeviceFactory, BadUrisAreInputErrors) {
  DeviceContext context;
  EXPECT_THROW(openTracker("carrier-pigeon://x", context), core::InputError);
  EXPECT_THROW(openTracker("sim://?motion=moonwalk", context), core::InputError);
  EXPECT_THROW(openTracker("sim://?colour=red", context), core::InputError);
  EXPECT_THROW(openRobot("replay://", context), core::InputError);
  EXPECT_THROW(openRobot("replay:///nonexistent/session.jsonl", context), core::InputError);
}
