#pragma once
// Calibration captures taken in the simulated studio, with the truth they should recover: what
// `pamc-cli simulate` writes and what end-to-end tests calibrate. Each scenario drives a
// SimulatedStudio synchronously (deterministic for a given SimulatedStudioConfig::seed):
//   pamc            the robot holds one posture, `count` tracker frames of the CRBM (default 30);
//                   body_in_flange is the CRBM's design mount, as an operator would enter it
//   multi-pose      a GRBM on the flange (mount unknown), `count` postures (default 15) spread
//                   over all joints, each sample the mean of 10 frames
//   single-axis     degenerate: postures that differ only by J6, so every flange rotation is
//                   about one axis (hand-eye solvers must refuse)
//   small-rotation  degenerate: postures moved up to 80 mm but turned less than 2 degrees
//                   (reached by inverse kinematics)

#include "pamc/core/Samples.h"
#include "pamc/devices/sim/SimulatedStudio.h"

#include <random>
#include <span>
#include <string>
#include <string_view>

namespace pamc::devices {

struct ScenarioCapture {
  core::SampleSet samples;
  StudioTruth truth;
};

std::span<const std::string_view> scenarioNames();

// Throws core::InputError for an unknown scenario or a count below 1; std::runtime_error when
// the studio never shows the needed bodies (all frames occluded for 10 simulated seconds).
// count 0 picks the scenario's default.
ScenarioCapture simulateScenario(std::string_view name, const SimulatedStudioConfig& config, int count = 0);

// The steps the scenarios are made of, for drivers of their own (pamc-cli experiment).
// Moves the robot to q at half speed and waits until it has settled (std::logic_error if the
// simulated robot refuses the posture).
void settleAt(SimulatedStudio& studio, const core::JointVector& q);
// Collects `frames` samples of `body` with the reference visible in the same frame
// (std::runtime_error when the body stays hidden for 10 simulated seconds).
std::vector<core::Sample> captureSamples(SimulatedStudio& studio, const char* body, int frames);
// One sample from several frames at one posture: the SE(3) means of flange and body poses.
core::Sample averagedSample(const std::vector<core::Sample>& frames);
// `count` random postures around home, spread over all joints (the multi-pose scenario's),
// within the joint limits and away from singularities.
std::vector<core::JointVector> spreadPostures(const core::SerialChain& arm, const core::JointVector& home, int count,
                                              std::mt19937_64& rng);

}  // namespace pamc::devices
