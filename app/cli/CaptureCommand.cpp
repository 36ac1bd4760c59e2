#include "CliArgs.h"
#include "CliNumbers.h"
#include "Commands.h"
#include "StopSignals.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/core/Units.h"
#include "pamc/devices/DeviceFactory.h"
#include "pamc/devices/capture/CaptureSequencer.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <deque>
#include <iostream>
#include <mutex>
#include <thread>

namespace pamc::cli {

namespace {

// Tracker frames handed over from the tracker's thread.
struct FrameMailbox {
  std::mutex mutex;
  std::deque<devices::TrackerFrame> frames;
  std::optional<devices::TrackerFrame> latest;
  void push(const devices::TrackerFrame& frame) {
    std::lock_guard lock(mutex);
    frames.push_back(frame);
    if (frames.size() > 10000) frames.pop_front();
    latest = frame;
  }
  std::deque<devices::TrackerFrame> take() {
    std::lock_guard lock(mutex);
    return std::exchange(frames, {});
  }
  std::optional<devices::TrackerFrame> newest() {
    std::lock_guard lock(mutex);
    return latest;
  }
};

double seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

// capture --tracker URI --robot URI --config STUDIO.json --out SAMPLES.json [--frames N]
//         [--body NAME] [--poses N] [--yes] [--timeout S]
// The studio's capture sequence (devices/capture/CaptureSequencer.h) headless: in place (every
// frame a sample, the robot never commanded), or through N planned, collision-checked postures
// (one sample per posture, the robust mean of its frames) only with --yes. JSON lines on stdout:
// the plan, each posture captured, and the file written. Exit 0 written; 2 unusable (the reason on
// stderr, nothing written); 130 on SIGINT/SIGTERM after stopping a robot it drives.
int runCapture(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--tracker", "--robot", "--config", "--out", "--frames", "--body", "--poses", "--timeout"},
                        {"--yes"});
  if (!options.positional().empty()) throw UsageError("capture: unexpected argument " + options.positional().front());
  const std::string tracker_uri = options.required("--tracker");
  const std::string robot_uri = options.required("--robot");
  const std::string out = options.required("--out");
  const core::StudioConfig config = core::readStudioConfig(options.required("--config"));
  const int frames = options.value("--frames") ? parseCount(*options.value("--frames"), "capture --frames") : 30;
  // 0: in place.
  const int poses = options.value("--poses") ? parseCount(*options.value("--poses"), "capture --poses") : 0;
  if (poses > 0 && poses < 3) throw UsageError("capture --poses: a multi-pose capture needs at least 3 postures");
  const double timeout_s = parseNumber(options.value("--timeout").value_or("5"), "capture --timeout");
  if (!(timeout_s > 0.0 && timeout_s <= 3600.0)) throw UsageError("capture --timeout: expected seconds in (0, 3600]");
  const std::string body = options.value("--body").value_or(config.crbm_body);
  // Motion only with the operator's word for it; refused before anything is connected.
  if (poses > 0 && !options.has("--yes"))
    throw core::InputError("capture --poses: driving the robot through " + std::to_string(poses) +
                           " postures needs --yes (the operator's confirmation that the workspace is clear); nothing moved");

  devices::CaptureOptions capture;
  capture.body = body;
  capture.frames = frames;
  capture.body_timeout_s = timeout_s;
  if (poses > 0) {
    capture.average_per_pose = true;
    capture.settle_s = 0.5;
  } else {
    capture.settle_s.reset();  // the robot stays where it is: moving is a refusal
  }
  devices::CaptureSequencer sequencer(config, capture);

