#include "pamc/core/Errors.h"
#include "pamc/core/bodies/MarkerGeometry.h"
#include "pamc/core/bodies/PointRegistration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <random>

using namespace pamc::core;

namespace {

void expectInputError(const std::string& text, const std::string& needle) {
  try {
    parseGeometryIni(text, "body.ini");
    FAIL() << "expected an InputError mentioning " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("body.ini"), std::string::npos) << e.what();
  }
}

const char* kGood =
    "; the paper's CRBM, fiducials in its mechanical frame\r\n"
    "[fiducial2]\r\n"
    "z = 0.0\r\n"
    "x=-25.0 ; inline comment\r\n"
    "y=30.5\r\n"
    "[pivot]\r\n"
    "x=1\r\n"
    "[geometry]\r\n"
    "count=4\r\n"
    "id=1100\r\n"
    "colour=blue\r\n"
    "[fiducial0]\r\n"
    "x=0.0\ny=11.0\nz=3.0\n"
    "[fiducial1]\n"
    "x=40\ny=0\nz=0\n"
    "[fiducial3]\n"
    "x=10\ny=-35\nz=2\n";

MarkerGeometry paperLikeBody() { return parseGeometryIni(kGood, "body.ini"); }

}  // namespace

TEST(MarkerGeometry, ReadsSectionsInAnyOrderWithCommentsAndUnknownKeys) {
  const MarkerGeometry g = paperLikeBody();
  EXPECT_EQ(g.id, 1100);
  ASSERT_EQ(g.fiducials_mm.size(), 4u);
  EXPECT_EQ(g.fiducials_mm[0], Eigen::Vector3d(0, 11, 3));
  EXPECT_EQ(g.fiducials_mm[2], Eigen::Vector3d(-25, 30.5, 0));
  EXPECT_EQ(g.fiducials_mm[3], Eigen::Vector3d(10, -35, 2));
}

TEST(MarkerGeometry, RejectsBadValuesWithTheLineNumber) {
  expectInputError("[geometry]\ncount=3\nid=5\n[fiducial0]\nx=1\ny=abc\nz=0\n", "line 6");
  expectInputError("[geometry]\ncount=3\nid=5\n[fiducial0]\nx=1\ny=2.5mm\nz=0\n", "2.5mm");
  expectInputError("[geometry]\ncount=3\nid=5\n[fiducial0]\nx=nan\ny=0\nz=0\n", "line 5");
  expectInputError("[geometry]\ncount=three\nid=5\n", "line 2");
  expectInputError("[geometry]\ncount=7\nid=5\n", "count must be 3 to 6");
  expectInputError("[geometry]\ncount=3\nid=-4\n", "line 3");
  expectInputError("[geometry]\ncount=3\nid=5\nthis line has no equals sign\n", "line 4");
  expectInputError("[geometry\ncount=3\n", "line 1");
  expectInputError("[geometry]\ncount=3\ncount=4\n", "line 3");
  expectInputError("[geometry]\ncount=3\nid=1\n[fiducial0]\nx=0\ny=0\nz=0\n[fiducial1]\nx=10\ny=0\nz=0\n", "[fiducial2]");
  expectInputError("[geometry]\ncount=3\nid=1\n[fiducial0]\nx=0\ny=0\n", "\"z\"");
  expectInputError("[geometry]\ncount=3\nid=1\n[fiducial0]\nx=0\ny=0\nz=0\n[fiducial1]\nx=10\ny=0\nz=0\n"
                   "[fiducial2]\nx=20\ny=0\nz=0\n",
                   "one line");
  expectInputError("[geometry]\ncount=3\nid=1\n[fiducial0]\nx=0\ny=0\nz=0\n[fiducial1]\nx=10\ny=0\nz=0\n"
                   "[fiducial2]\nx=20\ny=5\nz=0\n[fiducial3]\nx=1\ny=1\nz=1\n",
                   "line 16");
  expectInputError("count=3\n", "no [geometry]");
}

TEST(MarkerGeometry, WriteThenReadRoundTrip) {
  const MarkerGeometry g = paperLikeBody();
  const auto path = std::filesystem::temp_directory_path() / ("pamc_geometry_" + std::to_string(::getpid()) + ".ini");
  writeGeometryIni(path, g);
  const MarkerGeometry back = readGeometryIni(path);
  EXPECT_EQ(back.id, g.id);
  EXPECT_EQ(back.fiducials_mm, g.fiducials_mm);
  std::filesystem::remove(path);
  EXPECT_THROW(readGeometryIni(path), InputError);
  MarkerGeometry degenerate = g;
  degenerate.fiducials_mm[1] = degenerate.fiducials_mm[0];
  EXPECT_THROW(geometryIniText(degenerate), InputError);
}

