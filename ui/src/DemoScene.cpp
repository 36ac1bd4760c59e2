#include "pamc/ui/DemoScene.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/core/safety/CollisionModel.h"

#include <QFile>

#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

namespace pamc::ui {
namespace {

using nlohmann::json;

const json& member(const json& doc, const char* key, const std::string& where) {
  if (!doc.is_object() || !doc.contains(key)) throw core::InputError(where + ": missing key \"" + key + "\"");
  return doc.at(key);
}

double number(const json& value, const std::string& where) {
  if (!value.is_number()) throw core::InputError(where + ": expected a number, got " + value.dump());
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw core::InputError(where + ": expected a finite number");
  return x;
}

Eigen::Vector3d point(const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 3)
    throw core::InputError(where + ": expected [x, y, z] in mm, got " + value.dump());
  return {number(value[0], where + "[0]"), number(value[1], where + "[1]"), number(value[2], where + "[2]")};
}

std::vector<Eigen::Vector3d> points(const json& value, const std::string& where) {
  if (!value.is_array() || value.size() < 3)
    throw core::InputError(where + ": expected at least three markers [[x, y, z], ...]");
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < value.size(); ++i) out.push_back(point(value[i], where + "[" + std::to_string(i) + "]"));
  return out;
}

}  // namespace

DemoSceneInfo loadDemoScene(SceneModel& model, const core::StudioConfig& config, const QString& path) {
  const std::string file = path.toStdString();
  QFile in(path);
  if (!in.open(QIODevice::ReadOnly)) throw core::InputError(file + ": cannot open: " + in.errorString().toStdString());
  const QByteArray bytes = in.readAll();
  json doc;
  try {
    doc = json::parse(bytes.begin(), bytes.end());
  } catch (const json::parse_error& e) {
    throw core::InputError(file + ": not valid JSON: " + e.what());
  }
  const json& format = member(doc, "format", file);
  if (format != "pamc-demo-scene/1")
    throw core::InputError(file + ": format: expected \"pamc-demo-scene/1\", got " + format.dump());

  const core::Pose X_WB = core::poseFromJson(member(doc, "base_in_world", file), file + ": base_in_world");
  std::optional<core::Pose> X_WK;
  if (doc.contains("tracker_in_world"))
    X_WK = core::poseFromJson(doc.at("tracker_in_world"), file + ": tracker_in_world");

  const std::optional<core::SerialChain> chain = core::robotModelByName(config.robot_model);
  if (!chain) throw core::InputError("studio configuration: robot_model: unknown model \"" + config.robot_model + "\"");

  const json& jointsDeg = member(doc, "joints_deg", file);
  if (!jointsDeg.is_array() || static_cast<int>(jointsDeg.size()) != chain->dof())
    throw core::InputError(file + ": joints_deg: expected " + std::to_string(chain->dof()) + " angles for " +
                           chain->name() + ", got " + jointsDeg.dump());
  core::JointVector q(chain->dof());
  for (int i = 0; i < chain->dof(); ++i)
    q[i] = number(jointsDeg[i], file + ": joints_deg[" + std::to_string(i) + "]") * kRadPerDeg;
  if (const auto violation = chain->limitViolation(q))
    throw core::InputError(file + ": joints_deg: " + *violation);

  const WorkspaceBox workspace{config.safety.workspace_min_mm, config.safety.workspace_max_mm};
  const core::Pose X_FTc = config.X_FTc;
  const core::Pose X_FT = config.X_FT;

  const auto referenceMarkers = points(member(doc, "reference_markers", file), file + ": reference_markers");
  const auto crbmMarkers = points(member(doc, "crbm_markers", file), file + ": crbm_markers");

  DemoSceneInfo info;
  const json& description = member(doc, "description", file);
  if (!description.is_string()) throw core::InputError(file + ": description: expected text");
  info.description = QString::fromStdString(description.get<std::string>());
  info.robotModel = QString::fromStdString(chain->name());

  // Base first, then every link up to the flange: the chain the view draws.
  std::vector<core::Pose> X_BJ{core::Pose::Identity()};
  for (const core::Pose& X_BLink : chain->linkFrames(q)) X_BJ.push_back(X_BLink);
  const core::Pose X_BF = X_BJ.back();
  // The arm drawn as the collision model sizes it. The example has no calibration: keep-out boxes
  // given in W are left out, as the studio does before X_WB is known.
  std::vector<core::Capsule> links;
  core::SafetyLimits limits = config.safety;
  std::erase_if(limits.keep_out, [](const core::KeepOutBox& box) { return box.frame == core::KeepOutBox::Frame::World; });
  try {
    links = core::CollisionModel(*chain, limits, X_WB, X_FT).linkCapsules(q);
  } catch (const core::InputError&) {
    // No link dimensions for this model: the view draws the links between the joint origins.
  }
  const core::Pose X_WF = X_WB * X_BF;

  model.setFrame("W", core::Pose::Identity());
  model.setFrame("B", X_WB);
  model.setFrame("F", X_WF);
  model.setFrame("Tc", X_WF * X_FTc);
  model.setFrame("T", X_WF * X_FT);
  if (X_WK) model.setFrame(SceneModel::kTrackerFrame, *X_WK);
  model.setRobotJointFrames(std::move(X_BJ));
  model.setRobotLinks(std::move(links));
  model.setWorkspaceBox(workspace);
  model.setFloor(config.safety.floor_z_mm);
  model.setCameraBody(CameraBody::fromCameraVolume(config.safety.camera_volume_mm));
  model.setTrackerBody(TrackerBody::fusionTrack500());
  model.setTrackedBody(config.reference_body, TrackedBody{core::Pose::Identity(), referenceMarkers, true});
  model.setTrackedBody(config.crbm_body, TrackedBody{X_WF * X_FTc, crbmMarkers, true});
  return info;
}

}  // namespace pamc::ui
