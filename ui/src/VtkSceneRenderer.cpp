#include "VtkSceneRenderer.h"

#include <vtkActor.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCubeSource.h>
#include <vtkCylinderSource.h>
#include <vtkFloatArray.h>
#include <vtkPointData.h>
#include <vtkGlyph3D.h>
#include <vtkMatrix4x4.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSTLReader.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <cmath>
#include <map>
#include <set>
#include <utility>

namespace pamc::ui {
namespace {

template <class T>
using Ptr = vtkSmartPointer<T>;

constexpr double kAxisLineWidth = 4.0;

Ptr<vtkMatrix4x4> toVtk(const core::Pose& X) {
  auto m = Ptr<vtkMatrix4x4>::New();
  const Eigen::Matrix4d& M = X.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m->SetElement(r, c, M(r, c));
  return m;
}

// Only when it changes: a property modified makes VTK regenerate the actor's shaders at the
// next render, which at 30 renders a second is not free.
void setColour(vtkProperty* property, const QColor& colour) {
  const double* now = property->GetDiffuseColor();
  if (now[0] == colour.redF() && now[1] == colour.greenF() && now[2] == colour.blueF() &&
      property->GetAmbientColor()[0] == colour.redF())
    return;
  property->SetColor(colour.redF(), colour.greenF(), colour.blueF());
}

// Three lines from the origin, x red, y green, z blue, drawn unlit so their colour is exact.
Ptr<vtkPolyData> axesPolyData(double length_mm) {
  auto points = Ptr<vtkPoints>::New();
  auto lines = Ptr<vtkCellArray>::New();
  auto colours = Ptr<vtkUnsignedCharArray>::New();
  colours->SetNumberOfComponents(3);
  colours->SetName("axis colours");
  points->InsertNextPoint(0.0, 0.0, 0.0);
  const unsigned char rgb[3][3] = {{230, 40, 40}, {40, 200, 60}, {50, 110, 255}};
  for (int axis = 0; axis < 3; ++axis) {
    double tip[3] = {0.0, 0.0, 0.0};
    tip[axis] = length_mm;
    const vtkIdType id = points->InsertNextPoint(tip);
    const vtkIdType cell[2] = {0, id};
    lines->InsertNextCell(2, cell);
    colours->InsertNextTypedTuple(rgb[axis]);
  }
  auto poly = Ptr<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetLines(lines);
  poly->GetCellData()->SetScalars(colours);
  return poly;
}

Ptr<vtkActor> actorFor(vtkPolyData* poly) {
  auto mapper = Ptr<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  auto actor = Ptr<vtkActor>::New();
  actor->SetMapper(mapper);
  return actor;
}

Ptr<vtkActor> axesActor(double length_mm) {
  Ptr<vtkActor> actor = actorFor(axesPolyData(length_mm));
  actor->GetProperty()->LightingOff();
  actor->GetProperty()->SetLineWidth(kAxisLineWidth);
  actor->PickableOff();
  return actor;
}

// Moves a label only when it moves by more than a fraction of a millimetre: any change to the
// actor makes VTK render its text into a new texture at the next frame, and tracker noise would
// otherwise cost that for every label of a tracked frame, every frame.
void placeLabel(vtkBillboardTextActor3D* label, const Eigen::Vector3d& at) {
  const double* now = label->GetPosition();
  if ((Eigen::Vector3d(now[0], now[1], now[2]) - at).norm() < 0.5) return;
  label->SetPosition(at.x(), at.y(), at.z());
}

Ptr<vtkBillboardTextActor3D> labelActor() {
  auto label = Ptr<vtkBillboardTextActor3D>::New();
  vtkTextProperty* text = label->GetTextProperty();
  text->SetFontSize(16);
  text->BoldOn();
  text->SetJustificationToLeft();
  text->SetVerticalJustificationToBottom();
  text->SetShadow(1);
  label->PickableOff();
  return label;
}

// Spheres of the given radius at each point (glyphs of one sphere source).
Ptr<vtkActor> spheresActor(const std::vector<Eigen::Vector3d>& centres, double radius_mm) {
  auto points = Ptr<vtkPoints>::New();
  for (const auto& c : centres) points->InsertNextPoint(c.x(), c.y(), c.z());
  auto cloud = Ptr<vtkPolyData>::New();
  cloud->SetPoints(points);
  auto sphere = Ptr<vtkSphereSource>::New();
  sphere->SetRadius(radius_mm);
  sphere->SetThetaResolution(20);
  sphere->SetPhiResolution(14);
  auto glyphs = Ptr<vtkGlyph3D>::New();
  glyphs->SetInputData(cloud);
  glyphs->SetSourceConnection(sphere->GetOutputPort());
  glyphs->ScalingOff();
  glyphs->OrientOff();
  auto mapper = Ptr<vtkPolyDataMapper>::New();
  mapper->SetInputConnection(glyphs->GetOutputPort());
  mapper->ScalarVisibilityOff();
  auto actor = Ptr<vtkActor>::New();
  actor->SetMapper(mapper);
  return actor;
}

// The twelve edges of an axis-aligned box as lines.
Ptr<vtkPolyData> boxEdges(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  auto points = Ptr<vtkPoints>::New();
  for (int corner = 0; corner < 8; ++corner)
    points->InsertNextPoint((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(), (corner & 4) ? hi.z() : lo.z());
  auto edges = Ptr<vtkCellArray>::New();
  // Corners differing in exactly one bit share an edge.
  for (vtkIdType a = 0; a < 8; ++a) {
    for (vtkIdType bit = 1; bit < 8; bit <<= 1) {
      if (!(a & bit)) {
        const vtkIdType edge[2] = {a, a | bit};
        edges->InsertNextCell(2, edge);
      }
    }
  }
  auto poly = Ptr<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetLines(edges);
  return poly;
}

// A capsule of radius r about the segment from the origin to (0, 0, length): a surface of
// revolution (two hemispheres joined by a cylinder) with exact normals, built once per link
// size and then only re-posed.
Ptr<vtkPolyData> capsulePolyData(double length_mm, double radius_mm) {
  constexpr int kSides = 28, kCapRings = 7;
  constexpr double kPi = 3.14159265358979323846;
  // The profile from the bottom pole to the top pole: (radius, z, normal's r, normal's z).
  struct ProfilePoint {
    double r, z, nr, nz;
  };
  std::vector<ProfilePoint> profile;
  for (int i = 0; i <= kCapRings; ++i) {  // bottom hemisphere, pole to equator
    const double phi = -0.5 * kPi + 0.5 * kPi * i / kCapRings;
    profile.push_back({radius_mm * std::cos(phi), radius_mm * std::sin(phi), std::cos(phi), std::sin(phi)});
  }
  for (int i = 0; i <= kCapRings; ++i) {  // top hemisphere, equator to pole
    const double phi = 0.5 * kPi * i / kCapRings;
    profile.push_back({radius_mm * std::cos(phi), length_mm + radius_mm * std::sin(phi), std::cos(phi), std::sin(phi)});
  }
  auto points = Ptr<vtkPoints>::New();
  auto normals = Ptr<vtkFloatArray>::New();
  normals->SetNumberOfComponents(3);
  for (const ProfilePoint& p : profile) {
    for (int k = 0; k < kSides; ++k) {
      const double t = 2.0 * kPi * k / kSides, c = std::cos(t), s = std::sin(t);
      points->InsertNextPoint(p.r * c, p.r * s, p.z);
      normals->InsertNextTuple3(p.nr * c, p.nr * s, p.nz);
    }
  }
  auto strips = Ptr<vtkCellArray>::New();
  for (std::size_t ring = 0; ring + 1 < profile.size(); ++ring) {
    strips->InsertNextCell(2 * (kSides + 1));
    for (int k = 0; k <= kSides; ++k) {
      const vtkIdType column = k % kSides;
      strips->InsertCellPoint(static_cast<vtkIdType>(ring + 1) * kSides + column);
      strips->InsertCellPoint(static_cast<vtkIdType>(ring) * kSides + column);
    }
  }
  auto poly = Ptr<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetStrips(strips);
  poly->GetPointData()->SetNormals(normals);
  return poly;
}

// A frame at a with z along b - a (a capsule's pose: it is round, so the roll is free).
core::Pose segmentPose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  core::Pose X = core::Pose::Identity();
  const Eigen::Vector3d axis = b - a;
  if (axis.norm() > 1e-9) X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
  X.translation() = a;
  return X;
}

// A closed solid cylinder along z, centred on the origin (vtkCylinderSource runs along y).
Ptr<vtkActor> cylinderActor(double radius_mm, double height_mm) {
  auto cylinder = Ptr<vtkCylinderSource>::New();
  cylinder->SetRadius(radius_mm);
  cylinder->SetHeight(height_mm);
  cylinder->SetResolution(32);
  cylinder->CappingOn();
  auto mapper = Ptr<vtkPolyDataMapper>::New();
  mapper->SetInputConnection(cylinder->GetOutputPort());
  mapper->ScalarVisibilityOff();
  auto actor = Ptr<vtkActor>::New();
  actor->SetMapper(mapper);
  return actor;
}

// x -> x, y -> z, z -> -y: turns vtkCylinderSource's y axis into z.
const core::Pose& yToZ() {
  static const core::Pose X = [] {
    core::Pose R = core::Pose::Identity();
    R.linear() << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    return R;
  }();
  return X;
}

// The edges of a frustum from z = near to z = far along +z, full angles h and v, centred on
// (cx, cy), as opaque unlit lines: the camera's view and the tracker's measurement volume. Lines,
// not translucent faces: any translucent prop costs every frame VTK's order-independent
// translucency pass, which under a software renderer is most of a frame's time.
Ptr<vtkActor> frustumActor(double near_mm, double far_mm, double h_rad, double v_rad, double cx, double cy,
                           const QColor& colour) {
  const double th = std::tan(0.5 * h_rad), tv = std::tan(0.5 * v_rad);
  constexpr double kSigns[4][2] = {{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}};
  auto points = Ptr<vtkPoints>::New();
  for (double z : {near_mm, far_mm})
    for (const auto& sign : kSigns) points->InsertNextPoint(cx + sign[0] * z * th, cy + sign[1] * z * tv, z);
  auto lines = Ptr<vtkCellArray>::New();
  const auto edge = [&](vtkIdType a, vtkIdType b) {
    const vtkIdType cell[2] = {a, b};
    lines->InsertNextCell(2, cell);
  };
  for (vtkIdType i = 0; i < 4; ++i) {
    if (near_mm > 0.0) edge(i, (i + 1) % 4);  // the near end (a point when near is 0)
    edge(4 + i, 4 + (i + 1) % 4);               // the far end
    edge(i, 4 + i);                             // along the sides
  }
  auto poly = Ptr<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetLines(lines);
  Ptr<vtkActor> actor = actorFor(poly);
  actor->GetMapper()->ScalarVisibilityOff();
  setColour(actor->GetProperty(), colour);
  actor->GetProperty()->LightingOff();
  actor->PickableOff();
  return actor;
}

// A solid box (for device housings): shaded faces of one colour.
Ptr<vtkActor> solidBoxActor(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const QColor& colour) {
  auto cube = Ptr<vtkCubeSource>::New();
  cube->SetBounds(lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z());
  auto mapper = Ptr<vtkPolyDataMapper>::New();
  mapper->SetInputConnection(cube->GetOutputPort());
  mapper->ScalarVisibilityOff();
  auto actor = Ptr<vtkActor>::New();
  actor->SetMapper(mapper);
  setColour(actor->GetProperty(), colour);
  actor->GetProperty()->SetSpecular(0.2);
  actor->PickableOff();
  return actor;
}

// "0.5 m", "1 m", "-1.5 m": grid labels in metres.
std::string metres(double mm) {
  char text[32];
  std::snprintf(text, sizeof text, "%g m", std::round(mm) / 1000.0);
  return text;
}

struct FrameActors {
  Ptr<vtkActor> axes;
  Ptr<vtkBillboardTextActor3D> label;
  double axisLength_mm = -1.0;
};

struct BodyActors {
  Ptr<vtkActor> markers;
  Ptr<vtkActor> axes;
  std::vector<Eigen::Vector3d> markers_mm;  // the geometry the markers actor was built from
};

std::set<ScenePart> allParts() {
  return {ScenePart::Frames,  ScenePart::Robot,     ScenePart::Bodies, ScenePart::Workspace, ScenePart::Ghost,
          ScenePart::PlannedPoses, ScenePart::KeepOut, ScenePart::Clearance, ScenePart::Floor, ScenePart::Devices};
}

// One solid link: its geometry is kept while its length and radius stay, and only re-posed.
struct LinkActor {
  Ptr<vtkActor> actor;
  std::string name;
  double length_mm = -1.0, radius_mm = -1.0;
};

// One visual of the arm's URDF: geometry built when its shape (kind, size, mesh) changes.
struct VisualActor {
  Ptr<vtkActor> actor;  // null: a mesh that did not read (said once on stderr)
  std::string key;
  core::Pose X_GeometryShape = core::Pose::Identity();  // cylinder: y -> z
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();      // mesh: its units to mm
};

std::string visualKey(const devices::UrdfVisual& v) {
  char size[160];
  std::snprintf(size, sizeof size, "%d %.6g %.6g %.6g %.6g %.6g %.6g ", static_cast<int>(v.kind), v.size_mm.x(),
                v.size_mm.y(), v.size_mm.z(), v.mesh_scale.x(), v.mesh_scale.y(), v.mesh_scale.z());
  return size + v.mesh.string();
}

// The solid of one URDF visual about its own origin, or null for a mesh VTK could not read.
Ptr<vtkActor> visualActor(const devices::UrdfVisual& v, core::Pose& X_Shape, Eigen::Vector3d& scale) {
  X_Shape = core::Pose::Identity();
  scale = Eigen::Vector3d::Ones();
  using Kind = devices::UrdfVisual::Kind;
  switch (v.kind) {
    case Kind::Box: {
      auto box = Ptr<vtkCubeSource>::New();
      box->SetXLength(v.size_mm.x());
      box->SetYLength(v.size_mm.y());
      box->SetZLength(v.size_mm.z());
      box->Update();
      return actorFor(box->GetOutput());
    }
    case Kind::Cylinder:
      X_Shape = yToZ();
      return cylinderActor(v.size_mm.x(), v.size_mm.z());
    case Kind::Sphere: {
      auto sphere = Ptr<vtkSphereSource>::New();
      sphere->SetRadius(v.size_mm.x());
      sphere->SetThetaResolution(32);
      sphere->SetPhiResolution(16);
      sphere->Update();
      return actorFor(sphere->GetOutput());
    }
    case Kind::Mesh: {
      auto reader = Ptr<vtkSTLReader>::New();
      reader->SetFileName(v.mesh.string().c_str());
      reader->Update();
      vtkPolyData* mesh = reader->GetOutput();
      if (reader->GetErrorCode() != 0 || !mesh || mesh->GetNumberOfPoints() == 0) {
        std::fprintf(stderr, "pamc-studio: link %s: STL mesh %s not read, not drawn\n", v.link.c_str(),
                     v.mesh.string().c_str());
        return nullptr;
      }
      auto poly = Ptr<vtkPolyData>::New();
      poly->ShallowCopy(mesh);
      scale = v.mesh_scale * 1000.0;  // mesh units x scale = m
      return actorFor(poly);
    }
  }
  return nullptr;
}

// A joint housing about a joint axis (or the flange's disc), likewise re-posed only.
struct JointActor {
  Ptr<vtkActor> actor;
  double radius_mm = -1.0, height_mm = -1.0;
};

// Props that ride on one frame (the camera on T, the tracker on K): re-posed as the frame moves.
struct RiderActors {
  explicit RiderActors(const char* frameName) : frame(frameName) {}
  std::vector<Ptr<vtkProp3D>> props;
  const std::string frame;
};

}  // namespace

struct VtkSceneRenderer::Impl {
  Ptr<vtkRenderer> renderer = Ptr<vtkRenderer>::New();
  SceneStyle style = SceneStyle::studioDefaults();
  std::set<ScenePart> dirty = allParts();
  bool styleDirty = true;

