// The FreeD D1 encoder against a reader written from the published layout (FreedD1Decoder.h):
// the bytes, the checksum, and pan, tilt and roll on cameras whose attitude is built from the
// contract's words (pan 0 along +Y, toward +X positive; tilt up positive; roll clockwise from
// behind), including the wrap at +-180 deg and looking straight down or up.
#include "FreedD1Decoder.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Units.h"
#include "pamc/core/output/FreeD.h"
#include "pamc/core/teleop/JointHistory.h"

#include <gtest/gtest.h>

#include <random>

using namespace pamc::core;
using pamc::testing::attitudeError;
using pamc::testing::attitudeFromAngles;
using pamc::testing::decodeD1;

namespace {

// The resolution of the fields: 1/32768 deg and 1/64 mm, rounded to the nearest.
constexpr double kAngleStepDeg = 1.0 / 32768.0;
constexpr double kPositionStepMm = 1.0 / 64.0;

Pose cameraAt(const Eigen::Matrix3d& R_ST, const Eigen::Vector3d& p_mm) { return makePose(R_ST, p_mm); }

// Columns right, image down, forward, given in S.
Eigen::Matrix3d attitude(const Eigen::Vector3d& right, const Eigen::Vector3d& down, const Eigen::Vector3d& forward) {
  Eigen::Matrix3d R;
  R << right, down, forward;
  return R;
}

double wrapDeg(double a) { return std::remainder(a, 360.0); }

}  // namespace

TEST(FreedD1, LayoutOfALevelCameraLookingAlongY) {
  // Right +X, image down -Z, looking +Y: pan, tilt and roll all 0.
  const Pose X_ST = cameraAt(attitude({1, 0, 0}, {0, 0, -1}, {0, 1, 0}), {1000.0, -2500.5, 1650.25});
  const FreedPacket p = encodeFreedD1(7, X_ST, 0x123456, 0xABCDEF);
  ASSERT_EQ(p.size(), 29u);
  EXPECT_EQ(p[0], 0xD1);
  EXPECT_EQ(p[1], 7);
  for (std::size_t i = 2; i < 11; ++i) EXPECT_EQ(p[i], 0) << i;
  // X = 1000 mm x 64 = 64000 = 0x00FA00; Y = -2500.5 x 64 = -160032 = 0xFD8EE0; Z = 105616 = 0x019C90.
  EXPECT_EQ(p[11], 0x00);
  EXPECT_EQ(p[12], 0xFA);
  EXPECT_EQ(p[13], 0x00);
  EXPECT_EQ(p[14], 0xFD);
  EXPECT_EQ(p[15], 0x8E);
  EXPECT_EQ(p[16], 0xE0);
  EXPECT_EQ(p[17], 0x01);
  EXPECT_EQ(p[18], 0x9C);
  EXPECT_EQ(p[19], 0x90);
  EXPECT_EQ(p[20], 0x12);
  EXPECT_EQ(p[22], 0x56);
  EXPECT_EQ(p[23], 0xAB);
  EXPECT_EQ(p[25], 0xEF);
  EXPECT_EQ(p[26], 0);
  EXPECT_EQ(p[27], 0);
  unsigned sum = 0;
  for (std::size_t i = 0; i < 29; ++i) sum += p[i];
  EXPECT_EQ(sum % 256, 0x40u);  // the checksum makes the whole message sum to 0x40
  const auto d = decodeD1(p);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->zoom, 0x123456u);
  EXPECT_EQ(d->focus, 0xABCDEFu);
  EXPECT_EQ(d->position_mm, Eigen::Vector3d(1000.0, -2500.5, 1650.25));
}

