#include "pamc/core/takes/Take.h"

#include "pamc/core/Formats.h"
#include "pamc/core/Units.h"
#include "pamc/core/kinematics/AnalyticIk.h"
#include "pamc/core/kinematics/InverseKinematics.h"
#include "../JsonReading.h"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <set>

namespace pamc::core {
namespace {

using namespace json_reading;

std::string format(const char* pattern, double a, double b = 0.0) {
  char text[200];
  std::snprintf(text, sizeof text, pattern, a, b);
  return text;
}

std::string at(const std::string& where, std::size_t index, const char* key = nullptr) {
  std::string location = child(where, "points") + "[" + std::to_string(index) + "]";
  if (key) location = child(location, key);
  return location;
}

std::string_view interpolationName(TakeInterpolation interpolation) {
  return interpolation == TakeInterpolation::Smooth ? "smooth" : "linear";
}

std::string jointName(int j) { return std::string("J").append(std::to_string(j + 1)); }

}  // namespace

// ---- the format -------------------------------------------------------------------------------

void validateTake(const Take& take, const std::string& where) {
  const std::string top = where + ":";
  const auto chain = robotModelByName(take.robot_model);
  if (!chain) reject(child(top, "robot_model"), "unknown robot model \"" + take.robot_model + "\"");
  if (take.points.size() < 2)
    reject(child(top, "points"), "a take needs at least 2 points, got " + std::to_string(take.points.size()));
  for (std::size_t i = 0; i < take.points.size(); ++i) {
    const TakePoint& p = take.points[i];
    if (!std::isfinite(p.t_s)) reject(at(top, i, "t"), "expected a finite number");
    if (i == 0 && p.t_s != 0.0) reject(at(top, i, "t"), format("the first point must be at t = 0, got %g", p.t_s));
    if (i > 0 && !(p.t_s > take.points[i - 1].t_s))
      reject(at(top, i, "t"), format("t must increase strictly: %.17g after %.17g", p.t_s, take.points[i - 1].t_s));
    if (p.joints_rad.size() != chain->dof())
      reject(at(top, i, "joints_deg"), "expected " + std::to_string(chain->dof()) + " joint angles for " +
                                           take.robot_model + ", got " + std::to_string(p.joints_rad.size()));
    for (int j = 0; j < p.joints_rad.size(); ++j)
      if (!std::isfinite(p.joints_rad[j]))
        reject(at(top, i, "joints_deg") + "[" + std::to_string(j) + "]", "expected a finite number");
    if (const auto outside = chain->limitViolation(p.joints_rad)) reject(at(top, i, "joints_deg"), *outside);
  }
}

Take takeFromJson(const json& doc, const std::string& source) {
  const std::string top = expectFormat(doc, kTakeFormat, source);
  rejectUnknownKeys(doc, {"format", "robot_model", "name", "created", "interpolation", "points"}, top);
  Take take;
  take.robot_model = text(member(doc, "robot_model", top), child(top, "robot_model"));
  if (doc.contains("name")) take.name = text(doc["name"], child(top, "name"));
  if (doc.contains("created")) take.created = text(doc["created"], child(top, "created"));
  if (doc.contains("interpolation")) {
    const std::string kind = text(doc["interpolation"], child(top, "interpolation"));
    if (kind != "linear" && kind != "smooth")
      reject(child(top, "interpolation"), "expected \"linear\" or \"smooth\", got \"" + kind + "\"");
    take.interpolation = kind == "smooth" ? TakeInterpolation::Smooth : TakeInterpolation::Linear;
  }
  const json& points = member(doc, "points", top);
  if (!points.is_array()) reject(child(top, "points"), "expected an array, got " + shown(points));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const json& p = points[i];
    const std::string where = at(top, i);
    if (!p.is_object()) reject(where, "expected an object {\"t\", \"joints_deg\"}, got " + shown(p));
    rejectUnknownKeys(p, {"t", "joints_deg"}, where);
    TakePoint point;
    point.t_s = finiteNumber(member(p, "t", where), at(top, i, "t"));
    const json& joints = member(p, "joints_deg", where);
    if (!joints.is_array()) reject(at(top, i, "joints_deg"), "expected an array of angles, got " + shown(joints));
    point.joints_rad.resize(static_cast<Eigen::Index>(joints.size()));
    for (std::size_t j = 0; j < joints.size(); ++j)
      point.joints_rad[static_cast<Eigen::Index>(j)] =
          finiteNumber(joints[j], at(top, i, "joints_deg") + "[" + std::to_string(j) + "]") * kRadPerDeg;
    take.points.push_back(std::move(point));
  }
  validateTake(take, source);
  return take;
}

