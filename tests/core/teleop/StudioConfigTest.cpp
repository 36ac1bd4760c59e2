#include "pamc/core/StudioConfig.h"

#include "pamc/core/Errors.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace pamc::core;
using nlohmann::json;

namespace {

std::string rejection(const json& doc) {
  try {
    studioConfigFromJson(doc, "studio.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(StudioConfig, DefaultsRoundTrip) {
  StudioConfig config;
  config.safety.max_linear_speed_mm_s = 120.0;
  config.teleop_mode = TeleopMode::Aligned;
  config.drift_body.reset();
  const StudioConfig back = studioConfigFromJson(studioConfigToJson(config), "studio.json");
  EXPECT_EQ(back.robot_model, "rm65b");
  EXPECT_EQ(back.safety.max_linear_speed_mm_s, 120.0);
  EXPECT_EQ(back.teleop_mode, TeleopMode::Aligned);
  EXPECT_FALSE(back.drift_body.has_value());
  EXPECT_TRUE(back.X_FT.isApprox(config.X_FT, 1e-12));
  EXPECT_TRUE(back.safety.workspace_max_mm.isApprox(config.safety.workspace_max_mm));
}

TEST(StudioConfig, AMinimalFileTakesTheDefaults) {
  const StudioConfig c = studioConfigFromJson(json{{"format", "pamc-studio/1"}}, "studio.json");
  EXPECT_EQ(c.safety.max_data_age_ms, 50.0);
  EXPECT_EQ(c.gripper_body, "gripper");
}

TEST(StudioConfig, RejectionsNameTheKeyAndValue) {
  const std::vector<std::pair<json, std::string>> cases{
      {{{"format", "pamc-studio/1"}, {"safty", json::object()}}, "studio.json: safty: unknown key"},
      {{{"format", "pamc-studio/1"}, {"safety", {{"max_linear_speed_mm_s", 5000}}}},
       "studio.json: safety.max_linear_speed_mm_s: 5000 is out of range [1.0, 2000.0]"},
      {{{"format", "pamc-studio/1"}, {"safety", {{"max_speed", 1}}}}, "studio.json: safety.max_speed: unknown key"},
      {{{"format", "pamc-studio/1"}, {"safety", {{"max_data_age_ms", "fast"}}}},
       "studio.json: safety.max_data_age_ms: expected a finite number, got \"fast\""},
      {{{"format", "pamc-studio/1"}, {"robot_model", "ur5"}}, "studio.json: robot_model: unknown robot model \"ur5\""},
      {{{"format", "pamc-studio/1"}, {"teleop", {{"mode", "free"}}}},
       "studio.json: teleop.mode: expected \"aligned\" or \"relative\", got \"free\""},
      {{{"format", "pamc-studio/1"}, {"safety", {{"workspace_min_mm", {0, 0, 0}}, {"workspace_max_mm", {1, 1, 0}}}}},
       "studio.json: safety.workspace_max_mm: must exceed workspace_min_mm"},
      {{{"format", "pamc-studio/1"}, {"safety", {{"singularity_stop_condition", 10}}}},
       "studio.json: safety.singularity_stop_condition: must exceed singularity_slowdown_condition"},
      {{{"format", "pamc-studio/1"}, {"camera_in_flange", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 2}}}},
       "studio.json: camera_in_flange[3]: last row must be [0,0,0,1]"},
      {{{"format", "pamc-studio/1"}, {"bodies", {{"gripper", ""}}}}, "studio.json: bodies.gripper: empty body name"},
      {{{"format", "pamc-result/1"}}, "studio.json: format: expected \"pamc-studio/1\""},
  };
  for (const auto& [doc, expected] : cases) {
    const std::string message = rejection(doc);
    EXPECT_EQ(message.rfind(expected, 0), 0u) << "got \"" << message << "\" for " << doc.dump();
  }
}

// The additions of 2026-12-15 (frames-and-formats.md): dead-man, reduced speed, clearances,
// keep-out boxes, camera volume, the controller's tool frame and the pose tolerances.

TEST(StudioConfig, TheSafetyAndToleranceAdditionsTakeTheirDefaults) {
  const StudioConfig c = studioConfigFromJson(json{{"format", "pamc-studio/1"}}, "studio.json");
  EXPECT_EQ(c.safety.deadman_timeout_ms, 150.0);
  EXPECT_EQ(c.safety.reduced_speed_mm_s, 250.0);
  EXPECT_EQ(c.safety.min_clearance_mm, 20.0);
  EXPECT_EQ(c.safety.clearance_slowdown_mm, 100.0);
  EXPECT_TRUE(c.safety.keep_out.empty());
  EXPECT_EQ(c.safety.camera_volume_mm.min_mm, Eigen::Vector3d(-60, -60, -160));
  EXPECT_EQ(c.safety.camera_volume_mm.max_mm, Eigen::Vector3d(60, 60, 40));
  EXPECT_TRUE(c.X_F_tool.isApprox(Pose::Identity(), 0.0));
  EXPECT_EQ(c.robot_pose_tolerance.position_mm, 2.0);
  EXPECT_EQ(c.robot_pose_tolerance.rotation_deg, 0.5);
  EXPECT_FALSE(c.crbm_tolerance.has_value());
}

TEST(StudioConfig, ReadsTheAdditionsAsTheContractWritesThem) {
  const json doc = json::parse(R"({
    "format": "pamc-studio/1",
    "robot_tool_in_flange": [[0,-1,0,0],[1,0,0,0],[0,0,1,35.5],[0,0,0,1]],
    "crbm_tolerance": {"position_mm": 0.05, "rotation_deg": 0.04},
    "robot_pose_tolerance": {"position_mm": 1.5, "rotation_deg": 0.3},
    "safety": {
      "deadman_timeout_ms": 120,
      "reduced_speed_mm_s": 180,
      "min_clearance_mm": 30,
      "clearance_slowdown_mm": 150,
      "keep_out": [ {"name": "tracker stand", "frame": "world", "min_mm": [1000, -200, 0], "max_mm": [1400, 200, 2200]},
                    {"name": "table", "frame": "base", "min_mm": [-800, -800, -60], "max_mm": [800, 800, -40]} ],
      "camera_volume_mm": {"min": [-50, -70, -30], "max": [50, 70, 180]}
    }
  })");
  const StudioConfig c = studioConfigFromJson(doc, "studio.json");
  EXPECT_EQ(c.safety.deadman_timeout_ms, 120.0);
  EXPECT_EQ(c.safety.reduced_speed_mm_s, 180.0);
  EXPECT_EQ(c.safety.min_clearance_mm, 30.0);
  EXPECT_EQ(c.safety.clearance_slowdown_mm, 150.0);
  ASSERT_EQ(c.safety.keep_out.size(), 2u);
  EXPECT_EQ(c.safety.keep_out[0].name, "tracker stand");
  EXPECT_EQ(c.safety.keep_out[0].frame, KeepOutBox::Frame::World);
  EXPECT_EQ(c.safety.keep_out[0].min_mm, Eigen::Vector3d(1000, -200, 0));
  EXPECT_EQ(c.safety.keep_out[0].max_mm, Eigen::Vector3d(1400, 200, 2200));
  EXPECT_EQ(c.safety.keep_out[1].name, "table");
  EXPECT_EQ(c.safety.keep_out[1].frame, KeepOutBox::Frame::Base);
  EXPECT_EQ(c.safety.camera_volume_mm.min_mm, Eigen::Vector3d(-50, -70, -30));
  EXPECT_EQ(c.safety.camera_volume_mm.max_mm, Eigen::Vector3d(50, 70, 180));
  EXPECT_TRUE(c.X_F_tool.translation().isApprox(Eigen::Vector3d(0, 0, 35.5)));
  EXPECT_TRUE(c.X_F_tool.linear().col(0).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_EQ(c.robot_pose_tolerance.position_mm, 1.5);
  EXPECT_EQ(c.robot_pose_tolerance.rotation_deg, 0.3);
  ASSERT_TRUE(c.crbm_tolerance.has_value());
  EXPECT_EQ(c.crbm_tolerance->position_mm, 0.05);
  EXPECT_EQ(c.crbm_tolerance->rotation_deg, 0.04);
}

TEST(StudioConfig, TheAdditionsRoundTripThroughAFile) {
  StudioConfig config;
  config.safety.deadman_timeout_ms = 90.0;
  config.safety.reduced_speed_mm_s = 120.5;
  config.safety.min_clearance_mm = 0.0;
  config.safety.clearance_slowdown_mm = 60.0;
  config.safety.keep_out = {{"stand", KeepOutBox::Frame::World, {1, 2, 3}, {4.25, 5, 6}},
                            {"wall", KeepOutBox::Frame::Base, {-900, -900, -50}, {-700, 900, 1200}}};
  config.safety.camera_volume_mm = {{-10, -20, -30}, {10, 20, 30}};
  config.X_F_tool = makePose(expSO3({0.1, -0.2, 0.3}), {1.0, 2.0, 120.0});
  config.robot_pose_tolerance = {0.75, 0.2};
  config.crbm_tolerance = PoseTolerance{0.02, 0.0};
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("pamc-studio-config-" + std::to_string(::getpid()) + ".json");
  writeStudioConfig(path, config);
  const StudioConfig back = readStudioConfig(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back.safety.deadman_timeout_ms, 90.0);
  EXPECT_EQ(back.safety.reduced_speed_mm_s, 120.5);
  EXPECT_EQ(back.safety.min_clearance_mm, 0.0);
  EXPECT_EQ(back.safety.clearance_slowdown_mm, 60.0);
  ASSERT_EQ(back.safety.keep_out.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.safety.keep_out[i].name, config.safety.keep_out[i].name);
    EXPECT_EQ(back.safety.keep_out[i].frame, config.safety.keep_out[i].frame);
    EXPECT_EQ(back.safety.keep_out[i].min_mm, config.safety.keep_out[i].min_mm);
    EXPECT_EQ(back.safety.keep_out[i].max_mm, config.safety.keep_out[i].max_mm);
  }
  EXPECT_EQ(back.safety.camera_volume_mm.min_mm, config.safety.camera_volume_mm.min_mm);
  EXPECT_EQ(back.safety.camera_volume_mm.max_mm, config.safety.camera_volume_mm.max_mm);
  EXPECT_TRUE(back.X_F_tool.isApprox(config.X_F_tool, 1e-12));
  EXPECT_EQ(back.robot_pose_tolerance.position_mm, 0.75);
  EXPECT_EQ(back.robot_pose_tolerance.rotation_deg, 0.2);
  ASSERT_TRUE(back.crbm_tolerance.has_value());
  EXPECT_EQ(back.crbm_tolerance->position_mm, 0.02);
  EXPECT_EQ(back.crbm_tolerance->rotation_deg, 0.0);
  // Without a CRBM tolerance the key is left out, and reads back as none.
  config.crbm_tolerance.reset();
  const json doc = studioConfigToJson(config);
  EXPECT_FALSE(doc.contains("crbm_tolerance"));
  EXPECT_FALSE(studioConfigFromJson(doc, "studio.json").crbm_tolerance.has_value());
}

