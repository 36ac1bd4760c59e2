#include "pamc/core/safety/CollisionModel.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Units.h"

#include <fcl/narrowphase/distance.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <utility>

namespace pamc::core {
namespace {

using Eigen::Vector3d;

constexpr int kMaxJoints = 8;
constexpr double kPathStepMm = 5.0;         // no point of the arm moves further between two checks
constexpr double kPathResolutionMm = 0.1;   // where a blocked move is narrowed down to
constexpr double kNoCloserToleranceMm = 1e-3;  // "never closer than the start", against round-off
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The link bodies, in the order of the chain: each one's neighbours are the ones next to it.
enum LinkBody { kBase, kUpperArm, kForearm, kWrist, kFlange, kLinkBodies };
constexpr std::array<const char*, kLinkBodies> kLinkNames{"base", "upper arm", "forearm", "wrist", "flange"};

// Outer radii of the links, mm. Realman publishes the base diameter, 107 mm ("Base Dimensions
// φ107", RM65 Series Parameters and D-H Model,
// develop.realman-robotics.com/en/robot/robotParameter/RM65OntologyParameters), and gives the
// joint modules as about 100-120 mm across at the shoulder and upper arm and about 80 mm at the
// forearm and wrist: we take 110 mm and 80 mm, the lengths come from the DH table (devices.md).
// The RM75-B is built from the same joint modules on the same base.
struct LinkRadii {
  double base, upper_arm, forearm, wrist;
};
constexpr LinkRadii kRealmanRadii{53.5, 55.0, 40.0, 40.0};
// The flange body: the last part of the wrist segment (the J6 module that carries the tool
// flange), as wide as the wrist and ending at the flange face.
constexpr double kFlangeModuleLengthMm = 100.0;

std::optional<LinkRadii> linkRadiiOf(const std::string& model) {
  if (model == "rm65b" || model == "rm75b") return kRealmanRadii;
  return std::nullopt;
}

// X_{i-1,i} = RotX(alpha) TransX(a) RotZ(theta) TransZ(d), as in SerialChain, on the stack.
Pose dhLink(const DhJoint& j, double q) {
  const double theta = q + j.offset_rad;
  const double ca = std::cos(j.alpha_rad), sa = std::sin(j.alpha_rad);
  const double ct = std::cos(theta), st = std::sin(theta);
  Pose X;
  X.linear() << ct, -st, 0.0, st * ca, ct * ca, -sa, st * sa, ct * sa, ca;
  X.translation() << j.a_mm, -sa * j.d_mm, ca * j.d_mm;
  return X;
}

// The closest points of the segments p0-p1 and q0-q1, in that order (by clamped parameters,
// after Ericson, Real-Time Collision Detection, 5.1.9).
std::pair<Vector3d, Vector3d> segmentClosest(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0, const Vector3d& q1) {
  constexpr double kTiny = 1e-12;
  const Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) return {p0, q0};
  if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denominator = a * e - b * b;
      s = denominator > kTiny * a * e ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return {p0 + s * d1, q0 + t * d2};
}

double segmentDistance(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0, const Vector3d& q1) {
  const auto [on_p, on_q] = segmentClosest(p0, p1, q0, q1);
  return (on_p - on_q).norm();
}

// A lower bound on the distance from the points' bounding box to the centred box of half
// extents `half` (both in the box's frame); -infinity when the two boxes overlap, where the
// bodies may overlap by any depth.
double boxGapBound(const Vector3d& lo, const Vector3d& hi, const Vector3d& half) {
  const Vector3d gap = (lo - half).cwiseMax(-half - hi).cwiseMax(0.0);
  const double g = gap.norm();
  return g > 0.0 ? g : -kInfinity;
}

const fcl::DistanceRequestd& separatedRequest() {
  // FCL's own GJK: no allocation; reports -1 when the shapes overlap.
  static const fcl::DistanceRequestd request(false, false, 0.0, 0.0, 1e-6, fcl::GST_INDEP);
  return request;
}
const fcl::DistanceRequestd& penetrationRequest() {
  // libccd's GJK/EPA: the penetration depth as a negative distance (only ever for overlaps).
  static const fcl::DistanceRequestd request(false, true, 0.0, 0.0, 1e-6, fcl::GST_LIBCCD);
  return request;
}

// Signed distance between two convex FCL shapes placed in B.
double signedDistance(const fcl::CollisionGeometryd& a, const Pose& X_Ba, const fcl::CollisionGeometryd& b,
                      const Pose& X_Bb) {
  fcl::DistanceResultd separated;
  fcl::distance(&a, X_Ba, &b, X_Bb, separatedRequest(), separated);
  if (separated.min_distance >= 0.0) return separated.min_distance;
  fcl::DistanceResultd overlap;
  fcl::distance(&a, X_Ba, &b, X_Bb, penetrationRequest(), overlap);
  return std::min(overlap.min_distance, 0.0);
}

// The closest points of two convex FCL shapes placed in B (the deepest ones when they overlap).
std::pair<Vector3d, Vector3d> closestPoints(const fcl::CollisionGeometryd& a, const Pose& X_Ba, const fcl::CollisionGeometryd& b,
                                            const Pose& X_Bb) {
  // As signedDistance: FCL's GJK while apart, libccd's EPA for an overlap.
  static const fcl::DistanceRequestd separated(true, false, 0.0, 0.0, 1e-6, fcl::GST_INDEP);
  static const fcl::DistanceRequestd overlap(true, true, 0.0, 0.0, 1e-6, fcl::GST_LIBCCD);
  fcl::DistanceResultd result;
  fcl::distance(&a, X_Ba, &b, X_Bb, separated, result);
  if (result.min_distance < 0.0) {
    result = fcl::DistanceResultd();
    fcl::distance(&a, X_Ba, &b, X_Bb, overlap, result);
  }
  return {result.nearest_points[0], result.nearest_points[1]};
}

std::string quoted(const std::string& name) { return "\"" + name + "\""; }

}  // namespace