TEST(FreedD1, PanTiltAndRollOfCamerasBuiltFromTheirDescription) {
  struct Case {
    const char* what;
    Eigen::Matrix3d R;
    double pan, tilt, roll;
  };
  const double s = std::sqrt(0.5);
  const std::vector<Case> cases{
      {"looking +X: pan +90", attitude({0, -1, 0}, {0, 0, -1}, {1, 0, 0}), 90, 0, 0},
      {"looking -X: pan -90", attitude({0, 1, 0}, {0, 0, -1}, {-1, 0, 0}), -90, 0, 0},
      {"looking -Y: pan 180", attitude({-1, 0, 0}, {0, 0, -1}, {0, -1, 0}), 180, 0, 0},
      {"looking +Y, 45 deg up", attitude({1, 0, 0}, {0, s, -s}, {0, s, s}), 0, 45, 0},
      {"looking +Y, 30 deg down", attitude({1, 0, 0}, {0, -0.5, -std::sqrt(0.75)}, {0, std::sqrt(0.75), -0.5}), 0, -30, 0},
      // Rolled clockwise as seen from behind: the right vector dips toward -Z.
      {"looking +Y, roll +30", attitude({std::sqrt(0.75), 0, -0.5}, {-0.5, 0, -std::sqrt(0.75)}, {0, 1, 0}), 0, 0, 30},
      {"looking +Y, upside down", attitude({-1, 0, 0}, {0, 0, 1}, {0, 1, 0}), 0, 0, 180},
  };
  for (const Case& c : cases) {
    ASSERT_LT((c.R.transpose() * c.R - Eigen::Matrix3d::Identity()).norm(), 1e-12) << c.what;
    ASSERT_NEAR(c.R.determinant(), 1.0, 1e-12) << c.what;
    const auto d = decodeD1(encodeFreedD1(1, cameraAt(c.R, {0, 0, 0})));
    ASSERT_TRUE(d) << c.what;
    EXPECT_NEAR(wrapDeg(d->pan_deg - c.pan), 0.0, kAngleStepDeg) << c.what;
    EXPECT_NEAR(d->tilt_deg, c.tilt, kAngleStepDeg) << c.what;
    EXPECT_NEAR(wrapDeg(d->roll_deg - c.roll), 0.0, kAngleStepDeg) << c.what;
    EXPECT_LT(attitudeError(attitudeFromAngles(d->pan_deg, d->tilt_deg, d->roll_deg), c.R), 1e-6) << c.what;
  }
}

TEST(FreedD1, PanWrapsAtPlusMinus180) {
  for (const double pan : {179.99, 180.0, -179.99, -179.5, 179.5}) {
    const Eigen::Matrix3d R = attitudeFromAngles(pan, 10.0, -5.0);
    const FreedPacket p = encodeFreedD1(1, cameraAt(R, {0, 0, 0}));
    const auto d = decodeD1(p);
    ASSERT_TRUE(d);
    EXPECT_LE(std::abs(d->pan_deg), 180.0) << pan;
    EXPECT_NEAR(wrapDeg(d->pan_deg - pan), 0.0, 1e-4) << pan;
    // Near the wrap the sign follows the heading: no jump through 0.
    if (std::abs(pan) < 180.0) {
      EXPECT_EQ(d->pan_deg > 0, pan > 0) << pan;
    }
    EXPECT_NEAR(d->tilt_deg, 10.0, 1e-4);
    EXPECT_NEAR(d->roll_deg, -5.0, 1e-4);
  }
  // Exactly behind: +180 (a signed 24-bit field holds +-180 x 32768 = +-5898240).
  const auto behind = decodeD1(encodeFreedD1(1, cameraAt(attitude({-1, 0, 0}, {0, 0, -1}, {0, -1, 0}), {0, 0, 0})));
  ASSERT_TRUE(behind);
  EXPECT_DOUBLE_EQ(behind->pan_deg, 180.0);
}

TEST(FreedD1, LookingStraightDownOrUpGivesTiltNinetyAndTheRightAttitude) {
  // Straight down, image right along +X, image down along -Y (the top of the image toward +Y).
  const Eigen::Matrix3d down = attitude({1, 0, 0}, {0, -1, 0}, {0, 0, -1});
  const auto d = decodeD1(encodeFreedD1(1, cameraAt(down, {0, 0, 3000})));
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->tilt_deg, -90.0, kAngleStepDeg);
  EXPECT_LT(attitudeError(attitudeFromAngles(d->pan_deg, d->tilt_deg, d->roll_deg), down), 1e-5);
  // Turned about the vertical and with a tiny numerical tilt off the vertical: still consistent.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> heading(-180.0, 180.0);
  for (int i = 0; i < 50; ++i) {
    const double yaw = heading(rng);
    for (const double tilt : {-90.0, -89.9999999, 90.0, 89.99999}) {
      const Eigen::Matrix3d R = attitudeFromAngles(yaw, tilt, 0.0);
      const auto e = decodeD1(encodeFreedD1(1, cameraAt(R, {0, 0, 0})));
      ASSERT_TRUE(e);
      EXPECT_NEAR(e->tilt_deg, tilt, 1e-4);
      EXPECT_LT(attitudeError(attitudeFromAngles(e->pan_deg, e->tilt_deg, e->roll_deg), R), 1e-5)
          << "yaw " << yaw << " tilt " << tilt;
    }
  }
}