  std::map<std::string, FrameActors> frames;
  std::map<std::string, BodyActors> bodies;
  std::vector<LinkActor> links;
  std::vector<VisualActor> visuals;
  std::vector<JointActor> jointHousings;
  std::vector<Ptr<vtkProp>> floor;
  RiderActors camera{"T"}, tracker{SceneModel::kTrackerFrame};
  Ptr<vtkActor> workspace;
  Ptr<vtkActor> ghostAxes, ghostMarker;
  std::vector<Ptr<vtkActor>> ghostLinks;  // the ghost arm (a take's posture), rebuilt with it
  std::vector<Ptr<vtkActor>> planned;
  std::vector<Ptr<vtkProp>> keepOut;
  Ptr<vtkBillboardTextActor3D> clearanceLabel;
  Ptr<vtkActor> clearanceLine;

  std::optional<CameraPreset> pendingPreset = CameraPreset::Front;
  std::optional<std::string> followed;
  std::optional<Eigen::Vector3d> followedOrigin;

  void remove(vtkProp* prop) {
    if (prop) renderer->RemoveViewProp(prop);
  }
  void syncFrames(const SceneModel& model);
  void syncRobot(const SceneModel& model);
  void syncVisuals(const SceneModel& model);
  void syncBodies(const SceneModel& model);
  void syncWorkspace(const SceneModel& model);
  void syncGhost(const SceneModel& model);
  void syncPlanned(const SceneModel& model);
  void syncKeepOut(const SceneModel& model);
  void syncClearance(const SceneModel& model);
  void syncFloor(const SceneModel& model);
  void syncDevices(const SceneModel& model);
  void poseRider(RiderActors& rider, const SceneModel& model);
  void tintLinks(const SceneModel& model);
  void applyPreset(CameraPreset preset, const SceneModel& model);
  void followStep(const SceneModel& model);
};

VtkSceneRenderer::VtkSceneRenderer() : d(std::make_unique<Impl>()) {
  d->renderer->SetBackground(d->style.background.redF(), d->style.background.greenF(),
                             d->style.background.blueF());
}

VtkSceneRenderer::~VtkSceneRenderer() = default;

vtkRenderer* VtkSceneRenderer::renderer() const { return d->renderer; }

void VtkSceneRenderer::prepareRenderWindow() {
  if (vtkRenderWindow* window = d->renderer->GetRenderWindow()) window->SetMultiSamples(0);
}

void VtkSceneRenderer::markDirty(ScenePart part) { d->dirty.insert(part); }

void VtkSceneRenderer::setStyle(const SceneStyle& style) {
  d->style = style;
  d->styleDirty = true;
  d->dirty = allParts();
}

void VtkSceneRenderer::requestCameraPreset(CameraPreset preset) { d->pendingPreset = preset; }

void VtkSceneRenderer::followFrame(std::optional<std::string> name) {
  d->followed = std::move(name);
  d->followedOrigin.reset();
}

void VtkSceneRenderer::sync(const SceneModel& model) {
  if (d->styleDirty) {
    const QColor& bg = d->style.background;
    d->renderer->SetBackground(bg.redF(), bg.greenF(), bg.blueF());
    d->styleDirty = false;
  }
  const std::set<ScenePart> dirty = std::exchange(d->dirty, {});
  if (dirty.count(ScenePart::Frames)) d->syncFrames(model);
  if (dirty.count(ScenePart::Robot)) d->syncRobot(model);
  if (dirty.count(ScenePart::Bodies)) d->syncBodies(model);
  if (dirty.count(ScenePart::Workspace)) d->syncWorkspace(model);
  if (dirty.count(ScenePart::Ghost)) d->syncGhost(model);
  if (dirty.count(ScenePart::PlannedPoses)) d->syncPlanned(model);
  if (dirty.count(ScenePart::KeepOut)) d->syncKeepOut(model);
  // The clearance line is placed through X_WB: it follows the frames.
  if (dirty.count(ScenePart::Clearance) || dirty.count(ScenePart::Frames)) d->syncClearance(model);
  if (dirty.count(ScenePart::Clearance) || dirty.count(ScenePart::Robot)) d->tintLinks(model);
  if (dirty.count(ScenePart::Floor) || dirty.count(ScenePart::Workspace)) d->syncFloor(model);
  if (dirty.count(ScenePart::Devices)) {
    d->syncDevices(model);
  } else if (dirty.count(ScenePart::Frames)) {
    d->poseRider(d->camera, model);
    d->poseRider(d->tracker, model);
  }

  // The first preset waits until there is something to frame.
  if (d->pendingPreset && !model.pointsInWorld(false).empty()) {
    d->applyPreset(*d->pendingPreset, model);
    d->pendingPreset.reset();
    d->followedOrigin.reset();
  }
  d->followStep(model);
  d->renderer->ResetCameraClippingRange();
}

void VtkSceneRenderer::Impl::syncFrames(const SceneModel& model) {
  // Drop actors of frames that are gone or hidden.
  for (auto it = frames.begin(); it != frames.end();) {
    const bool keep = model.frames().count(it->first) && style.frameStyle(it->first).visible;
    if (!keep) {
      remove(it->second.axes);
      remove(it->second.label);
      it = frames.erase(it);
    } else {
      ++it;
    }
  }
  for (const auto& [name, X_WFrame] : model.frames()) {
    const FrameStyle fs = style.frameStyle(name);
    if (!fs.visible) continue;
    FrameActors& actors = frames[name];
    if (actors.axisLength_mm != fs.axisLength_mm) {
      remove(actors.axes);
      actors.axes = axesActor(fs.axisLength_mm);
      actors.axisLength_mm = fs.axisLength_mm;
      renderer->AddActor(actors.axes);
    }
    actors.axes->SetUserMatrix(toVtk(X_WFrame));
    if (fs.label.isEmpty()) {
      remove(actors.label);
      actors.label = nullptr;
    } else {
      if (!actors.label) {
        actors.label = labelActor();
        renderer->AddActor(actors.label);
      }
      actors.label->SetInput(fs.label.toUtf8().constData());
      actors.label->GetTextProperty()->SetColor(fs.labelColor.redF(), fs.labelColor.greenF(),
                                                fs.labelColor.blueF());
      // Between the axes, clear of the origin (where joints and markers sit), short of the tips.
      const Eigen::Vector3d at =
          X_WFrame * (Eigen::Vector3d(0.3, 0.3, 0.3) * std::max(fs.axisLength_mm, 60.0));
      placeLabel(actors.label, at);
    }
  }
}

// The arm as shaded solids: a capsule per link (the collision model's, when the model has them;
// else between consecutive joint origins) and a housing about each joint axis (z of each joint
// frame), the flange as a disc. Geometry is built when a link's size changes; a new posture only
// moves the actors, which is what keeps a robot streaming at 100 Hz cheap to draw.
void VtkSceneRenderer::Impl::syncRobot(const SceneModel& model) {
  syncVisuals(model);
  const auto& joints = model.robotJointFrames();
  std::vector<core::Capsule> capsules = model.robotLinks();
  const bool fromUrdf = !model.robotVisuals().empty();
  if (!style.robotVisible || joints.empty() || fromUrdf) capsules.clear();
  if (capsules.empty() && style.robotVisible && !fromUrdf) {
    // Coincident origins (common with DH frames) would make degenerate links.
    std::vector<Eigen::Vector3d> origins;
    for (const auto& X_BJ : joints)
      if (origins.empty() || (origins.back() - X_BJ.translation()).norm() > 1e-6) origins.push_back(X_BJ.translation());
    for (std::size_t i = 0; i + 1 < origins.size(); ++i)
      capsules.push_back({"link " + std::to_string(i + 1), origins[i], origins[i + 1], style.robotLinkRadius_mm});
  }
  const core::Pose X_WB = model.X_WB();

  while (links.size() > capsules.size()) {
    remove(links.back().actor);
    links.pop_back();
  }
  links.resize(capsules.size());
  for (std::size_t i = 0; i < capsules.size(); ++i) {
    const core::Capsule& c = capsules[i];
    LinkActor& link = links[i];
    const double length = (c.b_mm - c.a_mm).norm();
    if (!link.actor || std::abs(link.length_mm - length) > 1e-3 || link.radius_mm != c.radius_mm) {
      remove(link.actor);
      link.actor = actorFor(capsulePolyData(length, c.radius_mm));
      link.actor->GetMapper()->ScalarVisibilityOff();
      link.actor->GetProperty()->SetSpecular(0.35);
      link.actor->GetProperty()->SetSpecularPower(30.0);
      link.actor->GetProperty()->SetDiffuse(0.85);
      link.actor->GetProperty()->SetAmbient(0.12);
      link.length_mm = length;
      link.radius_mm = c.radius_mm;
      renderer->AddActor(link.actor);
    }
    link.name = c.name;
    link.actor->SetUserMatrix(toVtk(X_WB * segmentPose(c.a_mm, c.b_mm)));
  }

  // Housings: as wide as the nearest link and a little more, centred on the joint's origin.
  std::vector<std::pair<core::Pose, std::pair<double, double>>> housings;  // pose in B, (radius, height)
  if (style.robotVisible && !capsules.empty()) {
    for (std::size_t j = 1; j < joints.size(); ++j) {
      const Eigen::Vector3d o = joints[j].translation();
      double nearest = std::numeric_limits<double>::infinity(), radius = style.robotLinkRadius_mm;
      for (const core::Capsule& c : capsules) {
        const Eigen::Vector3d ab = c.b_mm - c.a_mm;
        const double t = ab.squaredNorm() > 0.0 ? std::clamp((o - c.a_mm).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
        const double distance = (c.a_mm + t * ab - o).norm();
        if (distance < nearest) {
          nearest = distance;
          radius = c.radius_mm;
        }
      }
      const bool flange = j + 1 == joints.size();
      const double r = flange ? radius * 0.9 : radius * 1.12;
      const double h = flange ? 12.0 : radius * 2.3;
      // The flange's disc sits just behind its face.
      const core::Pose X_BHousing = flange ? joints[j] * Eigen::Translation3d(0.0, 0.0, -0.5 * h) : joints[j];
      housings.push_back({X_BHousing, {r, h}});
    }
  }
  while (jointHousings.size() > housings.size()) {
    remove(jointHousings.back().actor);
    jointHousings.pop_back();
  }
  jointHousings.resize(housings.size());
  for (std::size_t j = 0; j < housings.size(); ++j) {
    JointActor& housing = jointHousings[j];
    const auto [r, h] = housings[j].second;
    if (!housing.actor || housing.radius_mm != r || housing.height_mm != h) {
      remove(housing.actor);
      housing.actor = cylinderActor(r, h);
      housing.actor->GetProperty()->SetSpecular(0.4);
      housing.actor->GetProperty()->SetSpecularPower(40.0);
      housing.radius_mm = r;
      housing.height_mm = h;
      renderer->AddActor(housing.actor);
    }
    setColour(housing.actor->GetProperty(), style.robotJointColor);
    housing.actor->SetUserMatrix(toVtk(X_WB * housings[j].first * yToZ()));
  }
}

// The arm from its URDF's visuals (the model has them when robot_urdf loaded): a solid per
// visual, built when its shape changes and re-posed with each posture, in the URDF's colour or
// the robot's.
void VtkSceneRenderer::Impl::syncVisuals(const SceneModel& model) {
  const std::vector<RobotVisual>& wanted = style.robotVisible ? model.robotVisuals() : std::vector<RobotVisual>{};
  while (visuals.size() > wanted.size()) {
    remove(visuals.back().actor);
    visuals.pop_back();
  }
  visuals.resize(wanted.size());
  const core::Pose X_WB = model.X_WB();
  for (std::size_t i = 0; i < wanted.size(); ++i) {
    const devices::UrdfVisual& v = wanted[i].visual;
    VisualActor& drawn = visuals[i];
    const std::string key = visualKey(v);
    if (drawn.key != key) {
      remove(drawn.actor);
      drawn.key = key;
      drawn.actor = visualActor(v, drawn.X_GeometryShape, drawn.scale);
      if (drawn.actor) {
        drawn.actor->GetMapper()->ScalarVisibilityOff();
        drawn.actor->GetProperty()->SetSpecular(0.35);
        drawn.actor->GetProperty()->SetSpecularPower(30.0);
        drawn.actor->GetProperty()->SetDiffuse(0.85);
        drawn.actor->GetProperty()->SetAmbient(0.12);
        renderer->AddActor(drawn.actor);
      }
    }
    if (!drawn.actor) continue;
    setColour(drawn.actor->GetProperty(),
              v.rgba ? QColor::fromRgbF(static_cast<float>((*v.rgba)[0]), static_cast<float>((*v.rgba)[1]),
                                        static_cast<float>((*v.rgba)[2]))
                     : style.robotColor);
    Ptr<vtkMatrix4x4> matrix = toVtk(X_WB * wanted[i].X_BVisual * drawn.X_GeometryShape);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) matrix->SetElement(r, c, matrix->GetElement(r, c) * drawn.scale[c]);
    drawn.actor->SetUserMatrix(matrix);
  }
}

// The links named in the smallest clearance ("forearm and keep-out ...") in the clearance colour
// while it is shown, the others in the robot's.
void VtkSceneRenderer::Impl::tintLinks(const SceneModel& model) {
  const auto& clearance = model.clearance();
  for (LinkActor& link : links) {
    bool named = false;
    if (clearance && !link.name.empty()) {
      const std::string& between = clearance->clearance.between;
      named = between.rfind(link.name + " and ", 0) == 0 ||
              (between.size() > link.name.size() + 5 &&
               between.compare(between.size() - link.name.size() - 5, std::string::npos, " and " + link.name) == 0);
    }
    setColour(link.actor->GetProperty(), named ? style.clearanceColor : style.robotColor);
  }
}

// The floor: a grid every 100 mm (brighter every 500 mm, with labels in metres), z = floor in B,
// wide enough for the workspace box and at least 1 m around the base. Lines only, one pixel
// wide: a filled plane or wide lines (a geometry shader) cost a software renderer much of a
// frame.
void VtkSceneRenderer::Impl::syncFloor(const SceneModel& model) {
  for (const auto& prop : floor) remove(prop);
  floor.clear();
  const auto& floorZ = model.floor();
  if (!style.floorVisible || !floorZ) return;
  constexpr double kMinor = 100.0, kMajor = 500.0;
  Eigen::Vector2d lo(-1000.0, -1000.0), hi(1000.0, 1000.0);
  if (const auto& box = model.workspaceBox()) {
    lo = lo.cwiseMin(box->min_B_mm.head<2>());
    hi = hi.cwiseMax(box->max_B_mm.head<2>());
  }
  for (int axis = 0; axis < 2; ++axis) {
    lo[axis] = std::floor(lo[axis] / kMajor) * kMajor;
    hi[axis] = std::ceil(hi[axis] / kMajor) * kMajor;
  }
  const double z = *floorZ;
  const Ptr<vtkMatrix4x4> placement = toVtk(model.X_WB());

  for (const bool major : {false, true}) {
    auto points = Ptr<vtkPoints>::New();
    auto lines = Ptr<vtkCellArray>::New();
    const auto line = [&](double x0, double y0, double x1, double y1) {
      const vtkIdType a = points->InsertNextPoint(x0, y0, z), b = points->InsertNextPoint(x1, y1, z);
      const vtkIdType cell[2] = {a, b};
      lines->InsertNextCell(2, cell);
    };
    const auto isMajor = [&](double v) { return std::abs(std::remainder(v, kMajor)) < 1e-6; };
    for (double x = lo.x(); x <= hi.x() + 1e-6; x += kMinor)
      if (isMajor(x) == major) line(x, lo.y(), x, hi.y());
    for (double y = lo.y(); y <= hi.y() + 1e-6; y += kMinor)
      if (isMajor(y) == major) line(lo.x(), y, hi.x(), y);
    auto poly = Ptr<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->SetLines(lines);
    Ptr<vtkActor> grid = actorFor(poly);
    grid->GetMapper()->ScalarVisibilityOff();
    setColour(grid->GetProperty(), major ? style.floorMajorColor : style.floorMinorColor);
    grid->GetProperty()->LightingOff();
    grid->PickableOff();
    grid->SetUserMatrix(placement);
    renderer->AddActor(grid);
    floor.push_back(grid);
  }
  // Labels along two edges of the grid: x along the y = lo edge, y along the x = lo edge.
  const core::Pose X_WB = model.X_WB();
  const auto label = [&](const Eigen::Vector3d& at_B, const std::string& text) {
    Ptr<vtkBillboardTextActor3D> l = labelActor();
    l->SetInput(text.c_str());
    l->GetTextProperty()->SetFontSize(13);
    l->GetTextProperty()->BoldOff();
    l->GetTextProperty()->SetShadow(0);
    l->GetTextProperty()->SetColor(style.floorLabelColor.redF(), style.floorLabelColor.greenF(), style.floorLabelColor.blueF());
    const Eigen::Vector3d at = X_WB * at_B;
    l->SetPosition(at.x(), at.y(), at.z());
    renderer->AddActor(l);
    floor.push_back(l);
  };
  for (double x = lo.x(); x <= hi.x() + 1e-6; x += kMajor) label({x, lo.y(), z}, "x " + metres(x));
  for (double y = lo.y() + kMajor; y <= hi.y() + 1e-6; y += kMajor) label({lo.x(), y, z}, "y " + metres(y));
}

// The camera at T: its body (the camera volume) and its frustum along T's +z; the tracker at K:
// its housing (a bar) and its measurement volume.
void VtkSceneRenderer::Impl::syncDevices(const SceneModel& model) {
  for (RiderActors* rider : {&camera, &tracker}) {
    for (const auto& prop : rider->props) remove(prop);
    rider->props.clear();
  }
  if (!style.camerasVisible) return;
  if (const auto& c = model.cameraBody()) {
    camera.props.push_back(solidBoxActor(c->body_min_T_mm, c->body_max_T_mm, style.cameraBodyColor));
    camera.props.push_back(
        frustumActor(0.0, c->frustumDepth_mm, c->horizontalFov_rad, c->verticalFov_rad, 0.0, 0.0, style.frustumColor));
  }
  if (const auto& t = model.trackerBody()) {
    tracker.props.push_back(solidBoxActor(t->housing_min_K_mm, t->housing_max_K_mm, style.trackerBodyColor));
    const double cx = 0.5 * (t->housing_min_K_mm.x() + t->housing_max_K_mm.x());
    tracker.props.push_back(frustumActor(t->near_mm, t->far_mm, t->horizontalAngle_rad, t->verticalAngle_rad, cx, 0.0,
                                         style.trackerVolumeColor));
  }
  for (RiderActors* rider : {&camera, &tracker})
    for (const auto& prop : rider->props) renderer->AddViewProp(prop);
  poseRider(camera, model);
  poseRider(tracker, model);
}

void VtkSceneRenderer::Impl::poseRider(RiderActors& rider, const SceneModel& model) {
  const std::optional<core::Pose> X_WFrame = model.frame(rider.frame);
  const Ptr<vtkMatrix4x4> placement = X_WFrame ? toVtk(*X_WFrame) : nullptr;
  for (const auto& prop : rider.props) {
    prop->SetVisibility(X_WFrame.has_value());
    if (placement) prop->SetUserMatrix(placement);
  }
}

void VtkSceneRenderer::Impl::syncBodies(const SceneModel& model) {
  for (auto it = bodies.begin(); it != bodies.end();) {
    if (!style.bodiesVisible || !model.trackedBodies().count(it->first)) {
      remove(it->second.markers);
      remove(it->second.axes);
      it = bodies.erase(it);
    } else {
      ++it;
    }
  }
  if (!style.bodiesVisible) return;
  for (const auto& [name, body] : model.trackedBodies()) {
    BodyActors& actors = bodies[name];
    if (!actors.axes) {
      actors.axes = axesActor(style.bodyAxisLength_mm);
      renderer->AddActor(actors.axes);
    }
    if (!actors.markers || actors.markers_mm != body.markers_mm) {
      remove(actors.markers);
      actors.markers = spheresActor(body.markers_mm, style.markerRadius_mm);
      actors.markers_mm = body.markers_mm;
      renderer->AddActor(actors.markers);
    }
    const Ptr<vtkMatrix4x4> X_WBody = toVtk(body.X_WBody);
    actors.axes->SetUserMatrix(X_WBody);
    actors.markers->SetUserMatrix(X_WBody);
    setColour(actors.markers->GetProperty(), body.visible ? style.markerColor : style.hiddenMarkerColor);
    actors.axes->SetVisibility(body.visible);
  }
}

void VtkSceneRenderer::Impl::syncWorkspace(const SceneModel& model) {
  remove(workspace);
  workspace = nullptr;
  const auto& box = model.workspaceBox();
  if (!style.workspaceVisible || !box) return;
  workspace = actorFor(boxEdges(box->min_B_mm, box->max_B_mm));
  workspace->GetMapper()->ScalarVisibilityOff();
  setColour(workspace->GetProperty(), style.workspaceColor);
  workspace->GetProperty()->LightingOff();
  workspace->GetProperty()->SetLineWidth(2.0);
  workspace->PickableOff();
  workspace->SetUserMatrix(toVtk(model.X_WB()));
  renderer->AddActor(workspace);
}

void VtkSceneRenderer::Impl::syncGhost(const SceneModel& model) {
  remove(ghostAxes);
  remove(ghostMarker);
  ghostAxes = ghostMarker = nullptr;
  for (const auto& actor : ghostLinks) remove(actor);
  ghostLinks.clear();
  if (!style.ghostVisible) return;
  // The ghost arm: a few translucent capsules, built anew with each posture (a scrub, not a
  // stream: cheap enough).
  for (const core::Capsule& c : model.ghostArm()) {
    Ptr<vtkActor> link = actorFor(capsulePolyData((c.b_mm - c.a_mm).norm(), c.radius_mm));
    link->GetMapper()->ScalarVisibilityOff();
    setColour(link->GetProperty(), style.ghostColor);
    link->GetProperty()->SetOpacity(style.ghostOpacity);
    link->PickableOff();
    link->SetUserMatrix(toVtk(model.X_WB() * segmentPose(c.a_mm, c.b_mm)));
    renderer->AddActor(link);
    ghostLinks.push_back(link);
  }
  const auto& ghost = model.ghostFlange();
  if (!ghost) return;
  const Ptr<vtkMatrix4x4> X_WGhost = toVtk(model.X_WB() * *ghost);
  ghostAxes = axesActor(style.ghostAxisLength_mm);
  ghostAxes->GetProperty()->SetOpacity(style.ghostOpacity);
  ghostAxes->SetUserMatrix(X_WGhost);
  renderer->AddActor(ghostAxes);
  ghostMarker = spheresActor({Eigen::Vector3d::Zero()}, style.ghostAxisLength_mm * 0.25);
  setColour(ghostMarker->GetProperty(), style.ghostColor);
  ghostMarker->GetProperty()->SetOpacity(style.ghostOpacity);
  ghostMarker->SetUserMatrix(X_WGhost);
  renderer->AddActor(ghostMarker);
}

// The multi-pose plan: small translucent flange axes, the current pose larger with a marker.
void VtkSceneRenderer::Impl::syncPlanned(const SceneModel& model) {
  for (const auto& actor : planned) remove(actor);
  planned.clear();
  if (!style.ghostVisible) return;
  const auto& poses = model.plannedPoses();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const bool current = static_cast<int>(i) == model.currentPlannedPose();
    const Ptr<vtkMatrix4x4> X_WPlanned = toVtk(model.X_WB() * poses[i]);
    Ptr<vtkActor> axes = axesActor(style.ghostAxisLength_mm * (current ? 0.8 : 0.45));
    axes->GetProperty()->SetOpacity(current ? 1.0 : style.ghostOpacity);
    axes->SetUserMatrix(X_WPlanned);
    renderer->AddActor(axes);
    planned.push_back(axes);
    if (current) {
      Ptr<vtkActor> marker = spheresActor({Eigen::Vector3d::Zero()}, style.ghostAxisLength_mm * 0.15);
      setColour(marker->GetProperty(), style.ghostColor);
      marker->SetUserMatrix(X_WPlanned);
      renderer->AddActor(marker);
      planned.push_back(marker);
    }
  }
}

