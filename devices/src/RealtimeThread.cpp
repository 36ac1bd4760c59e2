#include "pamc/devices/RealtimeThread.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>

namespace pamc::devices {

bool raiseThisThreadToRealtime() {
  sched_param param{};
  param.sched_priority = std::max(1, sched_get_priority_min(SCHED_FIFO) + 9);
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
}

}  // namespace pamc::devices
