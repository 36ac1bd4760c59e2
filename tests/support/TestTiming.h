#pragma once
// The one place that knows whether this test build runs at full speed. Tests that run in real
// time (the teleoperation loop against the simulated studio) hold the real limits in the plain
// build; under a sanitizer (AddressSanitizer + UBSan, or ThreadSanitizer: CMake then defines
// PAMC_SANITIZED_BUILD) the code runs several times slower, so there, and only there, their time
// limits are widened by one factor, and checks that need real time (rates, latencies) are not
// judged.
//
//   config.safety.max_data_age_ms = testing::timeLimit(config.safety.max_data_age_ms);
//   if (testing::kRealTime) EXPECT_GT(status.cycle_rate_hz, 250.0);
//
// Simulated-time tests need none of this: their clock is the loop counter.
// Threading: constants only.

namespace pamc::testing {

#ifdef PAMC_SANITIZED_BUILD
inline constexpr bool kSanitizedBuild = true;
// Ten times: about the widening these tests had in every build before (data age 400 ms for 50,
// acknowledgement 1 s for 0.1), now only where the slowdown (3 to 15 times under these
// sanitizers, on two shared cores) calls for it.
inline constexpr double kTimeSlack = 10.0;
#else
inline constexpr bool kSanitizedBuild = false;
inline constexpr double kTimeSlack = 1.0;
#endif

// Rates and latencies are judged only when the build runs at full speed.
inline constexpr bool kRealTime = !kSanitizedBuild;

// A time limit (any unit) as the tests hold it in this build: the real one unless sanitized.
constexpr double timeLimit(double real_limit) { return real_limit * kTimeSlack; }

// For a deadline that must stay well inside the window the test watches (a 150 ms dead-man
// judged over a 1 s stall), an added margin instead of a factor: the scheduling delay a
// sanitized build adds to one cycle, and none in the plain build.
inline constexpr double kSchedulingSlackS = kSanitizedBuild ? 0.25 : 0.0;

}  // namespace pamc::testing