// Keep-out boxes: translucent faces, opaque edges and the box's name, in W or B as given.
void VtkSceneRenderer::Impl::syncKeepOut(const SceneModel& model) {
  for (const auto& prop : keepOut) remove(prop);
  keepOut.clear();
  if (!style.keepOutVisible) return;
  for (const core::KeepOutBox& box : model.keepOutBoxes()) {
    const core::Pose X_WBox = box.frame == core::KeepOutBox::Frame::Base ? model.X_WB() : core::Pose::Identity();
    const Ptr<vtkMatrix4x4> placement = toVtk(X_WBox);
    auto cube = Ptr<vtkCubeSource>::New();
    cube->SetBounds(box.min_mm.x(), box.max_mm.x(), box.min_mm.y(), box.max_mm.y(), box.min_mm.z(), box.max_mm.z());
    auto mapper = Ptr<vtkPolyDataMapper>::New();
    mapper->SetInputConnection(cube->GetOutputPort());
    mapper->ScalarVisibilityOff();
    auto faces = Ptr<vtkActor>::New();
    faces->SetMapper(mapper);
    setColour(faces->GetProperty(), style.keepOutColor);
    faces->GetProperty()->SetOpacity(style.keepOutOpacity);
    faces->PickableOff();
    faces->SetUserMatrix(placement);
    renderer->AddActor(faces);
    keepOut.push_back(faces);

    Ptr<vtkActor> edges = actorFor(boxEdges(box.min_mm, box.max_mm));
    edges->GetMapper()->ScalarVisibilityOff();
    setColour(edges->GetProperty(), style.keepOutColor);
    edges->GetProperty()->LightingOff();
    edges->GetProperty()->SetLineWidth(2.0);
    edges->PickableOff();
    edges->SetUserMatrix(placement);
    renderer->AddActor(edges);
    keepOut.push_back(edges);

    if (!box.name.empty()) {
      Ptr<vtkBillboardTextActor3D> label = labelActor();
      label->SetInput(box.name.c_str());
      label->GetTextProperty()->SetColor(style.keepOutColor.redF(), style.keepOutColor.greenF(),
                                         style.keepOutColor.blueF());
      const Eigen::Vector3d top = X_WBox * Eigen::Vector3d(box.min_mm.x(), box.min_mm.y(), box.max_mm.z());
      label->SetPosition(top.x(), top.y(), top.z());
      renderer->AddActor(label);
      keepOut.push_back(label);
    }
  }
}