TEST(FreedD1, RandomPosesDecodeToTheirAttitudeAndPosition) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3.0;
    const Pose X_ST = makePose(expSO3(axis), Eigen::Vector3d(u(rng), u(rng), u(rng)) * 100000.0);
    const FreedPacket p = encodeFreedD1(static_cast<std::uint8_t>(i), X_ST);
    const auto d = decodeD1(p);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->camera_id, i % 256);
    EXPECT_LE((d->position_mm - X_ST.translation()).cwiseAbs().maxCoeff(), kPositionStepMm / 2 + 1e-9);
    // 1/65536 deg per angle: the attitude to about 3e-7 rad.
    EXPECT_LT(attitudeError(attitudeFromAngles(d->pan_deg, d->tilt_deg, d->roll_deg), X_ST.linear()), 2e-6);
    EXPECT_GE(d->tilt_deg, -90.0);
    EXPECT_LE(d->tilt_deg, 90.0);
    EXPECT_LE(std::abs(d->pan_deg), 180.0);
    EXPECT_LE(std::abs(d->roll_deg), 180.0);
  }
}

TEST(FreedD1, AnyCorruptedByteFailsTheChecksum) {
  const FreedPacket p = encodeFreedD1(3, makePose(expSO3({0.1, 0.2, 0.3}), {10, 20, 30}));
  for (std::size_t i = 1; i < 29; ++i) {
    FreedPacket bad = p;
    bad[i] ^= 0x10;
    EXPECT_FALSE(decodeD1(bad)) << i;
  }
  EXPECT_EQ(freedChecksum(p.data()), p[28]);
}

TEST(FreedD1, PositionsBeyondTheFieldsAreRefused) {
  EXPECT_NO_THROW(encodeFreedD1(1, makePose(Eigen::Matrix3d::Identity(), {131071.0, -131071.0, 0})));
  EXPECT_THROW(encodeFreedD1(1, makePose(Eigen::Matrix3d::Identity(), {0, 131100.0, 0})), InputError);
  EXPECT_THROW(encodeFreedD1(1, makePose(Eigen::Matrix3d::Identity(), {0, 0, std::nan("")})), InputError);
}

TEST(FreedD1, CameraInStudioChainsTheFrames) {
  const Pose X_WS = makePose(expSO3({0, 0, 0.7}), {100, 200, -50});
  const Pose X_WB = makePose(expSO3({0.1, 0, 0.3}), {600, 400, -300});
  const Pose X_BF = makePose(expSO3({0.5, -0.2, 0.1}), {300, 0, 400});
  const Pose X_FT = makePose(expSO3({kRadPerDeg * 90.0, 0, 0}), {0, -60, 40});
  const Pose X_ST = cameraInStudio(X_WS, X_WB, X_BF, X_FT);
  // A point in T, carried to W two ways.
  const Eigen::Vector3d p_T(5, -7, 120);
  EXPECT_LT((X_WS * (X_ST * p_T) - X_WB * (X_BF * (X_FT * p_T))).norm(), 1e-9);
}

TEST(JointHistory, ExtrapolatesAtMostOneIntervalAndHolds) {
  JointHistory h;
  h.add(1.00, JointVector::Constant(2, 0.0));
  h.add(1.01, JointVector::Constant(2, 0.1));
  EXPECT_NEAR((*h.extrapolatedAt(1.005, 1.0))[0], 0.05, 1e-12);   // inside: interpolated
  EXPECT_NEAR((*h.extrapolatedAt(1.015, 1.0))[0], 0.15, 1e-12);   // half an interval ahead
  EXPECT_NEAR((*h.extrapolatedAt(1.5, 1.0))[0], 0.2, 1e-12);      // one interval ahead at most
  EXPECT_NEAR((*h.extrapolatedAt(1.5, 0.002))[0], 0.12, 1e-12);   // or max_ahead_s
  EXPECT_FALSE(h.extrapolatedAt(0.9, 1.0));
}