struct CollisionModel::Impl {
  struct Link {
    int frame = 0;          // the frame it is rigid in: 0 the base B, k the frame of joint k
    Vector3d a, b;          // segment ends in that frame
    double radius = 0.0;
    Pose X_frame_capsule;   // FCL's capsule frame (centred, z along the segment) in that frame
    fcl::Capsuled shape{1.0, 1.0};
  };
  struct KeepOut {
    std::string name;
    Pose X_BBox, X_BoxB;    // the box's centre frame (axes of its own frame) in B, and back
    Vector3d half;
    fcl::Boxd shape{1.0, 1.0, 1.0};
  };
  // Names of every pair, indexed by the tables below.
  std::vector<std::string> names;
  struct Pair {
    int body = 0, other = 0;
    int name = 0;
  };

  std::vector<DhJoint> joints;
  SafetyLimits limits;
  Pose X_WB, X_FT;
  std::array<Link, kLinkBodies> links;
  // Camera volume: its centre frame in F, half extents and corners in F.
  Pose X_F_camera;
  Vector3d camera_half;
  std::array<Vector3d, 8> camera_corners_F;
  fcl::Boxd camera_shape{1.0, 1.0, 1.0};
  std::vector<KeepOut> keep_out;

  std::vector<Pair> link_pairs;      // self-collision, closed form
  std::vector<Pair> camera_links;    // camera volume against links (body = link)
  std::vector<Pair> floor_links;     // body = link
  int camera_floor_name = 0;
  std::vector<Pair> keep_out_links;  // body = link, other = keep-out box
  std::vector<Pair> keep_out_camera; // other = keep-out box
  std::vector<double> reach_mm;      // per joint: how far any body it moves reaches from its axis

  // Where every body is at one posture; filled on the stack, no allocation.
  struct Posture {
    std::array<Pose, kMaxJoints + 1> X;  // X[0] = B, X[k] = X_Bk
    std::array<Vector3d, kLinkBodies> a, b;
    Pose X_B_camera;
    std::array<Vector3d, 8> camera_corners;
  };