json takeToJson(const Take& take) {
  json points = json::array();
  for (const TakePoint& p : take.points) {
    json joints = json::array();
    for (int j = 0; j < p.joints_rad.size(); ++j) joints.push_back(p.joints_rad[j] * kDegPerRad);
    points.push_back({{"t", p.t_s}, {"joints_deg", joints}});
  }
  return {{"format", kTakeFormat}, {"robot_model", take.robot_model}, {"name", take.name}, {"created", take.created},
          {"interpolation", interpolationName(take.interpolation)}, {"points", points}};
}

Take readTake(const std::filesystem::path& path) { return takeFromJson(readJsonFile(path), path.string()); }

void writeTake(const std::filesystem::path& path, const Take& take) {
  validateTake(take, path.string());
  // One point per line: a recorded take has thousands.
  const json doc = takeToJson(take);
  std::string text = "{\"format\": " + doc["format"].dump() + ", \"robot_model\": " + doc["robot_model"].dump() +
                     ", \"name\": " + doc["name"].dump() + ", \"created\": " + doc["created"].dump() +
                     ", \"interpolation\": " + doc["interpolation"].dump() + ",\n \"points\": [\n";
  for (std::size_t i = 0; i < doc["points"].size(); ++i)
    text += "  " + doc["points"][i].dump() + (i + 1 < doc["points"].size() ? ",\n" : "\n");
  text += " ]}\n";
  writeFileAtomically(path, text);
}

// ---- the path ---------------------------------------------------------------------------------

TakePath::TakePath(const Take& take) {
  const std::vector<TakePoint>& p = take.points;
  if (p.size() < 2) throw std::invalid_argument("TakePath: a take needs at least 2 points");
  const int dof = static_cast<int>(p.front().joints_rad.size());
  start_ = p.front().joints_rad;
  using Piece = Eigen::Matrix<double, Eigen::Dynamic, 4>;
  if (take.interpolation == TakeInterpolation::Linear) {
    linear_ = true;
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {
      Piece piece = Piece::Zero(dof, 4);
      piece.col(0) = p[i].joints_rad;
      piece.col(1) = (p[i + 1].joints_rad - p[i].joints_rad) / (p[i + 1].t_s - p[i].t_s);
      times_.push_back(p[i].t_s);
      pieces_.push_back(std::move(piece));
    }
    times_.push_back(p.back().t_s);
    return;
  }

  // Smooth: cubic pieces between the knots, the points' times plus one free knot inside the
  // first and one inside the last interval (at its middle; at its thirds when there is only
  // one). Conditions: the pieces pass through every point, position, velocity and acceleration
  // are continuous at every inner knot, and velocity and acceleration are zero at both ends.
  const std::size_t n = p.size();
  std::vector<int> known;  // the point at each knot, -1 for a free knot
  times_.push_back(p[0].t_s);
  known.push_back(0);
  if (n == 2) {
    const double h = p[1].t_s - p[0].t_s;
    times_.insert(times_.end(), {p[0].t_s + h / 3.0, p[0].t_s + 2.0 * h / 3.0});
    known.insert(known.end(), {-1, -1});
  } else {
    times_.push_back(0.5 * (p[0].t_s + p[1].t_s));
    known.push_back(-1);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      times_.push_back(p[i].t_s);
      known.push_back(static_cast<int>(i));
    }
    times_.push_back(0.5 * (p[n - 2].t_s + p[n - 1].t_s));
    known.push_back(-1);
  }
  times_.push_back(p[n - 1].t_s);
  known.push_back(static_cast<int>(n - 1));

  // A sparse system (at most 4 non-zeros a row): a keyframed camera path has thousands of
  // points, for which a dense solve would take minutes.
  const int knots = static_cast<int>(times_.size()), segments = knots - 1, unknowns = 4 * segments;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(12 * segments + 8));
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(unknowns, dof);
  int r = 0;
  const auto h = [&](int segment) { return times_[segment + 1] - times_[segment]; };
  const auto A = [&](int row, int column, double value) { entries.emplace_back(row, column, value); };
  for (int s = 0; s < segments; ++s)
    if (known[s] >= 0) {
      A(r, 4 * s, 1.0);
      B.row(r++) = p[known[s]].joints_rad.transpose();
    }
  const int last = segments - 1;
  for (int c = 0; c < 4; ++c) A(r, 4 * last + c, std::pow(h(last), c));
  B.row(r++) = p[n - 1].joints_rad.transpose();
  for (int k = 1; k + 1 < knots; ++k) {
    const int a = k - 1, b = k;
    const double ha = h(a);
    for (int c = 0; c < 4; ++c) A(r, 4 * a + c, std::pow(ha, c));
    A(r++, 4 * b, -1.0);
    for (int c = 1; c < 4; ++c) A(r, 4 * a + c, c * std::pow(ha, c - 1));
    A(r++, 4 * b + 1, -1.0);
    A(r, 4 * a + 2, 2.0);
    A(r, 4 * a + 3, 6.0 * ha);
    A(r++, 4 * b + 2, -2.0);
  }
  A(r++, 1, 1.0);
  A(r++, 2, 2.0);
  for (int c = 1; c < 4; ++c) A(r, 4 * last + c, c * std::pow(h(last), c - 1));
  ++r;
  A(r, 4 * last + 2, 2.0);
  A(r++, 4 * last + 3, 6.0 * h(last));
  Eigen::SparseMatrix<double> system(unknowns, unknowns);
  system.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(system);
  if (lu.info() != Eigen::Success) throw std::invalid_argument("TakePath: the spline through the keyframes has no solution");
  const Eigen::MatrixXd x = lu.solve(B);
  if (lu.info() != Eigen::Success || !x.allFinite())
    throw std::invalid_argument("TakePath: the spline through the keyframes has no solution");
  for (int s = 0; s < segments; ++s) pieces_.push_back(x.middleRows(4 * s, 4).transpose());
}

