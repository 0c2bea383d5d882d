#include "drivers/sim/world/sim_world.h"

#include <cmath>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>

#include "drivers/sim/textures.h"

namespace laserbt::drivers::sim::world {
namespace {

Eigen::Isometry3d shifted(const Eigen::Isometry3d& X, const Eigen::Vector3d& offset_local) {
  Eigen::Isometry3d out = X;
  out.translation() += X.linear() * offset_local;
  return out;
}

Primitive partPrimitive(const ObjectPart& part, const Eigen::Isometry3d& X_BasePart) {
  switch (part.shape) {
    case PartShape::kBox:
      return Primitive::box(X_BasePart, part.dims, part.material);
    case PartShape::kSphere:
      return Primitive::sphere(X_BasePart.translation(), part.dims.x(), part.material);
    case PartShape::kCylinder:
      return Primitive::cylinder(X_BasePart, part.dims.x(), part.dims.y(), part.material);
    case PartShape::kCapsule:
      return Primitive::capsule(X_BasePart, part.dims.x(), part.dims.y(), part.material);
  }
  return Primitive::box(X_BasePart, part.dims, part.material);
}

// The jaws as two thin boxes either side of the tool origin, reaching back along -z.
constexpr double kJawThickness = 0.008;  // along tool y [m]
constexpr double kJawDepth = 0.02;       // along tool x [m]

}  // namespace

struct SimWorld::Impl {
  WorldDescription world;
  SimWorldParams params;
  ArmGeometryFn geometry_fn;
  ManualClock clock;
  std::unique_ptr<SimArm> arm;
  std::unique_ptr<SimObjects> objects;
  std::unique_ptr<SimGripper> gripper;
  std::unique_ptr<SimulatedUser> user;
  std::unique_ptr<SimCamera> camera;
  CameraParams camera_params;
  Eigen::Isometry3d X_CameraBase;

  Scene scene;
  std::vector<SurfaceKind> surface_of;  // per primitive
  std::vector<int> object_of;           // per primitive, -1 when none
  std::size_t first_object_primitive = 0;
  std::size_t first_arm_primitive = 0;

  std::vector<double> q;
  ArmGeometry geometry_scratch;
  ArmGeometry geometry;
  mutable std::mutex geometry_mutex;

  mutable std::mutex result_mutex;
  LaserHit hit;
  SpotSample spot;

  std::mt19937_64 rng;
  std::uint64_t frame = 0;  // frame times crossed so far
  Timestamp next_frame{0};
  Duration period{0};

  Impl(WorldDescription w, SimWorldParams p, ArmGeometryFn fn)
      : world(std::move(w)),
        params(std::move(p)),
        geometry_fn(std::move(fn)),
        clock(params.start),
        rng(params.seed) {}

  void add(const Primitive& prim, SurfaceKind kind, int object = -1) {
    scene.add(prim);
    surface_of.push_back(kind);
    object_of.push_back(object);
  }

  void buildStaticScene() {
    scene.lighting = world.lighting;
    const TableSpec& t = world.table;
    add(Primitive::rectangle(shifted(t.X_BaseTable, {0, 0, -t.floor_below}), 6.0, 6.0,
                             Material::tiles()),
        SurfaceKind::kRoom);
    Eigen::Isometry3d wall = Eigen::Isometry3d::Identity();
    wall.linear() = Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
    wall.translation() = t.X_BaseTable * Eigen::Vector3d(0.0, 2.0, 0.75);
    add(Primitive::rectangle(wall, 4.0, 3.0, Material::plain({0.70, 0.70, 0.66})),
        SurfaceKind::kRoom);
    add(Primitive::box(shifted(t.X_BaseTable, {0, 0, -t.thickness / 2}),
                       Eigen::Vector3d(t.size.x(), t.size.y(), t.thickness), t.material),
        SurfaceKind::kTable);
    if (world.keyboard.present) {
      KeyboardPrint print;
      print.sheet_size = world.keyboard.sheet_size;
      for (const KeyboardButtonSpec& b : world.keyboard.buttons) {
        print.buttons.push_back({b.label, b.center, {b.width, b.height}});
      }
      const int image = scene.addImage(makeKeyboardImage(print));
      // Half a millimetre above the table top, as paper lies on it.
      add(Primitive::rectangle(shifted(world.keyboard.X_BaseKeyboard, {0, 0, 0.0005}),
                               print.sheet_size.x(), print.sheet_size.y(),
                               Material::printed(image)),
          SurfaceKind::kKeyboard);
    }
    first_object_primitive = scene.primitives.size();
    for (std::size_t i = 0; i < objects->size(); ++i) {
      const Eigen::Isometry3d X = objects->pose(static_cast<int>(i));
      for (const ObjectPart& part : objects->parts(static_cast<int>(i))) {
        add(partPrimitive(part, X * part.X_ObjectPart), SurfaceKind::kObject, static_cast<int>(i));
      }
    }
    first_arm_primitive = scene.primitives.size();
  }

