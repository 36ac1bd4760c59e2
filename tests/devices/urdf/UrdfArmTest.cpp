#include "pamc/devices/UrdfArm.h"

#include "UrdfFixtures.h"
#include "pamc/core/Errors.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

using namespace pamc;
using devices::UrdfArm;
using devices::UrdfVisual;

namespace {

class UrdfArmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() / ("pamc-urdf-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    test::writeText(folder_ / name, text);
    return folder_ / name;
  }
  std::string loadError(const std::filesystem::path& file) {
    try {
      UrdfArm::load(file);
    } catch (const core::InputError& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path folder_;
};

const char* kTwoLinks = R"(<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <link name="upper"><visual><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><box size="0.02 0.04 0.2"/></geometry>
    <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual></link>
  <link name="tip"><visual><geometry><mesh filename="meshes/tip.stl" scale="0.001 0.001 0.001"/></geometry></visual></link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="tip"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/></joint>
  <joint name="mount" type="fixed"><parent link="tip"/><child link="tool"/><origin xyz="0.05 0 0"/></joint>
</robot>
)";

}  // namespace

TEST_F(UrdfArmTest, PosesItsLinksAtTheJointAnglesInMillimetres) {
  const UrdfArm arm = UrdfArm::load(write("two.urdf", kTwoLinks));
  ASSERT_EQ(arm.dof(), 2);
  EXPECT_EQ(arm.jointNames(), (std::vector<std::string>{"shoulder", "elbow"}));
  EXPECT_EQ(arm.flangeLink(), "tool");
  ASSERT_EQ(arm.visuals().size(), 2u);
  const UrdfVisual& box = arm.visuals()[0];
  EXPECT_EQ(box.link, "upper");
  EXPECT_EQ(box.kind, UrdfVisual::Kind::Box);
  EXPECT_TRUE(box.size_mm.isApprox(Eigen::Vector3d(20, 40, 200)));
  ASSERT_TRUE(box.rgba.has_value());
  EXPECT_DOUBLE_EQ((*box.rgba)[0], 0.5);
  const UrdfVisual& mesh = arm.visuals()[1];
  EXPECT_EQ(mesh.kind, UrdfVisual::Kind::Mesh);
  EXPECT_EQ(mesh.mesh, folder_ / "meshes/tip.stl");
  EXPECT_TRUE(mesh.mesh_scale.isApprox(Eigen::Vector3d::Constant(0.001)));

  // Zero: everything straight up. Shoulder 90 deg, elbow 90 deg: the tool offset turns with both.
  core::JointVector q = core::JointVector::Zero(2);
  EXPECT_TRUE(arm.flange(q).translation().isApprox(Eigen::Vector3d(50, 0, 500), 1e-9));
  std::vector<core::Pose> poses = arm.visualPoses(q);
  EXPECT_TRUE(poses[0].translation().isApprox(Eigen::Vector3d(0, 0, 400), 1e-9));
  EXPECT_TRUE(poses[1].translation().isApprox(Eigen::Vector3d(0, 0, 500), 1e-9));
  q << std::numbers::pi / 2, std::numbers::pi / 2;
  // Elbow about y by 90 deg: the tool's +x becomes -z; the shoulder about z then turns nothing of that.
  EXPECT_LT((arm.flange(q).translation() - Eigen::Vector3d(0, 0, 450)).norm(), 1e-9);
  poses = arm.visualPoses(q);
  EXPECT_LT((poses[0].linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-9);
  EXPECT_THROW(arm.visualPoses(core::JointVector::Zero(3)), core::InputError);
}

TEST_F(UrdfArmTest, AUrdfWrittenFromTheRm65bTableMatchesTheModelAndAWrongOneWarns) {
  const core::SerialChain chain = core::rm65b();
  const UrdfArm arm = UrdfArm::load(write("rm65.urdf", test::urdfFromChain(chain)));
  ASSERT_EQ(arm.dof(), 6);
  EXPECT_EQ(arm.flangeLink(), "link6");
  core::JointVector q(6);
  q << 0.3, -0.7, 1.1, 0.4, -0.9, 2.0;
  EXPECT_TRUE(arm.flange(q).isApprox(chain.forward(q), 1e-6));
  double largest = -1.0;
  EXPECT_EQ(devices::urdfMismatch(arm, chain, 5.0, &largest), std::nullopt);
  EXPECT_LT(largest, 1e-6);

  const UrdfArm wrong = UrdfArm::load(write("wrong.urdf", test::urdfFromChain(chain, 30.0)));
  const auto warning = devices::urdfMismatch(wrong, chain, 5.0, &largest);
  ASSERT_TRUE(warning.has_value());
  EXPECT_NEAR(largest, 30.0, 1e-6);
  EXPECT_NE(warning->find((folder_ / "wrong.urdf").string()), std::string::npos) << *warning;
  EXPECT_NE(warning->find("30.0 mm"), std::string::npos) << *warning;

  // An RM75-B has seven joints: the counts differ, and the error names the file.
  try {
    devices::urdfMismatch(arm, core::rm75b());
    FAIL() << "expected an InputError";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), (folder_ / "rm65.urdf").string() +
                                         ": the URDF has 6 revolute joints from base to flange, the robot model rm75b has 7");
  }
}

TEST_F(UrdfArmTest, BadFilesAreRejectedNamingTheFile) {
  const std::filesystem::path missing = folder_ / "missing.urdf";
  EXPECT_EQ(loadError(missing), missing.string() + ": cannot read the URDF file");
  const auto garbage = write("garbage.urdf", "<robot name=\"x\"><link name=\"a\"></robot");
  EXPECT_EQ(loadError(garbage).rfind(garbage.string() + ": not a valid URDF", 0), 0u) << loadError(garbage);
  const auto fixedOnly = write("fixed.urdf", R"(<robot name="f"><link name="a"/><link name="b"/>
    <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>)");
  EXPECT_EQ(loadError(fixedOnly), fixedOnly.string() + ": no revolute joint from the root link \"a\"");
}

TEST(UrdfMeshes, OnlyStlIsSupported) {
  EXPECT_TRUE(devices::urdfMeshSupported("a/b/link1.STL"));
  EXPECT_TRUE(devices::urdfMeshSupported("link1.stl"));
  EXPECT_FALSE(devices::urdfMeshSupported("link1.dae"));
  EXPECT_FALSE(devices::urdfMeshSupported("link1.obj"));
  EXPECT_FALSE(devices::urdfMeshSupported("link1"));
}