int TakePath::segmentAt(double t_s) const {
  const auto it = std::upper_bound(times_.begin(), times_.end(), t_s);
  const auto index = static_cast<int>(it - times_.begin()) - 1;
  return std::clamp(index, 0, static_cast<int>(pieces_.size()) - 1);
}

JointVector TakePath::at(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration());
  const int s = segmentAt(t);
  const double u = t - times_[s];
  const auto& c = pieces_[s];
  return c.col(0) + u * (c.col(1) + u * (c.col(2) + u * c.col(3)));
}

JointVector TakePath::velocity(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration());
  const int s = segmentAt(t);
  const double u = t - times_[s];
  const auto& c = pieces_[s];
  return c.col(1) + u * (2.0 * c.col(2) + 3.0 * u * c.col(3));
}

JointVector TakePath::acceleration(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration());
  const int s = segmentAt(t);
  const auto& c = pieces_[s];
  return 2.0 * c.col(2) + 6.0 * (t - times_[s]) * c.col(3);
}

JointVector TakePath::peakSpeed() const {
  JointVector peak = JointVector::Zero(dof());
  for (std::size_t s = 0; s < pieces_.size(); ++s) {
    const double h = times_[s + 1] - times_[s];
    const auto& c = pieces_[s];
    for (int j = 0; j < dof(); ++j) {
      const auto v = [&](double u) { return std::abs(c(j, 1) + u * (2.0 * c(j, 2) + 3.0 * u * c(j, 3))); };
      double m = std::max(v(0.0), v(h));
      if (c(j, 3) != 0.0) {
        const double u = -c(j, 2) / (3.0 * c(j, 3));
        if (u > 0.0 && u < h) m = std::max(m, v(u));
      }
      peak[j] = std::max(peak[j], m);
    }
  }
  return peak;
}