  int addName(std::string name) {
    names.push_back(std::move(name));
    return static_cast<int>(names.size()) - 1;
  }

  void requireJoints(const JointVector& q) const {
    if (q.size() != static_cast<Eigen::Index>(joints.size()))
      throw InputError("collision model: expected " + std::to_string(joints.size()) + " joint angles, got " +
                       std::to_string(q.size()));
    if (!q.allFinite()) throw InputError("collision model: non-finite joint angle");
  }

  void place(const JointVector& q, Posture& p) const {
    p.X[0] = Pose::Identity();
    for (std::size_t k = 0; k < joints.size(); ++k)
      p.X[k + 1] = p.X[k] * dhLink(joints[k], q[static_cast<Eigen::Index>(k)]);
    for (int i = 0; i < kLinkBodies; ++i) {
      const Pose& X = p.X[static_cast<std::size_t>(links[static_cast<std::size_t>(i)].frame)];
      p.a[static_cast<std::size_t>(i)] = X * links[static_cast<std::size_t>(i)].a;
      p.b[static_cast<std::size_t>(i)] = X * links[static_cast<std::size_t>(i)].b;
    }
    const Pose& X_BF = p.X[joints.size()];
    p.X_B_camera = X_BF * X_F_camera;
    for (std::size_t c = 0; c < 8; ++c) p.camera_corners[c] = X_BF * camera_corners_F[c];
  }

  Pose capsulePose(const Posture& p, int body) const {
    const Link& link = links[static_cast<std::size_t>(body)];
    return p.X[static_cast<std::size_t>(link.frame)] * link.X_frame_capsule;
  }

  // The smallest signed distance at the posture, and which pair (index into names).
  double minimum(const Posture& p, int& which) const {
    double best = kInfinity;
    which = -1;
    const auto consider = [&](double d, int name) {
      if (d < best) {
        best = d;
        which = name;
      }
    };
    const auto& L = links;
    for (const Pair& s : link_pairs) {
      const auto i = static_cast<std::size_t>(s.body), j = static_cast<std::size_t>(s.other);
      consider(segmentDistance(p.a[i], p.b[i], p.a[j], p.b[j]) - L[i].radius - L[j].radius, s.name);
    }
    for (const Pair& f : floor_links) {
      const auto i = static_cast<std::size_t>(f.body);
      consider(std::min(p.a[i].z(), p.b[i].z()) - L[i].radius - limits.floor_z_mm, f.name);
    }
    double camera_bottom = kInfinity;
    for (const Vector3d& c : p.camera_corners) camera_bottom = std::min(camera_bottom, c.z());
    consider(camera_bottom - limits.floor_z_mm, camera_floor_name);

    // Boxes: FCL only where the bounding-box gap leaves room to beat the best so far.
    const Pose X_camera_B = p.X_B_camera.inverse();
    for (const Pair& c : camera_links) {
      const auto i = static_cast<std::size_t>(c.body);
      const Vector3d a = X_camera_B * p.a[i], b = X_camera_B * p.b[i];
      if (boxGapBound(a.cwiseMin(b), a.cwiseMax(b), camera_half) - L[i].radius >= best) continue;
      consider(signedDistance(camera_shape, p.X_B_camera, L[i].shape, capsulePose(p, c.body)), c.name);
    }
    for (const Pair& k : keep_out_links) {
      const auto i = static_cast<std::size_t>(k.body);
      const KeepOut& box = keep_out[static_cast<std::size_t>(k.other)];
      const Vector3d a = box.X_BoxB * p.a[i], b = box.X_BoxB * p.b[i];
      if (boxGapBound(a.cwiseMin(b), a.cwiseMax(b), box.half) - L[i].radius >= best) continue;
      consider(signedDistance(box.shape, box.X_BBox, L[i].shape, capsulePose(p, k.body)), k.name);
    }
    for (const Pair& k : keep_out_camera) {
      const KeepOut& box = keep_out[static_cast<std::size_t>(k.other)];
      Vector3d lo = Vector3d::Constant(kInfinity), hi = Vector3d::Constant(-kInfinity);
      for (const Vector3d& c : p.camera_corners) {
        const Vector3d in_box = box.X_BoxB * c;
        lo = lo.cwiseMin(in_box);
        hi = hi.cwiseMax(in_box);
      }
      if (boxGapBound(lo, hi, box.half) >= best) continue;
      consider(signedDistance(box.shape, box.X_BBox, camera_shape, p.X_B_camera), k.name);
    }
    return best;
  }

