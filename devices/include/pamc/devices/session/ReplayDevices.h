#pragma once
// A recorded session (pamc-session/1) played back through the Tracker and Robot interfaces, so
// the app, the CLI and tests can rerun a session without hardware: replay://path?speed=S.
// speed 1 keeps the recorded timing, S > 1 plays S times faster, 0 as fast as possible. Frames
// and states keep their recorded timestamps. When the recording ends the device reports
// Link::Disconnected with last_error "end of recording". A replayed robot refuses every motion
// command (it cannot move).
//
// Threading: start(), stop(), status() and latestState() may be called from any thread. Each
// device plays on its own thread; the handler runs there, one call at a time, never after stop()
// has returned.

#include "pamc/devices/Robot.h"
#include "pamc/devices/Tracker.h"
#include "pamc/devices/session/SessionFormat.h"

#include <memory>
#include <string>

namespace pamc::devices {

std::shared_ptr<Tracker> makeReplayTracker(std::shared_ptr<const Session> session, double speed,
                                           std::string description);
std::shared_ptr<Robot> makeReplayRobot(std::shared_ptr<const Session> session, double speed,
                                       std::string description);

}  // namespace pamc::devices