JointVector TakePath::peakAcceleration() const {
  JointVector peak = JointVector::Zero(dof());
  for (std::size_t s = 0; s < pieces_.size(); ++s) {
    const double h = times_[s + 1] - times_[s];
    const auto& c = pieces_[s];
    for (int j = 0; j < dof(); ++j)
      peak[j] = std::max({peak[j], std::abs(2.0 * c(j, 2)), std::abs(2.0 * c(j, 2) + 6.0 * h * c(j, 3))});
  }
  return peak;
}

// ---- limits -----------------------------------------------------------------------------------

TakeCaps takeCaps(const SerialChain& chain, const SafetyLimits& limits, bool reduced_speed) {
  double linear = limits.max_linear_speed_mm_s;
  if (reduced_speed) linear = std::min(linear, limits.reduced_speed_mm_s);
  return TakeCaps{limits.joint_speed_fraction * chain.maxSpeeds(), limits.max_joint_acceleration_deg_s2 * kRadPerDeg,
                  linear, limits.max_angular_speed_deg_s * kRadPerDeg, limits.singularity_slowdown_condition};
}

std::string takeLimitBreak(const TakePath& path, const SerialChain& chain, const TakeCaps& caps, const Pose& X_FT,
                           double speed, double period_s) {
  constexpr double kSlack = 1e-9;  // rounding only, as the governor's verify()
  const double D = path.duration();
  const std::vector<double>& knots = path.knots();
  JointVector q_prev = path.at(0.0);
  JointVector v_prev = JointVector::Zero(path.dof());
  Pose X_BT_prev = chain.forward(q_prev) * X_FT;
  double dt_prev = period_s;
  bool at_end = false;
  for (long k = 1; !at_end; ++k) {
    // The next target (the one after the last is the last again: the take ends at rest) and the
    // wall time since the previous one.
    double tau = 0.0, dt = period_s;
    if (path.linear()) {
      const auto i = static_cast<std::size_t>(k);
      at_end = i >= knots.size();
      tau = at_end ? D : knots[i];
      if (!at_end) dt = (knots[i] - knots[i - 1]) / speed;
    } else {
      tau = static_cast<double>(k) * period_s * speed;
      at_end = tau >= D + period_s * speed;
    }
    const JointVector q = path.at(tau);
    const JointVector v = (q - q_prev) / dt;
    for (int j = 0; j < path.dof(); ++j)
      if (std::abs(v[j]) > caps.joint_speed_rad_s[j] * (1 + kSlack))
        return jointName(j) + format(" speed (%.1f deg/s over its cap of %.1f deg/s", std::abs(v[j]) * kDegPerRad,
                                     caps.joint_speed_rad_s[j] * kDegPerRad) +
               format(" at %.2f s)", std::min(tau, D));
    const double acceleration =
        (v - v_prev).cwiseAbs().maxCoeff() / (path.linear() ? std::min(period_s, 0.5 * (dt + dt_prev)) : dt);
    if (acceleration > caps.joint_acceleration_rad_s2 * (1 + (path.linear() ? kRecordedAccelerationSlack : kSlack)))
      return format("joint acceleration (%.0f deg/s^2 over its cap of %.0f deg/s^2", acceleration * kDegPerRad,
                    caps.joint_acceleration_rad_s2 * kDegPerRad) +
             format(" at %.2f s)", std::min(tau, D));
    const Pose X_BT = chain.forward(q) * X_FT;
    const double linear = (X_BT.translation() - X_BT_prev.translation()).norm() / dt;
    if (linear > caps.linear_mm_s * (1 + kSlack))
      return format("camera speed (%.0f mm/s over its cap of %.0f mm/s", linear, caps.linear_mm_s) +
             format(" at %.2f s)", std::min(tau, D));
    const double angular = rotationAngle(X_BT_prev.linear().transpose() * X_BT.linear()) / dt;
    if (angular > caps.angular_rad_s * (1 + kSlack))
      return format("camera turn rate (%.1f deg/s over its cap of %.1f deg/s", angular * kDegPerRad,
                    caps.angular_rad_s * kDegPerRad) +
             format(" at %.2f s)", std::min(tau, D));
    q_prev = q;
    v_prev = v;
    X_BT_prev = X_BT;
    dt_prev = dt;
  }
  return {};
}