  void updateDynamicScene(double opening) {
    std::size_t k = first_object_primitive;
    for (std::size_t i = 0; i < objects->size(); ++i) {
      const Eigen::Isometry3d X = objects->pose(static_cast<int>(i));
      for (const ObjectPart& part : objects->parts(static_cast<int>(i))) {
        Primitive& prim = scene.primitives[k++];
        const Eigen::Isometry3d X_BasePart = X * part.X_ObjectPart;
        if (part.shape == PartShape::kSphere) {
          prim.X_BaseShape = Eigen::Isometry3d::Identity();
          prim.X_BaseShape.translation() = X_BasePart.translation();
        } else {
          prim.X_BaseShape = X_BasePart;
        }
      }
    }
    const std::size_t wanted = first_arm_primitive + geometry.links.size() + 2;
    if (scene.primitives.size() != wanted) {
      scene.primitives.resize(first_arm_primitive);
      surface_of.resize(first_arm_primitive);
      object_of.resize(first_arm_primitive);
      for (std::size_t i = 0; i < geometry.links.size() + 2; ++i) {
        add(Primitive::box(Eigen::Isometry3d::Identity(), {0.01, 0.01, 0.01}, params.arm_material),
            SurfaceKind::kArm);
      }
    }
    k = first_arm_primitive;
    for (const LinkCapsule& link : geometry.links) {
      Primitive& prim = scene.primitives[k++];
      prim.shape = Shape::kCapsule;
      prim.X_BaseShape = link.X_BaseLink;
      prim.dims = {link.radius, link.length, 0.0};
    }
    const double jaw_length = params.gripper.jaws.length;
    for (int side = -1; side <= 1; side += 2) {
      Primitive& prim = scene.primitives[k++];
      prim.shape = Shape::kBox;
      prim.X_BaseShape = shifted(geometry.X_BaseTool,
                                 {0.0, side * (opening / 2 + kJawThickness / 2), -jaw_length / 2});
      prim.dims = {kJawDepth, kJawThickness, jaw_length};
    }
  }