// The arm's smallest clearance while it moves: a line between the two closest points, and the
// distance and the pair in words at its middle.
void VtkSceneRenderer::Impl::syncClearance(const SceneModel& model) {
  const auto& clearance = model.clearance();
  if (!clearance) {
    remove(clearanceLabel);
    remove(clearanceLine);
    clearanceLabel = nullptr;
    clearanceLine = nullptr;
    return;
  }
  if (!clearanceLabel) {
    clearanceLabel = labelActor();
    clearanceLabel->GetTextProperty()->SetColor(style.clearanceColor.redF(), style.clearanceColor.greenF(),
                                                style.clearanceColor.blueF());
    renderer->AddActor(clearanceLabel);
    auto points = Ptr<vtkPoints>::New();
    points->SetNumberOfPoints(2);
    auto lines = Ptr<vtkCellArray>::New();
    const vtkIdType cell[2] = {0, 1};
    lines->InsertNextCell(2, cell);
    auto poly = Ptr<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->SetLines(lines);
    clearanceLine = actorFor(poly);
    clearanceLine->GetMapper()->ScalarVisibilityOff();
    setColour(clearanceLine->GetProperty(), style.clearanceColor);
    clearanceLine->GetProperty()->LightingOff();
    clearanceLine->GetProperty()->SetLineWidth(kAxisLineWidth);
    clearanceLine->PickableOff();
    renderer->AddActor(clearanceLine);
  }
  const core::Clearance& c = clearance->clearance;
  const std::string distance =
      std::isfinite(c.distance_mm) ? std::to_string(static_cast<long>(std::lround(c.distance_mm))) + " mm" : std::string("clear");
  clearanceLabel->SetInput(("clearance " + distance + (c.between.empty() ? "" : ": " + c.between)).c_str());
  const Eigen::Vector3d a = model.X_WB() * clearance->first_mm, b = model.X_WB() * clearance->second_mm;
  auto* poly = vtkPolyData::SafeDownCast(clearanceLine->GetMapper()->GetInput());
  poly->GetPoints()->SetPoint(0, a.data());
  poly->GetPoints()->SetPoint(1, b.data());
  poly->GetPoints()->Modified();
  poly->Modified();
  placeLabel(clearanceLabel, 0.5 * (a + b));
}