TEST(StudioConfig, BadAdditionsAreRejectedWithTheKeyAndValue) {
  const json box = {{"name", "stand"}, {"frame", "world"}, {"min_mm", {0, 0, 0}}, {"max_mm", {1, 1, 1}}};
  const auto withBox = [&](const char* key, const json& value) {
    json b = box;
    b[key] = value;
    return json{{"format", "pamc-studio/1"}, {"safety", {{"keep_out", json::array({b})}}}};
  };
  const auto safety = [](const json& object) { return json{{"format", "pamc-studio/1"}, {"safety", object}}; };
  const auto top = [](const char* key, const json& value) { return json{{"format", "pamc-studio/1"}, {key, value}}; };
  const std::vector<std::pair<json, std::string>> cases{
      {safety({{"deadman_timeout_ms", 10}}), "studio.json: safety.deadman_timeout_ms: 10 is out of range [50.0, 1000.0]"},
      {safety({{"deadman_timeout_ms", nullptr}}), "studio.json: safety.deadman_timeout_ms: expected a finite number, got null"},
      {safety({{"reduced_speed_mm_s", "slow"}}), "studio.json: safety.reduced_speed_mm_s: expected a finite number, got \"slow\""},
      {safety({{"reduced_speed_mm_s", 0}}), "studio.json: safety.reduced_speed_mm_s: 0 is out of range [1.0, 2000.0]"},
      {safety({{"min_clearance_mm", -5}}), "studio.json: safety.min_clearance_mm: -5 is out of range [0.0, 500.0]"},
      {safety({{"clearance_slowdown_mm", 0}}), "studio.json: safety.clearance_slowdown_mm: 0 is out of range [1.0, 1000.0]"},
      {safety({{"keep_out", box}}), "studio.json: safety.keep_out: expected a list of boxes, got {"},
      {safety({{"keep_out", json::array({5})}}), "studio.json: safety.keep_out[0]: expected {\"name\", \"frame\", \"min_mm\", \"max_mm\"}, got 5"},
      {safety({{"keep_out", json::array({json{{"frame", "base"}, {"min_mm", {0, 0, 0}}, {"max_mm", {1, 1, 1}}}})}}),
       "studio.json: safety.keep_out[0].name: missing key"},
      {withBox("name", ""), "studio.json: safety.keep_out[0].name: empty box name"},
      {withBox("name", 7), "studio.json: safety.keep_out[0].name: expected a string, got 7"},
      {withBox("frame", "tool"), "studio.json: safety.keep_out[0].frame: expected \"world\" or \"base\", got \"tool\""},
      {withBox("min_mm", {0, 0}), "studio.json: safety.keep_out[0].min_mm: expected [x, y, z], got [0,0]"},
      {withBox("max_mm", {1, "up", 1}), "studio.json: safety.keep_out[0].max_mm[1]: expected a finite number, got \"up\""},
      {withBox("max_mm", {1, 1, 0}), "studio.json: safety.keep_out[0].max_mm: [1,1,0] must exceed min_mm [0,0,0] on every axis"},
      {withBox("size_mm", {1, 1, 1}), "studio.json: safety.keep_out[0].size_mm: unknown key"},
      {safety({{"keep_out", json::array({box, box})}}), "studio.json: safety.keep_out[1].name: a second keep-out box named \"stand\""},
      {safety({{"camera_volume_mm", {{"min", {-1, -1, -1}}}}}), "studio.json: safety.camera_volume_mm.max: missing key"},
      {safety({{"camera_volume_mm", {{"min", {-1, -1, -1}}, {"max", {1, -2, 1}}}}}),
       "studio.json: safety.camera_volume_mm.max: [1,-2,1] must exceed min [-1,-1,-1] on every axis"},
      {safety({{"camera_volume_mm", {{"min", {-1, -1, -1}}, {"max", {1, 1, 1}}, {"centre", {0, 0, 0}}}}}),
       "studio.json: safety.camera_volume_mm.centre: unknown key"},
      {safety({{"camera_volume_mm", {1, 2}}}), "studio.json: safety.camera_volume_mm: expected {\"min\": [x, y, z], \"max\": [x, y, z]}, got [1,2]"},
      {top("robot_tool_in_flange", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 1, 1}}),
       "studio.json: robot_tool_in_flange[3]: last row must be [0,0,0,1]"},
      {top("robot_tool_in_flange", {{2, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}), "studio.json: robot_tool_in_flange: "},
      {top("robot_pose_tolerance", {{"position_mm", 0}, {"rotation_deg", 0.5}}),
       "studio.json: robot_pose_tolerance.position_mm: 0 is out of range [0.01, 100.0]"},
      {top("robot_pose_tolerance", {{"position_mm", 2}, {"rotation_deg", 0.05}}),
       "studio.json: robot_pose_tolerance.rotation_deg: 0.05 is out of range [0.1, 45.0]"},
      {top("robot_pose_tolerance", {{"position_mm", 2}}), "studio.json: robot_pose_tolerance.rotation_deg: missing key"},
      {top("robot_pose_tolerance", {{"position_mm", 2}, {"rotation_deg", 0.5}, {"angle_deg", 1}}),
       "studio.json: robot_pose_tolerance.angle_deg: unknown key"},
      {top("crbm_tolerance", "tight"),
       "studio.json: crbm_tolerance: expected {\"position_mm\": x, \"rotation_deg\": y}, got \"tight\""},
      {top("crbm_tolerance", {{"position_mm", -0.1}, {"rotation_deg", 0.05}}),
       "studio.json: crbm_tolerance.position_mm: -0.1 is out of range [0.0, 10.0]"},
      {top("crbm_tolerance", {{"position_mm", 0.05}, {"rotation_deg", "0.05"}}),
       "studio.json: crbm_tolerance.rotation_deg: expected a finite number, got \"0.05\""},
      {top("robot_tool", json::array()), "studio.json: robot_tool: unknown key"},
  };
  for (const auto& [doc, expected] : cases) {
    const std::string message = rejection(doc);
    EXPECT_EQ(message.rfind(expected, 0), 0u) << "got \"" << message << "\" for " << doc.dump();
  }
}