  LaserHit castLaser(Timestamp now) const {
    LaserHit out;
    const Eigen::Vector3d dir = user->laserDirection(now);
    const auto h = castRay(scene, user->head(), dir);
    if (!h) return out;
    out.surface = surface_of[h->primitive];
    out.point = h->point;
    out.normal = h->normal;
    out.object = object_of[h->primitive];
    return out;
  }

  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_base) const {
    const Eigen::Vector3d p = X_CameraBase * p_base;
    if (p.z() <= 1e-6) return std::nullopt;
    const CameraIntrinsics& k = camera_params.intrinsics;
    return Eigen::Vector2d(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
  }

  // Whether the camera sees `p_base` (in the image, nothing in front of it).
  bool cameraSees(const Eigen::Vector3d& p_base, Eigen::Vector2d& pixel) const {
    const auto px = project(p_base);
    if (!px) return false;
    const CameraIntrinsics& k = camera_params.intrinsics;
    if (px->x() < -0.5 || px->y() < -0.5 || px->x() > k.width - 0.5 || px->y() > k.height - 0.5) {
      return false;
    }
    pixel = *px;
    const Eigen::Vector3d eye = camera_params.X_BaseCamera.translation();
    const double d = (p_base - eye).norm();
    const auto h = castRay(scene, eye, p_base - eye, d + 1.0);
    return h && h->distance > d - 0.005;
  }

  SpotSample sample(Timestamp now, std::uint64_t sequence) {
    SpotSample s;
    s.stamp = now;
    s.sequence = sequence;
    s.surface = hit.surface;
    s.true_point = hit.point;
    if (!hit.spot()) return s;
    Eigen::Vector2d pixel;
    if (!cameraSees(hit.point, pixel)) return s;
    if (params.mode == SpotMode::kFast) {
      std::uniform_real_distribution<double> unit(0.0, 1.0);
      std::normal_distribution<double> noise(0.0, params.fast.position_noise);
      const bool dropped = unit(rng) < params.fast.dropout_probability;
      const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
      if (dropped) return s;
      s.point = hit.point + n;
      const auto px = project(s.point);
      if (!px) return s;
      s.pixel = *px;
    } else {
      s.point = hit.point;
      s.pixel = pixel;
    }
    s.visible = true;
    return s;
  }
};

SimWorldParams paramsFromWorld(const WorldDescription& world) {
  SimWorldParams p;
  p.user.tremor_amplitude = world.user.tremor_amplitude;
  p.fast.position_noise = world.spot.noise;
  p.fast.dropout_probability = world.spot.dropout;
  return p;
}

SimWorld::SimWorld(WorldDescription world, SimWorldParams params, ArmGeometryFn geometry) {
  if (!geometry) throw std::invalid_argument("SimWorld: the arm geometry function is empty");
  if (!(params.fast.position_noise >= 0.0)) {
    throw std::invalid_argument("SimWorld: fast.position_noise must be >= 0, got " +
                                std::to_string(params.fast.position_noise));
  }
  if (!(params.fast.dropout_probability >= 0.0 && params.fast.dropout_probability <= 1.0)) {
    throw std::invalid_argument("SimWorld: fast.dropout_probability must be in 0..1, got " +
                                std::to_string(params.fast.dropout_probability));
  }
  if (!(world.camera.frame_rate_hz > 0.0)) {
    throw std::invalid_argument("SimWorld: camera frame_rate_hz must be > 0, got " +
                                std::to_string(world.camera.frame_rate_hz));
  }
  if (params.arm.initial_position.empty()) {
    params.arm.initial_position = world.robot.initial_joints;
  }
  params.user.head = world.user.head;
  impl_ = std::make_unique<Impl>(std::move(world), std::move(params), std::move(geometry));
  Impl& m = *impl_;
  const WorldDescription& w = m.world;
  m.arm = std::make_unique<SimArm>(m.clock, m.params.arm);
  m.objects = std::make_unique<SimObjects>(w.objects, w.table);
  m.gripper = std::make_unique<SimGripper>(m.clock, m.params.gripper, *m.objects, [&m] {
    std::lock_guard lock(m.geometry_mutex);
    return m.geometry.X_BaseTool;
  });
  std::map<std::string, Eigen::Vector3d> buttons;
  for (const KeyboardButtonSpec& b : w.keyboard.buttons) buttons[b.name] = w.buttonCenter(b.name);
  m.user = std::make_unique<SimulatedUser>(m.params.user, std::move(buttons), w.user.initial_target,
                                           m.params.seed ^ 0x5eedu);
  m.camera_params.intrinsics = w.camera.intrinsics;
  m.camera_params.X_BaseCamera = w.camera.X_BaseCamera;
  m.X_CameraBase = w.camera.X_BaseCamera.inverse();
  m.period = fromSeconds(1.0 / w.camera.frame_rate_hz);
  m.next_frame = m.clock.now() + m.period;

  m.arm->positions(m.q);
  m.geometry_fn(m.q, m.geometry);
  m.buildStaticScene();
  m.updateDynamicScene(m.gripper->opening());
  m.hit = m.castLaser(m.clock.now());

  SimCameraParams cp;
  cp.camera = m.camera_params;
  cp.noise = m.params.camera_noise;
  cp.frame_rate_hz = w.camera.frame_rate_hz;
  cp.seed = m.params.seed ^ 0xca3e7au;
  m.camera = std::make_unique<SimCamera>(cp, m.scene);
}

SimWorld::~SimWorld() = default;

void SimWorld::step(Duration dt) {
  if (dt <= Duration{0}) return;
  Impl& m = *impl_;
  m.clock.advance(dt);
  const Timestamp now = m.clock.now();
  m.arm->step(now);
  m.arm->positions(m.q);
  m.geometry_fn(m.q, m.geometry_scratch);
  {
    std::lock_guard lock(m.geometry_mutex);
    std::swap(m.geometry, m.geometry_scratch);
  }
  m.gripper->step(now);
  m.objects->followTool(m.geometry.X_BaseTool);
  m.user->step(now);
  m.updateDynamicScene(m.gripper->opening());
  const LaserHit hit = m.castLaser(now);
  {
    std::lock_guard lock(m.result_mutex);
    m.hit = hit;
  }
  if (now < m.next_frame) return;
  while (m.next_frame <= now) {
    m.next_frame += m.period;
    ++m.frame;
  }
  const SpotSample s = m.sample(now, m.frame);
  {
    std::lock_guard lock(m.result_mutex);
    m.spot = s;
  }
  if (m.params.mode == SpotMode::kRendered) {
    std::optional<LaserSpot> spot;
    if (hit.spot()) {
      LaserSpot ls;
      ls.point = hit.point;
      ls.normal = hit.normal;
      ls.emitter = m.user->head();
      ls.power = m.params.laser_power;
      spot = ls;
    }
    m.camera->capture(m.scene, spot, now, m.frame);
  }
}

ManualClock& SimWorld::clock() { return impl_->clock; }
SimArm& SimWorld::arm() { return *impl_->arm; }
SimGripper& SimWorld::gripper() { return *impl_->gripper; }
SimulatedUser& SimWorld::user() { return *impl_->user; }
SimCamera& SimWorld::camera() { return *impl_->camera; }
SimObjects& SimWorld::objects() { return *impl_->objects; }
const WorldDescription& SimWorld::description() const { return impl_->world; }
const CameraParams& SimWorld::cameraParams() const { return impl_->camera_params; }

LaserHit SimWorld::laserHit() const {
  std::lock_guard lock(impl_->result_mutex);
  return impl_->hit;
}

SpotSample SimWorld::latestSpot() const {
  std::lock_guard lock(impl_->result_mutex);
  return impl_->spot;
}

ArmGeometry SimWorld::armGeometry() const {
  std::lock_guard lock(impl_->geometry_mutex);
  return impl_->geometry;
}

const Scene& SimWorld::scene() const { return impl_->scene; }

std::optional<Eigen::Vector2d> SimWorld::project(const Eigen::Vector3d& point_base) const {
  return impl_->project(point_base);
}

}  // namespace laserbt::drivers::sim::world
