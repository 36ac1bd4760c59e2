#pragma once
// Real-time scheduling for the threads that must keep a steady period: the FreeD output, the take
// player and the teleoperation loop (a robot streamed with movej_canfd needs a steady 20 ms; an
// ordinary thread on a loaded machine wakes milliseconds late).
// Threading: acts on the calling thread only.

namespace pamc::devices {

// Asks for SCHED_FIFO at a low real-time priority (above every ordinary thread, below the
// kernel's own) for the calling thread. Without the permission (CAP_SYS_NICE or an rtprio limit)
// the thread stays as it was; returns whether it was granted.
bool raiseThisThreadToRealtime();

}  // namespace pamc::devices