TakeFigures takeFigures(const Take& take, const SerialChain& chain, const TakeCaps& caps, const Pose& X_FT,
                        double period_s) {
  const TakePath path(take);
  TakeFigures f;
  f.duration_s = take.duration();
  f.points = static_cast<int>(take.points.size());
  f.peak_speed_rad_s = path.peakSpeed();
  f.peak_acceleration_rad_s2 = path.peakAcceleration();
  if (path.linear()) {
    // At the points: the change of velocity over the mean of the two intervals.
    JointVector v_prev = JointVector::Zero(path.dof());
    for (std::size_t i = 1; i <= take.points.size(); ++i) {
      const bool end = i == take.points.size();
      const double h = end ? period_s : take.points[i].t_s - take.points[i - 1].t_s;
      const double h_prev = i == 1 ? period_s : take.points[i - 1].t_s - take.points[i - 2].t_s;
      const JointVector v = end ? JointVector::Zero(path.dof()) : JointVector((take.points[i].joints_rad - take.points[i - 1].joints_rad) / h);
      f.peak_acceleration_rad_s2 = f.peak_acceleration_rad_s2.cwiseMax((v - v_prev).cwiseAbs() / (0.5 * (h + h_prev)));
      v_prev = v;
    }
  }
  // Factors in hundredths; a take that fits at one factor fits at every slower one (its speeds
  // scale with the factor, its accelerations with its square), so the boundary is bisected.
  const auto fits = [&](int hundredths) { return takeLimitBreak(path, chain, caps, X_FT, hundredths / 100.0, period_s).empty(); };
  const int lo_end = static_cast<int>(std::lround(kMinTakeSpeed * 100)), hi_end = static_cast<int>(std::lround(kMaxTakeSpeed * 100));
  if (fits(hi_end)) {
    f.fastest_speed = kMaxTakeSpeed;
    return f;
  }
  if (!fits(lo_end)) {
    f.fastest_speed = 0.0;
    f.fastest_limit = takeLimitBreak(path, chain, caps, X_FT, kMinTakeSpeed, period_s);
    return f;
  }
  int lo = lo_end, hi = hi_end;  // fits(lo), !fits(hi)
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (fits(mid) ? lo : hi) = mid;
  }
  f.fastest_speed = lo / 100.0;
  f.fastest_limit = takeLimitBreak(path, chain, caps, X_FT, hi / 100.0, period_s);
  return f;
}

Take smoothTake(const std::vector<TakePoint>& keyframes, const SerialChain& chain, const TakeCaps& caps,
                const Pose& X_FT, double headroom) {
  Take take;
  take.robot_model = chain.name();
  take.interpolation = TakeInterpolation::Smooth;
  take.points = keyframes;
  validateTake(take, "keyframes");
  const TakePath path(take);
  const JointVector v = path.peakSpeed(), a = path.peakAcceleration();
  double stretch = 1.0;
  for (int j = 0; j < v.size(); ++j) {
    stretch = std::max(stretch, v[j] / (headroom * caps.joint_speed_rad_s[j]));
    stretch = std::max(stretch, std::sqrt(a[j] / (headroom * caps.joint_acceleration_rad_s2)));
  }
  TakeCaps within = caps;
  within.joint_speed_rad_s *= headroom;
  within.joint_acceleration_rad_s2 *= headroom;
  within.linear_mm_s *= headroom;
  within.angular_rad_s *= headroom;
  for (int attempt = 0; attempt < 200; ++attempt, stretch *= 1.02) {
    Take stretched = take;
    for (TakePoint& p : stretched.points) p.t_s *= stretch;
    if (takeLimitBreak(TakePath(stretched), chain, within, X_FT, 1.0).empty()) return stretched;
  }
  throw InputError("keyframes: no timing keeps the caps (the camera's caps are zero?)");
}

std::string_view keyframePathName(KeyframePath path) { return path == KeyframePath::Camera ? "camera" : "joint"; }