  const StopSignals signals;
  devices::DeviceContext context;
  const auto tracker = devices::openTracker(tracker_uri, context);
  const auto robot = devices::openRobot(robot_uri, context);
  FrameMailbox mailbox;
  tracker->start([&mailbox](const devices::TrackerFrame& frame) { mailbox.push(frame); });
  robot->start([](const devices::RobotState&) {});
  const double t0 = seconds();
  const auto print = [&](nlohmann::json line) {
    line["t"] = seconds() - t0;
    std::cout << line.dump() << std::endl;
  };
  const auto finish = [&] {
    tracker->stop();
    robot->stop();
  };
  const auto unusable = [&](const std::string& why) {
    finish();
    std::cerr << "pamc-cli: capture: " << why << '\n';
    return 2;
  };
  const auto interrupted = [&] {
    std::string unsent;
    const bool drove = sequencer.driving();
    if (drove) unsent = sendStopWithRetry(*robot, devices::StopKind::Slow);
    sequencer.cancel("interrupted", devices::StopKind::Slow);
    finish();
    std::cerr << "pamc-cli: capture: interrupted (" << signals.name() << ")"
              << (unsent.empty() ? std::string(drove ? "; the robot was stopped" : "") : "; " + unsent)
              << "; nothing written\n";
    return 130;
  };

  // The devices first: a robot state and a frame that shows the body with the reference.
  std::optional<devices::RobotState> state;
  bool seen = false;
  while (seconds() - t0 < timeout_s && !(state && seen)) {
    if (signals.raised()) return interrupted();
    state = robot->latestState();
    if (const auto frame = mailbox.newest()) seen = devices::bodyInReference(*frame, body, config.reference_body).has_value();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!state) {
    const std::string why = robot->status().last_error;
    return unusable("no robot state from " + robot_uri + " within " + std::to_string(timeout_s) + " s" +
                    (why.empty() ? "" : ": " + why));
  }
  if (!seen)
    return unusable("the body \"" + body + "\" and the reference W \"" + config.reference_body +
                    "\" were not seen together within " + std::to_string(timeout_s) + " s from " + tracker_uri);
  mailbox.take();

  if (poses > 0) {
    const devices::TrackerFrame frame = *mailbox.newest();
    core::handeye::PosePlan plan;
    core::handeye::PlannerRequest request;
    try {
      request = devices::capturePlanRequest(sequencer.chain(), config, frame, *state, body, poses, std::nullopt, 1);
      plan = devices::planCapturePoses(sequencer.chain(), config, request, *request.start_joints);
    } catch (const std::exception& e) {
      return unusable(std::string("no plan: ") + e.what());
    }
    std::vector<core::JointVector> targets;
    for (const core::handeye::PlannedPose& p : plan.poses) targets.push_back(p.q);
    // The whole drive checked again from where the robot stands now, before anything moves.
    auto collision = std::make_shared<const core::CollisionModel>(sequencer.chain(), config.safety, request.X_WB_guess, config.X_FT);
    state = robot->latestState();
    const Eigen::Map<const core::JointVector> q_now(state->joints_rad.data(), static_cast<Eigen::Index>(state->joints_rad.size()));
    if (const auto problem = devices::drivePathProblem(*collision, q_now, targets, 0))
      return unusable("not driven: " + *problem);
    print({{"planned", targets.size()},
           {"predicted_position_mm", plan.predicted_position_mm},
           {"predicted_rotation_deg", plan.predicted_rotation_rad * core::kDegPerRad}});
    sequencer.startDrive(robot, std::move(targets), 0, collision, seconds(), *state);
  } else {
    sequencer.startHere(seconds(), *state);
  }

  std::size_t reported = 0;
  while (sequencer.running()) {
    if (signals.raised()) return interrupted();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    for (const devices::TrackerFrame& frame : mailbox.take()) sequencer.addFrame(frame);
    sequencer.step(seconds(), robot->latestState());
    if (poses > 0 && sequencer.samples().size() > reported) {
      reported = sequencer.samples().size();
      print({{"pose", reported}, {"of", sequencer.poseCount()}, {"frames", sequencer.lastCapturedFrames()},
             {"kept", sequencer.lastKeptFrames()}});
    }
  }
  if (sequencer.phase() != devices::CaptureSequencer::Phase::Done) return unusable(sequencer.failure());
  finish();

  core::SampleSet set;
  set.samples = sequencer.samples();
  if (body == config.crbm_body) {
    set.X_FTc = config.X_FTc;
    set.X_FTc_tolerance = config.crbm_tolerance;
  }
  core::writeSamples(out, set);
  print({{"samples", set.samples.size()}, {"body", body}, {"out", out}});
  return 0;
}

}  // namespace pamc::cli
