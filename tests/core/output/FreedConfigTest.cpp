// outputs.freed of pamc-studio/1: defaults, a full round trip, and rejections that name the key
// and the value.
#include "pamc/core/Errors.h"
#include "pamc/core/StudioConfig.h"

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

json withFreed(const json& freed) { return {{"format", "pamc-studio/1"}, {"outputs", {{"freed", freed}}}}; }

}  // namespace

TEST(FreedConfig, DefaultsAreTheContracts) {
  const StudioConfig c = studioConfigFromJson(json{{"format", "pamc-studio/1"}}, "studio.json");
  EXPECT_EQ(c.freed.host, "127.0.0.1");
  EXPECT_EQ(c.freed.port, 40000);
  EXPECT_EQ(c.freed.camera_id, 1);
  EXPECT_EQ(c.freed.rate_hz, 50.0);
  EXPECT_TRUE(c.freed.X_WS.isApprox(Pose::Identity()));
  EXPECT_EQ(c.freed.delay_ms, 0.0);
}

TEST(FreedConfig, EveryKeyIsReadAndRoundTrips) {
  const json doc = withFreed({{"host", "render-01.studio"},
                              {"port", 6301},
                              {"camera_id", 12},
                              {"rate_hz", 59.94},
                              {"studio_in_world", {{0, -1, 0, 1500}, {1, 0, 0, -200}, {0, 0, 1, -900}, {0, 0, 0, 1}}},
                              {"delay_ms", 80}});
  const StudioConfig c = studioConfigFromJson(doc, "studio.json");
  EXPECT_EQ(c.freed.host, "render-01.studio");
  EXPECT_EQ(c.freed.port, 6301);
  EXPECT_EQ(c.freed.camera_id, 12);
  EXPECT_DOUBLE_EQ(c.freed.rate_hz, 59.94);
  EXPECT_DOUBLE_EQ(c.freed.delay_ms, 80.0);
  EXPECT_NEAR(c.freed.X_WS.translation().x(), 1500.0, 1e-12);
  EXPECT_NEAR(c.freed.X_WS.linear()(1, 0), 1.0, 1e-12);
  const StudioConfig back = studioConfigFromJson(studioConfigToJson(c), "studio.json");
  EXPECT_EQ(back.freed.host, c.freed.host);
  EXPECT_EQ(back.freed.port, c.freed.port);
  EXPECT_EQ(back.freed.camera_id, c.freed.camera_id);
  EXPECT_DOUBLE_EQ(back.freed.rate_hz, c.freed.rate_hz);
  EXPECT_DOUBLE_EQ(back.freed.delay_ms, c.freed.delay_ms);
  EXPECT_TRUE(back.freed.X_WS.isApprox(c.freed.X_WS, 1e-12));
}

TEST(FreedConfig, RejectionsNameTheKeyAndValue) {
  const std::vector<std::pair<json, std::string>> cases{
      {withFreed({{"rate_hz", 200}}), "studio.json: outputs.freed.rate_hz: 200 is out of range [25.0, 100.0]"},
      {withFreed({{"rate_hz", 24.9}}), "studio.json: outputs.freed.rate_hz: 24.9 is out of range [25.0, 100.0]"},
      {withFreed({{"rate_hz", "fast"}}), "studio.json: outputs.freed.rate_hz: expected a finite number, got \"fast\""},
      {withFreed({{"port", 0}}), "studio.json: outputs.freed.port: 0 is out of range [1, 65535]"},
      {withFreed({{"port", 70000}}), "studio.json: outputs.freed.port: 70000 is out of range [1, 65535]"},
      {withFreed({{"port", 40000.5}}), "studio.json: outputs.freed.port: expected a whole number, got 40000.5"},
      {withFreed({{"camera_id", 256}}), "studio.json: outputs.freed.camera_id: 256 is out of range [0, 255]"},
      {withFreed({{"camera_id", -1}}), "studio.json: outputs.freed.camera_id: -1 is out of range [0, 255]"},
      {withFreed({{"host", ""}}), "studio.json: outputs.freed.host: empty host name"},
      {withFreed({{"host", 5}}), "studio.json: outputs.freed.host: expected a string, got 5"},
      {withFreed({{"delay_ms", -5}}), "studio.json: outputs.freed.delay_ms: -5 is out of range [0.0, 1000.0]"},
      {withFreed({{"studio_in_world", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 1, 1}}}}),
       "studio.json: outputs.freed.studio_in_world[3]: last row must be [0,0,0,1]"},
      {withFreed({{"studio_in_world", {{2, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}}),
       "studio.json: outputs.freed.studio_in_world: "},
      {withFreed({{"rate", 50}}), "studio.json: outputs.freed.rate: unknown key"},
      {withFreed(json::array()), "studio.json: outputs.freed: expected an object, got []"},
      {json{{"format", "pamc-studio/1"}, {"outputs", {{"ndi", json::object()}}}}, "studio.json: outputs.ndi: unknown key"},
      {json{{"format", "pamc-studio/1"}, {"outputs", 3}}, "studio.json: outputs: expected {\"freed\": {...}}, got 3"},
  };
  for (const auto& [doc, expected] : cases) {
    const std::string message = rejection(doc);
    EXPECT_EQ(message.rfind(expected, 0), 0u) << "got \"" << message << "\" for " << doc.dump();
  }
}