namespace {

// How far q is from each singular set, for messages (empty for arms without the closed form).
std::string singularityMargins(const std::optional<Rm65AnalyticIk>& analytic, const JointVector& q) {
  if (!analytic) return {};
  const Rm65AnalyticIk::Margins m = analytic->marginsOf(q);
  return format(" (J5 %.1f deg from the wrist singularity, ", std::asin(std::min(1.0, m.wrist_sine)) * kDegPerRad) +
         format("the elbow %.1f deg from stretched or folded, the wrist centre %.0f mm from the J1 axis)",
                std::asin(std::min(1.0, m.elbow_sine)) * kDegPerRad, m.shoulder_mm);
}

std::string keyframeName(std::size_t index) { return "keyframe " + std::to_string(index + 1); }

// Sampling of the camera path between two keyframes: at most this far apart (keyframe time, camera
// travel, camera turn, joint motion). The joint spline through the samples then follows the camera
// path to well under 0.1 mm (TakeTest).
constexpr double kCameraSampleMm = 5.0;
constexpr double kCameraSampleRad = 1.0 * kRadPerDeg;
constexpr double kJointSampleRad = 1.0 * kRadPerDeg;
// A keyframe's posture and the one the camera path reaches at its pose: the same when within this
// (the closed form is exact to ~1e-12 rad; another configuration or turn is degrees away).
constexpr double kSameKeyframeRad = 1e-6;

// The camera path of keyframedTake (see Take.h): its dense postures, before smoothTake.
std::vector<TakePoint> cameraPathPostures(const std::vector<TakePoint>& keyframes, const SerialChain& chain,
                                          const TakeCaps& caps, const Pose& X_FT) {
  const std::size_t n = keyframes.size();
  // The keyframes' camera poses, as 6-vectors [position; rotation vector relative to the first],
  // the rotation vectors unwrapped (each the 2*pi equivalent nearest the previous one).
  std::vector<Pose> X_BT(n);
  Take camera;
  camera.interpolation = TakeInterpolation::Smooth;
  for (std::size_t k = 0; k < n; ++k) X_BT[k] = chain.forward(keyframes[k].joints_rad) * X_FT;
  const Eigen::Matrix3d R_0 = X_BT[0].linear();
  std::vector<Eigen::Vector3d> r(n, Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d principal = logSO3(R_0.transpose() * X_BT[k].linear());
    r[k] = principal;
    const double angle = principal.norm();
    if (k > 0 && angle > 1e-12) {
      const Eigen::Vector3d axis = principal / angle;
      for (int turns = -2; turns <= 2; ++turns) {
        const Eigen::Vector3d candidate = (angle + 2.0 * std::numbers::pi * turns) * axis;
        if ((candidate - r[k - 1]).norm() < (r[k] - r[k - 1]).norm()) r[k] = candidate;
      }
    }
    JointVector v(6);
    v << X_BT[k].translation(), r[k];
    camera.points.push_back({keyframes[k].t_s, v});
  }
  const TakePath path(camera);  // C2, at rest at both ends, through every keyframe's vector
  const auto poseAt = [&](double t_s) {
    const JointVector v = path.at(t_s);
    Pose X = Pose::Identity();
    X.linear() = R_0 * expSO3(v.tail<3>());
    X.translation() = v.head<3>();
    return X;
  };

  const ContinuousIk ik(chain);
  const std::optional<Rm65AnalyticIk> analytic = Rm65AnalyticIk::forChain(chain);
  const Pose X_TF = X_FT.inverse();
  const auto configurationText = [&](const JointVector& q) {
    return analytic ? " (" + analytic->configurationOf(q).describe() + ")" : std::string();
  };
  const auto checkCondition = [&](const JointVector& q, double t_s, const std::string& where) {
    const double condition = chain.conditionNumber(q);
    if (!(condition < caps.singular_condition))
      throw InputError("keyframes: the camera path passes near a singular posture " + where +
                       format(" at %.2f s of the keyframes' timing: condition number %.0f", t_s, condition) +
                       format(", where the governor slows down past %.0f, at ", caps.singular_condition) +
                       postureText(q) + singularityMargins(analytic, q) +
                       "; move the keyframes away from it or join them in joint space");
  };

  std::vector<TakePoint> samples{keyframes.front()};
  checkCondition(keyframes.front().joints_rad, keyframes.front().t_s, std::string("(").append(keyframeName(0)).append(")"));
  JointVector q = keyframes.front().joints_rad;
  for (std::size_t k = 1; k < n; ++k) {
    const TakePoint& a = keyframes[k - 1];
    const TakePoint& b = keyframes[k];
    const double h = b.t_s - a.t_s;
    const double travel = (X_BT[k].translation() - X_BT[k - 1].translation()).norm();
    const double turn = std::max(rotationAngle(X_BT[k - 1].linear().transpose() * X_BT[k].linear()), (r[k] - r[k - 1]).norm());
    const double joints = (b.joints_rad - a.joints_rad).cwiseAbs().maxCoeff();
    const int steps = static_cast<int>(std::max({1.0, std::ceil(h / kTakeStreamPeriodS - 1e-9), std::ceil(travel / kCameraSampleMm),
                                                 std::ceil(turn / kCameraSampleRad), std::ceil(joints / kJointSampleRad)}));
    // (GCC 12 misreads "(" + std::string as overlapping copies under -O3: append instead.)
    const std::string between = std::string("(between ").append(keyframeName(k - 1)).append(" and ").append(keyframeName(k)).append(")");
    const std::string at_b = std::string("(").append(keyframeName(k)).append(")");
    for (int i = 1; i <= steps; ++i) {
      const bool at_keyframe = i == steps;
      const double t = at_keyframe ? b.t_s : a.t_s + h * i / steps;
      const std::string& where = at_keyframe ? at_b : between;
      const IkResult solved = ik.solve(poseAt(t) * X_TF, q);
      const bool other_configuration =
          at_keyframe && (!solved.ok() || (solved.joints - b.joints_rad).cwiseAbs().maxCoeff() > kSameKeyframeRad);
      if (other_configuration && analytic && solved.ok() &&
          !(analytic->configurationOf(solved.joints) == analytic->configurationOf(b.joints_rad)))
        throw InputError("keyframes: " + keyframeName(k) + " is in another arm configuration" + configurationText(b.joints_rad) +
                         " than " + keyframeName(0) + configurationText(keyframes.front().joints_rad) +
                         ": the camera path keeps the first keyframe's; teach it again in that configuration or join the "
                         "keyframes in joint space");
      if (other_configuration && solved.ok()) {
        Eigen::Index joint = 0;
        const double apart = (solved.joints - b.joints_rad).cwiseAbs().maxCoeff(&joint);
        throw InputError("keyframes: " + keyframeName(k) + "'s posture " + postureText(b.joints_rad) +
                         " is not the one the camera path reaches at its pose, " + postureText(solved.joints) + ": " +
                         jointName(static_cast<int>(joint)) + format(" %.1f deg apart", apart * kDegPerRad) +
                         " (another turn of the joint, or another arm configuration); teach it again from the "
                         "previous keyframe or join the keyframes in joint space");
      }
      if (!solved.ok()) {
        const char* what = solved.status == IkStatus::Singular      ? "passes near a singular posture"
                           : solved.status == IkStatus::JointLimits ? "leaves the joint limits"
                                                                    : "cannot be followed";
        throw InputError(std::string("keyframes: the camera path ") + what + " " + where +
                         format(" at %.2f s of the keyframes' timing", t) + " in " + keyframeName(0) + "'s arm configuration" +
                         configurationText(keyframes.front().joints_rad) + ": " + solved.message);
      }
      q = at_keyframe ? b.joints_rad : solved.joints;  // a keyframe exactly as taught
      if (const auto outside = chain.limitViolation(q))
        throw InputError("keyframes: the camera path leaves the joint limits " + where + format(" at %.2f s", t) + ": " + *outside);
      checkCondition(q, t, where);
      samples.push_back({t, q});
    }
  }
  return samples;
}

}  // namespace

Take keyframedTake(const std::vector<TakePoint>& keyframes, KeyframePath path, const SerialChain& chain,
                   const TakeCaps& caps, const Pose& X_FT, double headroom) {
  if (path == KeyframePath::Joint) return smoothTake(keyframes, chain, caps, X_FT, headroom);
  Take keys;
  keys.robot_model = chain.name();
  keys.interpolation = TakeInterpolation::Smooth;
  keys.points = keyframes;
  validateTake(keys, "keyframes");
  return smoothTake(cameraPathPostures(keyframes, chain, caps, X_FT), chain, caps, X_FT, headroom);
}

}  // namespace pamc::core
