#include "pamc/core/StudioConfig.h"

#include "pamc/core/Errors.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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
