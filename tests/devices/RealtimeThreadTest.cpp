#include "pamc/devices/RealtimeThread.h"

#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>

#include <thread>

using namespace pamc::devices;

// Granted or not (it depends on the permission the test runs with), the answer tells the truth
// about the calling thread, and only that thread changes.
TEST(RealtimeThread, SaysWhetherTheCallingThreadGotSchedFifo) {
  const int before = sched_getscheduler(0);
  bool granted = false;
  int policy = -1, priority = -1;
  std::thread([&] {
    granted = raiseThisThreadToRealtime();
    sched_param param{};
    pthread_getschedparam(pthread_self(), &policy, &param);
    priority = param.sched_priority;
  }).join();
  if (granted) {
    EXPECT_EQ(policy, SCHED_FIFO);
    EXPECT_GE(priority, 1);
    EXPECT_LT(priority, sched_get_priority_max(SCHED_FIFO)) << "a low real-time priority, below the kernel's own";
  } else {
    EXPECT_NE(policy, SCHED_FIFO);
  }
  EXPECT_EQ(sched_getscheduler(0), before) << "the caller's thread only";
}