void VtkSceneRenderer::Impl::applyPreset(CameraPreset preset, const SceneModel& model) {
  const Eigen::Matrix3d R_WB = model.X_WB().linear();
  Eigen::Vector3d towardsCamera = R_WB.col(0), up = R_WB.col(2);  // Front
  switch (preset) {
    case CameraPreset::Front:
      break;
    case CameraPreset::Top:
      towardsCamera = R_WB.col(2);
      up = -R_WB.col(0);
      break;
    case CameraPreset::Oblique:
      towardsCamera = R_WB * Eigen::Vector3d(1.0, -0.85, 0.65).normalized();
      up = R_WB.col(2);
      break;
  }
  const Eigen::Vector3d d = towardsCamera.normalized();
  const Eigen::Vector3d u = (up - up.dot(d) * d).normalized();
  const Eigen::Vector3d r = u.cross(d);

  // Everything that must be in the picture: the model's points and the tips of drawn axes
  // (labels sit between the axes, so they are inside too). Not the workspace box: it is context,
  // often far larger than the arm, and framing it would shrink what the operator watches.
  std::vector<Eigen::Vector3d> points = model.pointsInWorld(false);
  for (const auto& [name, X_WFrame] : model.frames()) {
    const FrameStyle fs = style.frameStyle(name);
    if (!fs.visible || name == SceneModel::kTrackerFrame) continue;  // the tracker is context
    for (int axis = 0; axis < 3; ++axis)
      points.push_back(X_WFrame * (Eigen::Vector3d::Unit(axis) * fs.axisLength_mm));
  }
  // Centre the extents across the view, then step back until every point is inside both the
  // vertical and the horizontal field of view, with a small margin.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const auto& p : points) {
    const Eigen::Vector3d v(p.dot(r), p.dot(u), p.dot(d));
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3d mid = 0.5 * (lo + hi);
  const Eigen::Vector3d centre = mid.x() * r + mid.y() * u + mid.z() * d;
  constexpr double kViewAngleDeg = 30.0, kMargin = 1.08;
  const double tanHalf = std::tan(0.5 * kViewAngleDeg * 3.14159265358979323846 / 180.0);
  const double aspect = std::max(renderer->GetTiledAspectRatio(), 1e-3);
  double distance = 100.0;
  for (const auto& p : points) {
    const Eigen::Vector3d q = p - centre;
    const double x = std::abs(q.dot(r)) * kMargin, y = std::abs(q.dot(u)) * kMargin, z = q.dot(d);
    distance = std::max({distance, z + y / tanHalf, z + x / (tanHalf * aspect)});
  }
  vtkCamera* camera = renderer->GetActiveCamera();
  const Eigen::Vector3d position = centre + d * distance;
  camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
  camera->SetPosition(position.x(), position.y(), position.z());
  camera->SetViewUp(u.x(), u.y(), u.z());
  camera->SetViewAngle(kViewAngleDeg);
}