  double minimum(const JointVector& q, int& which) const {
    Posture p;
    place(q, p);
    return minimum(p, which);
  }

  Clearance clearanceAt(const JointVector& q) const {
    int which = -1;
    const double d = minimum(q, which);
    return {d, which >= 0 ? names[static_cast<std::size_t>(which)] : std::string()};
  }

  // The points, on the first body and on the second of the pair named `which`, at posture p.
  std::pair<Vector3d, Vector3d> pointsOf(const Posture& p, int which) const {
    const auto on = [](const std::vector<Pair>& pairs, int name) -> const Pair* {
      for (const Pair& pair : pairs)
        if (pair.name == name) return &pair;
      return nullptr;
    };
    const auto lowest = [&](const Vector3d& point, double below) {
      const Vector3d on_body = point - Vector3d(0.0, 0.0, below);
      return std::pair{on_body, Vector3d(on_body.x(), on_body.y(), limits.floor_z_mm)};
    };
    if (const Pair* s = on(link_pairs, which)) {
      const auto i = static_cast<std::size_t>(s->body), j = static_cast<std::size_t>(s->other);
      const auto [c_i, c_j] = segmentClosest(p.a[i], p.b[i], p.a[j], p.b[j]);
      const Vector3d gap = c_j - c_i;
      const Vector3d direction = gap.norm() > 1e-9 ? Vector3d(gap.normalized()) : Vector3d::UnitZ();
      return {c_i + links[i].radius * direction, c_j - links[j].radius * direction};
    }
    if (const Pair* f = on(floor_links, which)) {
      const auto i = static_cast<std::size_t>(f->body);
      return lowest(p.a[i].z() <= p.b[i].z() ? p.a[i] : p.b[i], links[i].radius);
    }
    if (which == camera_floor_name)
      return lowest(*std::min_element(p.camera_corners.begin(), p.camera_corners.end(),
                                      [](const Vector3d& a, const Vector3d& b) { return a.z() < b.z(); }),
                    0.0);
    if (const Pair* c = on(camera_links, which))
      return closestPoints(camera_shape, p.X_B_camera, links[static_cast<std::size_t>(c->body)].shape, capsulePose(p, c->body));
    if (const Pair* k = on(keep_out_links, which)) {
      const auto [on_box, on_link] = closestPoints(keep_out[static_cast<std::size_t>(k->other)].shape,
                                                   keep_out[static_cast<std::size_t>(k->other)].X_BBox,
                                                   links[static_cast<std::size_t>(k->body)].shape, capsulePose(p, k->body));
      return {on_link, on_box};  // named "<link> and keep-out ..."
    }
    const Pair* k = on(keep_out_camera, which);
    const auto [on_box, on_camera] = closestPoints(keep_out[static_cast<std::size_t>(k->other)].shape,
                                                   keep_out[static_cast<std::size_t>(k->other)].X_BBox, camera_shape, p.X_B_camera);
    return {on_camera, on_box};  // named "camera volume and keep-out ..."
  }
};