TEST(PointRegistration, ExactWithoutNoiseAndLeastSquaresWithIt) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const MarkerGeometry g = paperLikeBody();
  double sum_position = 0.0, sum_angle = 0.0;
  const int trials = 500;
  for (int k = 0; k < trials; ++k) {
    const Pose X_KB = makePose(expSO3(Eigen::Vector3d(n(rng), n(rng), n(rng))),
                               Eigen::Vector3d(n(rng), n(rng), n(rng)) * 500.0 + Eigen::Vector3d(0, 0, 2000));
    std::vector<Eigen::Vector3d> exact, noisy;
    for (const auto& p : g.fiducials_mm) {
      exact.push_back(X_KB * p);
      noisy.push_back(X_KB * p + Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.05);
    }
    const auto r = registerPoints(g.fiducials_mm, exact);
    ASSERT_TRUE(r);
    EXPECT_LT((r->X_AB.matrix() - X_KB.matrix()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(r->rms_error_mm, 1e-9);
    const auto rn = registerPoints(g.fiducials_mm, noisy);
    ASSERT_TRUE(rn);
    sum_position += (rn->X_AB.translation() - X_KB.translation()).norm();
    sum_angle += rotationAngle(rn->X_AB.linear().transpose() * X_KB.linear());
    EXPECT_NEAR(rn->rms_error_mm, 0.05 * std::sqrt(3.0 * (4 - 2) / 4.0), 0.07) << "residual RMS of the right size";
  }
  std::cout << "[ metrics  ] 4 markers, 0.05 mm marker noise: mean pose error " << sum_position / trials << " mm, "
            << sum_angle / trials * 180 / M_PI << " deg\n";
  EXPECT_LT(sum_position / trials, 0.08);
  EXPECT_LT(sum_angle / trials, 0.2 * M_PI / 180);
}

TEST(PointRegistration, RejectsTooFewAndCollinearPoints) {
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(registerPoints(two, two), InputError);
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {10, 0, 0}, {25, 0, 0}};
  EXPECT_FALSE(registerPoints(line, line));
  const std::vector<Eigen::Vector3d> three = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}};
  EXPECT_THROW(registerPoints(three, two), InputError);
}

TEST(PointRegistration, FindsTheCorrespondenceAmongShuffledAndStrayMarkers) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n(0.0, 1.0);
  const MarkerGeometry g = paperLikeBody();
  for (int k = 0; k < 200; ++k) {
    const Pose X_KB = makePose(expSO3(Eigen::Vector3d(n(rng), n(rng), n(rng))), Eigen::Vector3d(100, -50, 1800));
    std::vector<Eigen::Vector3d> markers;
    for (const auto& p : g.fiducials_mm) markers.push_back(X_KB * p + Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.03);
    for (int s = 0; s < 4; ++s) markers.push_back(Eigen::Vector3d(n(rng), n(rng), n(rng)) * 200 + Eigen::Vector3d(0, 0, 1800));
    std::vector<int> order(markers.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<Eigen::Vector3d> shuffled;
    for (int i : order) shuffled.push_back(markers[static_cast<std::size_t>(i)]);

    const auto estimate = estimateBodyPose(g, shuffled);
    ASSERT_TRUE(estimate) << "trial " << k;
    for (std::size_t f = 0; f < g.fiducials_mm.size(); ++f)
      EXPECT_EQ(order[static_cast<std::size_t>(estimate->marker_of_fiducial[f])], static_cast<int>(f));
    EXPECT_LT((estimate->X_KBody.translation() - X_KB.translation()).norm(), 0.2);
    EXPECT_LT(estimate->registration_error_mm, 0.1);
  }
}

TEST(PointRegistration, MissingMarkerMeansNotVisible) {
  const MarkerGeometry g = paperLikeBody();
  std::vector<Eigen::Vector3d> markers(g.fiducials_mm.begin(), g.fiducials_mm.end() - 1);
  EXPECT_FALSE(estimateBodyPose(g, markers));
  markers.push_back(Eigen::Vector3d(500, 500, 500));
  EXPECT_FALSE(estimateBodyPose(g, markers));
}