void VtkSceneRenderer::Impl::followStep(const SceneModel& model) {
  if (!followed) return;
  const std::optional<core::Pose> X_WFrame = model.frame(*followed);
  if (!X_WFrame) return;  // keeps the camera where it is until the frame reappears
  const Eigen::Vector3d origin = X_WFrame->translation();
  vtkCamera* camera = renderer->GetActiveCamera();
  double fp[3], pos[3];
  camera->GetFocalPoint(fp);
  camera->GetPosition(pos);
  // First step: centre on the frame keeping the viewing direction; then move with it.
  const Eigen::Vector3d delta = followedOrigin ? Eigen::Vector3d(origin - *followedOrigin)
                                               : Eigen::Vector3d(origin - Eigen::Vector3d(fp[0], fp[1], fp[2]));
  camera->SetFocalPoint(fp[0] + delta.x(), fp[1] + delta.y(), fp[2] + delta.z());
  camera->SetPosition(pos[0] + delta.x(), pos[1] + delta.y(), pos[2] + delta.z());
  followedOrigin = origin;
}

std::optional<Eigen::Vector2d> VtkSceneRenderer::worldToDisplay(const Eigen::Vector3d& p_W) const {
  vtkCamera* camera = d->renderer->GetActiveCamera();
  double pos[3], fp[3];
  camera->GetPosition(pos);
  camera->GetFocalPoint(fp);
  const Eigen::Vector3d view = Eigen::Vector3d(fp[0], fp[1], fp[2]) - Eigen::Vector3d(pos[0], pos[1], pos[2]);
  if (view.dot(p_W - Eigen::Vector3d(pos[0], pos[1], pos[2])) <= 0.0) return std::nullopt;
  d->renderer->SetWorldPoint(p_W.x(), p_W.y(), p_W.z(), 1.0);
  d->renderer->WorldToDisplay();
  double display[3];
  d->renderer->GetDisplayPoint(display);
  return Eigen::Vector2d(display[0], display[1]);
}

}  // namespace pamc::ui
