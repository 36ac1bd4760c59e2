// The Output panel on the offscreen platform: off by default; on, it says why nothing is sent
// (no robot, no calibration) and sends nothing; with a robot reporting and a calibration it sends
// FreeD D1 packets to the destination (read here with the decoder written from the published
// layout) and counts them; a bad destination is refused with the reason; off stops the packets.
#include "FreedD1Decoder.h"
#include "UdpReceiver.h"

#include "pamc/ui/OutputPanel.h"

#include <QCheckBox>
#include <QCoreApplication>
#include <QLabel>
#include <QLineEdit>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

using namespace pamc;

namespace {

// A robot holding one posture, reporting it at 100 Hz.
class StillRobot final : public devices::Robot {
 public:
  ~StillRobot() override { stop(); }
  std::string describe() const override { return "still"; }
  void start(devices::StateHandler) override {
    running_ = true;
    thread_ = std::thread([this] {
      while (running_) {
        devices::RobotState s;
        s.t_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
        s.joints_rad = {0.1, -0.4, 1.6, 0.2, 1.1, -0.3};
        {
          std::lock_guard lock(mutex_);
          latest_ = s;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
  }
  void stop() override {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  devices::DeviceStatus status() const override {
    devices::DeviceStatus s;
    s.link = running_ ? devices::Link::Connected : devices::Link::Disconnected;
    return s;
  }
  std::optional<devices::RobotState> latestState() const override {
    std::lock_guard lock(mutex_);
    return latest_;
  }
  bool moveJoints(const std::vector<double>&, double) override { return false; }
  bool streamJoints(const std::vector<double>&) override { return false; }
  bool stopMotion(devices::StopKind) override { return false; }
  void enableStreaming() override {}
  bool clearError() override { return false; }

 private:
  std::atomic<bool> running_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::optional<devices::RobotState> latest_;
};

bool waitFor(const std::function<bool()>& condition, double timeout_s = 5.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    QCoreApplication::processEvents();
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return condition();
}

int packetsWithin(pamc::testing::UdpReceiver& receiver, double seconds) {
  int n = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until)
    if (auto d = receiver.receive()) n += pamc::testing::decodeD1(d->bytes) ? 1 : 0;
  return n;
}

}  // namespace

TEST(OutputPanel, SaysWhyNothingIsSentThenSendsAndCounts) {
  pamc::testing::UdpReceiver receiver(0, 0.05);
  core::StudioConfig config;
  config.freed.port = receiver.port();
  config.freed.camera_id = 3;
  ui::OutputPanel panel;
  panel.setConfig(config);
  auto* on = panel.findChild<QCheckBox*>(QStringLiteral("outputOn"));
  auto* destination = panel.findChild<QLineEdit*>(QStringLiteral("outputDestination"));
  auto* state = panel.findChild<QLabel*>(QStringLiteral("outputState"));
  auto* packets = panel.findChild<QLabel*>(QStringLiteral("outputPackets"));
  ASSERT_TRUE(on && destination && state && packets);
  EXPECT_FALSE(panel.isOn());
  EXPECT_EQ(destination->text(), QStringLiteral("127.0.0.1:%1").arg(receiver.port()));
  EXPECT_EQ(state->text(), QStringLiteral("Off"));

  on->setChecked(true);  // as the operator does
  ASSERT_TRUE(panel.isOn());
  ASSERT_TRUE(waitFor([&] { return state->text().contains(QStringLiteral("robot not connected")); }))
      << state->text().toStdString();
  EXPECT_EQ(packetsWithin(receiver, 0.2), 0);

  auto robot = std::make_shared<StillRobot>();
  robot->start(nullptr);
  panel.setRobot(robot);
  ASSERT_TRUE(waitFor([&] { return state->text().contains(QStringLiteral("no calibration active")); }))
      << state->text().toStdString();
  EXPECT_EQ(packetsWithin(receiver, 0.2), 0);

  panel.setCalibration(core::makePose(core::expSO3({0, 0, 0.5}), {600, 400, -300}));
  ASSERT_TRUE(waitFor([&] { return state->text().startsWith(QStringLiteral("Sending to 127.0.0.1:")); }))
      << state->text().toStdString();
  EXPECT_GT(packetsWithin(receiver, 0.3), 5);
  panel.refresh();
  EXPECT_GT(packets->text().toInt(), 5);

  on->setChecked(false);
  EXPECT_FALSE(panel.isOn());
  EXPECT_EQ(state->text(), QStringLiteral("Off"));
  packetsWithin(receiver, 0.05);  // what was on its way
  EXPECT_EQ(packetsWithin(receiver, 0.2), 0);
  robot->stop();
}

TEST(OutputPanel, ABadDestinationIsRefusedWithTheReason) {
  ui::OutputPanel panel;
  auto* destination = panel.findChild<QLineEdit*>(QStringLiteral("outputDestination"));
  auto* on = panel.findChild<QCheckBox*>(QStringLiteral("outputOn"));
  auto* error = panel.findChild<QLabel*>(QStringLiteral("outputError"));
  ASSERT_TRUE(destination && on && error);
  destination->setText(QStringLiteral("render-host"));
  EXPECT_FALSE(panel.setOn(true));
  EXPECT_FALSE(panel.isOn());
  EXPECT_FALSE(on->isChecked());
  EXPECT_TRUE(error->text().contains(QStringLiteral("HOST:PORT"))) << error->text().toStdString();
  destination->setText(QStringLiteral("no-such-host.invalid:40000"));
  EXPECT_FALSE(panel.setOn(true));
  EXPECT_TRUE(panel.statusText().contains(QStringLiteral("no-such-host.invalid"))) << panel.statusText().toStdString();
}