CollisionModel::CollisionModel(const SerialChain& chain, const SafetyLimits& limits, const Pose& X_WB, const Pose& X_FT)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.joints = chain.joints();
  m.limits = limits;
  m.X_WB = X_WB;
  m.X_FT = X_FT;
  const std::optional<LinkRadii> radii = linkRadiiOf(chain.name());
  if (!radii)
    throw InputError("collision model: no link dimensions for robot model \"" + chain.name() + "\" (known: rm65b, rm75b)");
  if (chain.dof() > kMaxJoints)
    throw InputError("collision model: " + chain.name() + " has more than " + std::to_string(kMaxJoints) + " joints");
  if (!(limits.min_clearance_mm >= 0.0))
    throw InputError("collision model: the minimum clearance must be a distance >= 0 mm");

  // The links are the segments between consecutive joint origins: the one from the origin of
  // frame k to that of frame k+1 is rigid in frame k (its far end depends only on the DH table's
  // a, alpha and d). The Realman arms have four: base column, upper arm, forearm, wrist.
  struct Segment {
    int frame;
    Vector3d end;
  };
  std::vector<Segment> segments;
  for (std::size_t k = 0; k < m.joints.size(); ++k) {
    const Vector3d end = dhLink(m.joints[k], 0.0).translation();
    if (end.norm() > 1.0) segments.push_back({static_cast<int>(k), end});
  }
  if (segments.size() != 4)
    throw InputError("collision model: expected the base column, upper arm, forearm and wrist in " + chain.name() +
                     "'s DH table, found " + std::to_string(segments.size()) + " links");
  const auto link = [&](int body, int frame, const Vector3d& a, const Vector3d& b, double radius) {
    Impl::Link& l = m.links[static_cast<std::size_t>(body)];
    l.frame = frame;
    l.a = a;
    l.b = b;
    l.radius = radius;
    const Vector3d axis = b - a;
    l.X_frame_capsule = Pose::Identity();
    l.X_frame_capsule.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis).toRotationMatrix();
    l.X_frame_capsule.translation() = 0.5 * (a + b);
    l.shape = fcl::Capsuled(radius, axis.norm());
  };
  link(kBase, segments[0].frame, Vector3d::Zero(), segments[0].end, radii->base);
  link(kUpperArm, segments[1].frame, Vector3d::Zero(), segments[1].end, radii->upper_arm);
  // The J5 housing about the wrist centre turns with neither J5 nor anything beyond it: it is
  // the wrist's (whose round start covers it), and the forearm stops where that begins, so that
  // a distance to the forearm changes when the forearm itself moves.
  const Vector3d forearm = segments[2].end;
  link(kForearm, segments[2].frame, Vector3d::Zero(), forearm * (1.0 - radii->wrist / forearm.norm()), radii->forearm);
  const Vector3d wrist_end = segments[3].end;
  const double wrist_length = wrist_end.norm();
  const Vector3d along = wrist_end / wrist_length;
  const double flange_start = std::max(wrist_length - kFlangeModuleLengthMm + radii->wrist, 0.0);
  const double flange_end = std::max(wrist_length - radii->wrist, flange_start + 1.0);
  link(kWrist, segments[3].frame, Vector3d::Zero(), flange_start * along, radii->wrist);
  link(kFlange, segments[3].frame, flange_start * along, flange_end * along, radii->wrist);

  // Camera volume, in T, placed on the flange.
  const LocalBox& camera = limits.camera_volume_mm;
  const Vector3d size = camera.max_mm - camera.min_mm;
  if (!(size.minCoeff() > 0.0)) throw InputError("collision model: the camera volume is empty");
  m.camera_half = 0.5 * size;
  m.X_F_camera = X_FT * Eigen::Translation3d(0.5 * (camera.min_mm + camera.max_mm));
  for (int c = 0; c < 8; ++c) {
    const Vector3d corner((c & 1) ? camera.max_mm.x() : camera.min_mm.x(), (c & 2) ? camera.max_mm.y() : camera.min_mm.y(),
                          (c & 4) ? camera.max_mm.z() : camera.min_mm.z());
    m.camera_corners_F[static_cast<std::size_t>(c)] = X_FT * corner;
  }
  m.camera_shape = fcl::Boxd(size.x(), size.y(), size.z());

  // Self-collision between links that are not neighbours (the forearm and the flange: J5's limit
  // keeps them apart), and the camera volume against the links it is not mounted on.
  for (int i = 0; i < kLinkBodies; ++i)
    for (int j = i + 2; j < kLinkBodies; ++j)
      if (!(i == kForearm && j == kFlange))
        m.link_pairs.push_back({j, i, m.addName(std::string(kLinkNames[static_cast<std::size_t>(j)]) + " and " +
                                                     kLinkNames[static_cast<std::size_t>(i)])});
  for (int i : {kBase, kUpperArm, kForearm})
    m.camera_links.push_back({i, 0, m.addName(std::string("camera volume and ") + kLinkNames[static_cast<std::size_t>(i)])});
  for (int i = kUpperArm; i < kLinkBodies; ++i)
    m.floor_links.push_back({i, 0, m.addName(std::string(kLinkNames[static_cast<std::size_t>(i)]) + " and floor")});
  m.camera_floor_name = m.addName("camera volume and floor");

  const Pose X_BW = X_WB.inverse();
  for (const KeepOutBox& box : limits.keep_out) {
    const Vector3d extent = box.max_mm - box.min_mm;
    if (!(extent.minCoeff() > 0.0)) throw InputError("collision model: keep-out " + quoted(box.name) + " is empty");
    Impl::KeepOut k;
    k.name = box.name;
    k.half = 0.5 * extent;
    const Pose X_B_frame = box.frame == KeepOutBox::Frame::World ? X_BW : Pose::Identity();
    k.X_BBox = X_B_frame * Eigen::Translation3d(0.5 * (box.min_mm + box.max_mm));
    k.X_BoxB = k.X_BBox.inverse();
    k.shape = fcl::Boxd(extent.x(), extent.y(), extent.z());
    const int index = static_cast<int>(m.keep_out.size());
    m.keep_out.push_back(std::move(k));
    for (int i = kUpperArm; i < kLinkBodies; ++i)
      m.keep_out_links.push_back(
          {i, index, m.addName(std::string(kLinkNames[static_cast<std::size_t>(i)]) + " and keep-out " + quoted(box.name))});
    m.keep_out_camera.push_back({0, index, m.addName("camera volume and keep-out " + quoted(box.name))});
  }

  // How far from joint j's axis any body it moves can be: the chain from joint j's origin to the
  // body's frame plus the body's extent in that frame (the camera volume rides on the flange).
  const int n = chain.dof();
  std::vector<double> chain_from_origin(static_cast<std::size_t>(n) + 1, 0.0);  // |o_0 o_k| bound
  for (int k = 0; k < n; ++k)
    chain_from_origin[static_cast<std::size_t>(k) + 1] =
        chain_from_origin[static_cast<std::size_t>(k)] + dhLink(m.joints[static_cast<std::size_t>(k)], 0.0).translation().norm();
  double camera_extent = 0.0;
  for (const Vector3d& c : m.camera_corners_F) camera_extent = std::max(camera_extent, c.norm());
  for (int j = 1; j <= n; ++j) {
    double reach = chain_from_origin[static_cast<std::size_t>(n)] - chain_from_origin[static_cast<std::size_t>(j)] + camera_extent;
    for (const Impl::Link& l : m.links)
      if (l.frame >= j)
        reach = std::max(reach, chain_from_origin[static_cast<std::size_t>(l.frame)] - chain_from_origin[static_cast<std::size_t>(j)] +
                                    std::max(l.a.norm(), l.b.norm()) + l.radius);
    m.reach_mm.push_back(reach);
  }
}

