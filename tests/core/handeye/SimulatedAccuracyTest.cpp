// The simulated-accuracy benchmark of issue 3 ("What it must show"), with deterministic seeds:
// 20 postures the RM65 reaches over its workspace, with rotations up to 70 degrees, tracker noise
// 0.1 mm / 0.05 deg, robot noise 0.05 mm / 0.01 deg, 50 noise draws. The optimum the data allow
// is the same refinement started at the true answer. Prints the full method x case x error table.
#include "pamc/core/Deviation.h"
#include "pamc/core/handeye/HandEyeCalibration.h"

#include "HandEyeScene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

using namespace pamc::core;
using namespace pamc::core::handeye;
using namespace pamc::testing;

namespace {

constexpr int kDraws = 50;
constexpr int kPostures = 20;

struct Errors {
  std::vector<double> position_mm, rotation_rad;
  void add(const Pose& estimate, const Pose& truth) {
    const Deviation d = deviationBetween(estimate, truth);
    position_mm.push_back(d.position_mm);
    rotation_rad.push_back(d.rotation_rad);
  }
  static double rms(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x * x;
    return std::sqrt(s / static_cast<double>(v.size()));
  }
  double rmsPosition() const { return rms(position_mm); }
  double rmsRotation() const { return rms(rotation_rad); }
  double maxPosition() const { return *std::max_element(position_mm.begin(), position_mm.end()); }
};

constexpr ClosedFormSolver kSolvers[] = {ClosedFormSolver::TsaiLenz, ClosedFormSolver::ParkMartin,
                                         ClosedFormSolver::Horaud,   ClosedFormSolver::Daniilidis,
                                         ClosedFormSolver::Shah,     ClosedFormSolver::Li};

struct Benchmark {
  std::map<std::string, Errors> clean, glitch;
  std::vector<double> ratio_position, ratio_rotation;  // true error / reported sigma, ml clean
  int within3_position = 0, within3_rotation = 0;
  int glitches_caught = 0;
  std::map<std::string, std::vector<double>> closed_form_ratio;  // true error / jackknife sigma
};

const Benchmark& benchmark() {
  static const Benchmark result = [] {
    Benchmark b;
    const NoiseModel noise;  // the defaults are the issue's noise levels
    for (int draw = 0; draw < kDraws; ++draw) {
      std::mt19937_64 rng(7000 + static_cast<std::uint64_t>(draw));
      const Scene scene = randomScene(rng);
      const SampleSet set = workspaceSet(scene, kPostures, 70.0 * kDeg, rng, issueNoise());
      SampleSet glitched = set;
      // Two tracking glitches of 2 to 8 mm and 0.5 to 2 degrees.
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (std::size_t k : {std::size_t{3}, std::size_t{11}})
        corrupt(glitched.samples[k], rng, 2.0 + 6.0 * u(rng), (0.5 + 1.5 * u(rng)) * kDeg);

      for (ClosedFormSolver s : kSolvers) {
        const std::string name(solverName(s));
        const CalibrationResult r = calibrateClosedForm(set, s);
        b.clean[name].add(r.X_WB, scene.X_WB);
        const double err = deviationBetween(r.X_WB, scene.X_WB).position_mm;
        b.closed_form_ratio[name].push_back(err / r.uncertainty_position_mm);
        b.glitch[name].add(solve(s, glitched.samples).X_WB, scene.X_WB);
      }
      const CalibrationResult ml = calibrateMaximumLikelihood(set);
      b.clean["ml"].add(ml.X_WB, scene.X_WB);
      const CalibrationResult ml_glitch = calibrateMaximumLikelihood(glitched);
      b.glitch["ml"].add(ml_glitch.X_WB, scene.X_WB);
      if (ml_glitch.outliers == std::vector<int>{3, 11}) ++b.glitches_caught;

      const HandEyeEstimate truth{scene.X_WB, scene.X_FM};
      b.clean["optimum"].add(refineMaximumLikelihood(set.samples, {}, truth, noise).estimate.X_WB, scene.X_WB);
      std::vector<bool> good(kPostures, true);
      good[3] = good[11] = false;
      b.glitch["optimum"].add(refineMaximumLikelihood(glitched.samples, good, truth, noise).estimate.X_WB,
                              scene.X_WB);

      const Deviation d = deviationBetween(ml.X_WB, scene.X_WB);
      b.ratio_position.push_back(d.position_mm / ml.uncertainty_position_mm);
      b.ratio_rotation.push_back(d.rotation_rad / ml.uncertainty_rotation_rad);
      b.within3_position += d.position_mm <= 3.0 * ml.uncertainty_position_mm ? 1 : 0;
      b.within3_rotation += d.rotation_rad <= 3.0 * ml.uncertainty_rotation_rad ? 1 : 0;
    }

    std::printf("\nSimulated accuracy, %d draws x %d postures (rotations up to 70 deg), tracker 0.1 mm / "
                "0.05 deg, robot 0.05 mm / 0.01 deg. RMS (and max) base error over the draws:\n",
                kDraws, kPostures);
    std::printf("%-12s | %-36s | %-36s\n", "method", "clean: pos mm (max) / rot deg",
                "2 glitches of 20: pos mm (max) / rot deg");
    std::vector<std::string> order;
    for (ClosedFormSolver s : kSolvers) order.emplace_back(solverName(s));
    order.push_back("ml");
    order.push_back("optimum");
    for (const std::string& name : order) {
      const Errors& c = b.clean.at(name);
      const Errors& g = b.glitch.at(name);
      std::printf("%-12s | %9.4f (%8.4f) / %9.5f      | %9.4f (%8.4f) / %9.5f\n", name.c_str(), c.rmsPosition(),
                  c.maxPosition(), c.rmsRotation() / kDeg, g.rmsPosition(), g.maxPosition(),
                  g.rmsRotation() / kDeg);
    }
    return b;
  }();
  return result;
}

// 50 draws of every solver take over a minute per test process in a Debug build under the
// sanitizers; the statistics are judged in the Release run, and the same code paths run under
// the sanitizers in the other hand-eye tests.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kUnderSanitizer = true;
#else
constexpr bool kUnderSanitizer = false;
#endif

struct SimulatedAccuracy : ::testing::Test {
  void SetUp() override {
    if (kUnderSanitizer) GTEST_SKIP() << "statistics judged in the Release run";
  }
};

double bestClosedForm(const std::map<std::string, Errors>& errors, bool position) {
  double best = 1e300;
  for (ClosedFormSolver s : kSolvers) {
    const Errors& e = errors.at(std::string(solverName(s)));
    best = std::min(best, position ? e.rmsPosition() : e.rmsRotation());
  }
  return best;
}

TEST_F(SimulatedAccuracy, OptimumIsWhatTheIssueExpects) {
  const Errors& opt = benchmark().clean.at("optimum");
  // "near 0.1 mm and 0.012 deg" on this scene.
  EXPECT_GT(opt.rmsPosition(), 0.05);
  EXPECT_LT(opt.rmsPosition(), 0.2);
  EXPECT_LT(opt.rmsRotation() / kDeg, 0.02);
}

TEST_F(SimulatedAccuracy, MlIsWithinTenPercentOfTheOptimum) {
  const Benchmark& b = benchmark();
  const Errors &ml = b.clean.at("ml"), &opt = b.clean.at("optimum");
  EXPECT_LE(ml.rmsPosition(), 1.10 * opt.rmsPosition());
  EXPECT_LE(ml.rmsRotation(), 1.10 * opt.rmsRotation());
  std::printf("ml / optimum: position %.4f, rotation %.4f\n", ml.rmsPosition() / opt.rmsPosition(),
              ml.rmsRotation() / opt.rmsRotation());
}

// The issue asks for 1.5 times lower than the best closed form. The closed forms take the base
// rotation from the relative rotations alone; ml also uses what the positions, spread over the
// workspace, say about it, which is why the gap grows with the spread of the postures.
TEST_F(SimulatedAccuracy, MlIsMuchBetterThanEveryClosedForm) {
  const Benchmark& b = benchmark();
  const Errors& ml = b.clean.at("ml");
  for (ClosedFormSolver s : kSolvers) {
    const Errors& e = b.clean.at(std::string(solverName(s)));
    EXPECT_GE(e.rmsPosition(), 1.5 * ml.rmsPosition()) << solverName(s);
    EXPECT_GE(e.rmsRotation(), 1.5 * ml.rmsRotation()) << solverName(s);
  }
  const double best_p = bestClosedForm(b.clean, true), best_r = bestClosedForm(b.clean, false);
  std::printf("best closed-form / ml: position %.3f, rotation %.3f\n", best_p / ml.rmsPosition(),
              best_r / ml.rmsRotation());
}

TEST_F(SimulatedAccuracy, EveryClosedFormIsWithinFourTimesTheOptimum) {
  const Benchmark& b = benchmark();
  const Errors& opt = b.clean.at("optimum");
  for (ClosedFormSolver s : kSolvers) {
    const Errors& e = b.clean.at(std::string(solverName(s)));
    EXPECT_LE(e.rmsPosition(), 4.0 * opt.rmsPosition()) << solverName(s);
    EXPECT_LE(e.rmsRotation(), 4.0 * opt.rmsRotation()) << solverName(s);
    std::printf("%-12s / optimum: position %.3f, rotation %.3f\n", std::string(solverName(s)).c_str(),
                e.rmsPosition() / opt.rmsPosition(), e.rmsRotation() / opt.rmsRotation());
  }
}

TEST_F(SimulatedAccuracy, MlWithTwoGlitchesStaysWithinOneAndAHalfTimesItsCleanError) {
  const Benchmark& b = benchmark();
  EXPECT_LE(b.glitch.at("ml").rmsPosition(), 1.5 * b.clean.at("ml").rmsPosition());
  EXPECT_LE(b.glitch.at("ml").rmsRotation(), 1.5 * b.clean.at("ml").rmsRotation());
  EXPECT_GE(b.glitches_caught, kDraws - 1);
  std::printf("ml glitch / clean: position %.3f, rotation %.3f; both glitches named in %d of %d draws\n",
              b.glitch.at("ml").rmsPosition() / b.clean.at("ml").rmsPosition(),
              b.glitch.at("ml").rmsRotation() / b.clean.at("ml").rmsRotation(), b.glitches_caught, kDraws);
}

TEST_F(SimulatedAccuracy, MlUncertaintyIsHonest) {
  const Benchmark& b = benchmark();
  EXPECT_GE(b.within3_position, static_cast<int>(std::ceil(0.95 * kDraws)));
  EXPECT_GE(b.within3_rotation, static_cast<int>(std::ceil(0.95 * kDraws)));
  std::vector<double> rp = b.ratio_position, rr = b.ratio_rotation;
  std::sort(rp.begin(), rp.end());
  std::sort(rr.begin(), rr.end());
  const double median_p = 0.5 * (rp[kDraws / 2 - 1] + rp[kDraws / 2]);
  const double median_r = 0.5 * (rr[kDraws / 2 - 1] + rr[kDraws / 2]);
  EXPECT_GT(median_p, 0.3);
  EXPECT_GT(median_r, 0.3);
  std::printf("uncertainty: within 3 sigma %d/%d (position), %d/%d (rotation); median error/sigma %.3f "
              "(position), %.3f (rotation)\n",
              b.within3_position, kDraws, b.within3_rotation, kDraws, median_p, median_r);
}

}  // namespace

namespace {

// The closed forms' uncertainty is a 5-fold grouped jackknife: few degrees of freedom, so it is
// checked more loosely than ml's (and reported).
TEST_F(SimulatedAccuracy, ClosedFormJackknifeUncertaintyIsRoughlyHonest) {
  for (const auto& [name, ratios] : benchmark().closed_form_ratio) {
    std::vector<double> r = ratios;
    std::sort(r.begin(), r.end());
    const auto within3 = std::count_if(r.begin(), r.end(), [](double x) { return x <= 3.0; });
    const double median = 0.5 * (r[kDraws / 2 - 1] + r[kDraws / 2]);
    std::printf("%-12s jackknife sigma: true error within 3 sigma %ld/%d, median error/sigma %.3f\n", name.c_str(),
                static_cast<long>(within3), kDraws, median);
    EXPECT_GE(within3, static_cast<long>(0.85 * kDraws)) << name;
    EXPECT_GT(median, 0.3) << name;
  }
}

}  // namespace