// body_geometry (issue 14): the marker geometry INI of any tracked body, the path kept as written.

namespace {

std::filesystem::path freshFolder(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("pamc-studio-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

const char* kFourMarkers =
    "[geometry]\ncount=4\nid=1100\n"
    "[fiducial0]\nx=0\ny=0\nz=0\n"
    "[fiducial1]\nx=50.5\ny=0\nz=0\n"
    "[fiducial2]\nx=0\ny=40\nz=0\n"
    "[fiducial3]\nx=-20\ny=-30\nz=5\n";

}  // namespace

TEST(StudioConfig, BodyGeometryParsesAndRoundTripsThePathsAsWritten) {
  const json doc = {{"format", "pamc-studio/1"},
                    {"body_geometry", {{"crbm", "geometry/crbm.ini"}, {"wand", "/opt/studio/wand.ini"}}}};
  const StudioConfig c = studioConfigFromJson(doc, "studio.json");
  ASSERT_EQ(c.body_geometry.size(), 2u);
  EXPECT_EQ(c.body_geometry.at("crbm"), "geometry/crbm.ini");
  EXPECT_EQ(c.body_geometry.at("wand"), "/opt/studio/wand.ini");  // any tracked body, not only the three
  EXPECT_EQ(studioConfigToJson(c).at("body_geometry"), doc.at("body_geometry"));
  // Without entries the key is left out.
  EXPECT_FALSE(studioConfigToJson(StudioConfig{}).contains("body_geometry"));

  // Through a file: the path stays as written, and resolves against the file's folder.
  const std::filesystem::path dir = freshFolder("geometry-roundtrip");
  writeStudioConfig(dir / "studio.json", c);
  const StudioConfig back = readStudioConfig(dir / "studio.json");
  EXPECT_EQ(back.body_geometry, c.body_geometry);
  EXPECT_EQ(back.folder, dir);
  EXPECT_EQ(configFilePath(back, "geometry/crbm.ini"), dir / "geometry/crbm.ini");
  EXPECT_EQ(configFilePath(back, "/opt/studio/wand.ini"), std::filesystem::path("/opt/studio/wand.ini"));
  std::filesystem::remove_all(dir);
}

TEST(StudioConfig, BadBodyGeometryIsRejectedWithTheKey) {
  const auto top = [](const json& value) { return json{{"format", "pamc-studio/1"}, {"body_geometry", value}}; };
  const std::vector<std::pair<json, std::string>> cases{
      {top({{"crbm", ""}}), "studio.json: body_geometry.crbm: empty geometry INI path"},
      {top({{"crbm", 4}}), "studio.json: body_geometry.crbm: expected a string, got 4"},
      {top({{"", "a.ini"}}), "studio.json: body_geometry: empty body name"},
      {top("crbm.ini"), "studio.json: body_geometry: expected {\"<body name>\": \"<geometry INI path>\", ...}, got \"crbm.ini\""},
  };
  for (const auto& [doc, expected] : cases) {
    const std::string message = rejection(doc);
    EXPECT_EQ(message.rfind(expected, 0), 0u) << "got \"" << message << "\" for " << doc.dump();
  }
}

TEST(StudioConfig, BodyGeometriesAreReadAndAMissingOrBadIniIsNamedWithItsKey) {
  const std::filesystem::path dir = freshFolder("geometry-read");
  std::filesystem::create_directories(dir / "geometry");
  writeText(dir / "geometry" / "crbm.ini", kFourMarkers);
  writeText(dir / "bad.ini", "[geometry]\ncount=3\nid=5\n[fiducial0]\nx=1\ny=abc\nz=0\n");
  writeText(dir / "studio.json", json{{"format", "pamc-studio/1"},
                                      {"body_geometry",
                                       {{"crbm", "geometry/crbm.ini"}, {"gripper", "bad.ini"}, {"wand", "missing.ini"}}}}
                                     .dump());
  const BodyGeometries g = readBodyGeometries(readStudioConfig(dir / "studio.json"));
  ASSERT_EQ(g.bodies.size(), 1u);
  const MarkerGeometry& crbm = g.bodies.at("crbm");
  EXPECT_EQ(crbm.id, 1100);
  ASSERT_EQ(crbm.fiducials_mm.size(), 4u);
  EXPECT_EQ(crbm.fiducials_mm[1], Eigen::Vector3d(50.5, 0, 0));
  EXPECT_EQ(crbm.fiducials_mm[3], Eigen::Vector3d(-20, -30, 5));
  ASSERT_EQ(g.errors.size(), 2u);  // in body name order: gripper, wand
  EXPECT_EQ(g.errors[0].rfind("body_geometry.gripper: " + (dir / "bad.ini").string() + ": ", 0), 0u) << g.errors[0];
  EXPECT_NE(g.errors[0].find("line 6"), std::string::npos) << g.errors[0];
  EXPECT_EQ(g.errors[1], "body_geometry.wand: " + (dir / "missing.ini").string() + ": cannot open the geometry file");
  std::filesystem::remove_all(dir);
}

TEST(StudioConfig, RobotUrdfRoundTripsAndResolvesAgainstTheFilesFolder) {
  // Absent: no URDF, and none written.
  EXPECT_FALSE(studioConfigFromJson(json{{"format", "pamc-studio/1"}}, "studio.json").robot_urdf.has_value());
  EXPECT_FALSE(studioConfigToJson(StudioConfig{}).contains("robot_urdf"));
  // As written through JSON.
  const StudioConfig parsed =
      studioConfigFromJson(json{{"format", "pamc-studio/1"}, {"robot_urdf", "arm/rm65.urdf"}}, "studio.json");
  ASSERT_TRUE(parsed.robot_urdf.has_value());
  EXPECT_EQ(parsed.robot_urdf->string(), "arm/rm65.urdf");
  EXPECT_EQ(studioConfigToJson(parsed).at("robot_urdf"), "arm/rm65.urdf");
  // Through a file: kept as written (so writing it back keeps it relative); a relative path
  // resolves against the file's folder, an absolute one is taken as given.
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("pamc-studio-urdf-" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  StudioConfig config;
  config.robot_urdf = "arm/../arm/rm65.urdf";
  writeStudioConfig(folder / "studio.json", config);
  const StudioConfig relative = readStudioConfig(folder / "studio.json");
  EXPECT_EQ(relative.robot_urdf, std::filesystem::path("arm/../arm/rm65.urdf"));
  EXPECT_EQ(configFilePath(relative, *relative.robot_urdf), (folder / "arm/rm65.urdf").lexically_normal());
  config.robot_urdf = "/opt/robots/rm65.urdf";
  writeStudioConfig(folder / "studio.json", config);
  const StudioConfig absolute = readStudioConfig(folder / "studio.json");
  EXPECT_EQ(configFilePath(absolute, *absolute.robot_urdf), std::filesystem::path("/opt/robots/rm65.urdf"));
  std::filesystem::remove_all(folder);
}

TEST(StudioConfig, BadRobotUrdfIsRejectedWithTheKeyAndValue) {
  EXPECT_EQ(rejection(json{{"format", "pamc-studio/1"}, {"robot_urdf", ""}}), "studio.json: robot_urdf: empty path");
  EXPECT_EQ(rejection(json{{"format", "pamc-studio/1"}, {"robot_urdf", 5}}),
            "studio.json: robot_urdf: expected a string, got 5");
  EXPECT_EQ(rejection(json{{"format", "pamc-studio/1"}, {"robot_urdfs", "a.urdf"}}),
            "studio.json: robot_urdfs: unknown key");
}