CollisionModel::~CollisionModel() = default;
CollisionModel::CollisionModel(CollisionModel&&) noexcept = default;
CollisionModel& CollisionModel::operator=(CollisionModel&&) noexcept = default;

Clearance CollisionModel::clearance(const JointVector& q) const {
  impl_->requireJoints(q);
  return impl_->clearanceAt(q);
}

ClearancePoints CollisionModel::clearancePoints(const JointVector& q) const {
  const Impl& m = *impl_;
  m.requireJoints(q);
  Impl::Posture p;
  m.place(q, p);
  int which = -1;
  ClearancePoints result;
  result.clearance.distance_mm = m.minimum(p, which);
  if (which < 0) return result;
  result.clearance.between = m.names[static_cast<std::size_t>(which)];
  std::tie(result.first_mm, result.second_mm) = m.pointsOf(p, which);
  return result;
}

std::optional<PathBlock> CollisionModel::checkJointPath(const JointVector& q_from, const JointVector& q_to) const {
  const Impl& m = *impl_;
  m.requireJoints(q_from);
  m.requireJoints(q_to);
  int which = -1;
  const double start = m.minimum(q_from, which);
  const double minimum_mm = m.limits.min_clearance_mm;
  const bool starts_close = start < minimum_mm;
  const double allowed = starts_close ? start - kNoCloserToleranceMm : minimum_mm;

  const JointVector delta = q_to - q_from;
  double sweep_mm = 0.0;  // bound on how far any point of the arm travels over the whole move
  for (Eigen::Index i = 0; i < delta.size(); ++i)
    sweep_mm += std::abs(delta[i]) * m.reach_mm[static_cast<std::size_t>(i)];
  const int steps = std::max(1, static_cast<int>(std::ceil(sweep_mm / kPathStepMm)));
  const auto clear = [&](double s) {
    int ignored = -1;
    return m.minimum(JointVector(q_from + s * delta), ignored) >= allowed;
  };
  double good = 0.0;
  for (int k = 1; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    if (clear(s)) {
      good = s;
      continue;
    }
    double bad = s;
    while ((bad - good) * sweep_mm > kPathResolutionMm) {
      const double mid = 0.5 * (good + bad);
      (clear(mid) ? good : bad) = mid;
    }
    PathBlock block;
    block.fraction = bad;
    block.joints = q_from + bad * delta;
    block.clearance = m.clearanceAt(block.joints);
    // The search stops at the crossing, so the distance there is the limit itself.
    char text[160];
    std::snprintf(text, sizeof text, "at %.0f%% of the move the ", 100.0 * bad);
    block.reason = text + block.clearance.between;
    if (starts_close)
      std::snprintf(text, sizeof text, " would come closer than the %.1f mm where the move starts (minimum clearance %g mm)",
                    start, minimum_mm);
    else
      std::snprintf(text, sizeof text, " would come closer than the minimum clearance of %g mm", minimum_mm);
    block.reason += text;
    return block;
  }
  return std::nullopt;
}

std::vector<Capsule> CollisionModel::linkCapsules(const JointVector& q) const {
  impl_->requireJoints(q);
  Impl::Posture p;
  impl_->place(q, p);
  std::vector<Capsule> capsules;
  for (std::size_t i = 0; i < kLinkBodies; ++i) capsules.push_back({kLinkNames[i], p.a[i], p.b[i], impl_->links[i].radius});
  return capsules;
}

PlacedBox CollisionModel::cameraVolume(const JointVector& q) const {
  impl_->requireJoints(q);
  Impl::Posture p;
  impl_->place(q, p);
  const LocalBox& box = impl_->limits.camera_volume_mm;
  return {"camera volume", p.X[impl_->joints.size()] * impl_->X_FT, box.min_mm, box.max_mm};
}

std::vector<PlacedBox> CollisionModel::keepOutBoxes() const {
  std::vector<PlacedBox> boxes;
  const Pose X_BW = impl_->X_WB.inverse();
  for (const KeepOutBox& box : impl_->limits.keep_out)
    boxes.push_back({box.name, box.frame == KeepOutBox::Frame::World ? X_BW : Pose::Identity(), box.min_mm, box.max_mm});
  return boxes;
}

double CollisionModel::minClearanceMm() const { return impl_->limits.min_clearance_mm; }

}  // namespace pamc::core
