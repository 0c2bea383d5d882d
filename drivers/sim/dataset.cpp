#include "drivers/sim/dataset.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "drivers/sim/random_detail.h"
#include "drivers/sim/reference_scene.h"

namespace laserbt::drivers::sim {
namespace {

const Eigen::Vector3d kPolePosition(0.4, -0.9, 0.9);
const Eigen::Vector3d kWorkspaceCenter(0.45, 0.0, 0.0);
const Eigen::Vector3d kUserHead(1.05, 0.0, 0.45);

using detail::uniform;
int uniformInt(std::mt19937_64& rng, int lo, int hi) {  // inclusive
  return lo + static_cast<int>(rng() % static_cast<std::uint64_t>(hi - lo + 1));
}
bool chance(std::mt19937_64& rng, double p) { return uniform(rng, 0.0, 1.0) < p; }

Eigen::Isometry3d at(const Eigen::Vector3d& p, double yaw = 0.0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = p;
  return X;
}

Material tableMaterial(Surface s, std::mt19937_64& rng) {
  switch (s) {
    case Surface::kWhite:
      return Material::white();
    case Surface::kBlack:
      return Material::black();
    case Surface::kGlossy: {
      // Lacquered: dark or light, sometimes reddish (a hard case for colour thresholds).
      const int pick = uniformInt(rng, 0, 2);
      const Eigen::Vector3d c = pick == 0   ? Eigen::Vector3d(0.05, 0.05, 0.06)
                                : pick == 1 ? Eigen::Vector3d(0.75, 0.75, 0.72)
                                            : Eigen::Vector3d(0.45, 0.12, 0.08);
      return Material::glossy(c);
    }
    case Surface::kWood:
      return Material::wood();
    case Surface::kCloth: {
      const Eigen::Vector3d warp(uniform(rng, 0.1, 0.7), uniform(rng, 0.1, 0.6),
                                 uniform(rng, 0.1, 0.7));
      return Material::cloth(warp, 0.6 * warp + Eigen::Vector3d(0.2, 0.2, 0.2));
    }
    case Surface::kTiles: {
      Material m = Material::tiles();
      m.pattern_scale = 0.1;
      return m;
    }
    case Surface::kChecker:
      return Material::checker();
  }
  return Material::wood();
}

Material objectMaterial(std::mt19937_64& rng) {
  static const std::array<Eigen::Vector3d, 6> colors = {
      Eigen::Vector3d(0.15, 0.30, 0.65), Eigen::Vector3d(0.15, 0.50, 0.20),
      Eigen::Vector3d(0.50, 0.50, 0.50), Eigen::Vector3d(0.80, 0.70, 0.20),
      Eigen::Vector3d(0.85, 0.85, 0.85), Eigen::Vector3d(0.05, 0.05, 0.05)};
  Material m = Material::plain(colors[static_cast<std::size_t>(uniformInt(rng, 0, 5))]);
  if (chance(rng, 0.25)) m = Material::wood();
  return m;
}

Material redMaterial(std::mt19937_64& rng) {
  Material m = Material::plain(
      {uniform(rng, 0.55, 0.9), uniform(rng, 0.01, 0.12), uniform(rng, 0.01, 0.10)});
  if (chance(rng, 0.4)) {
    m.specular = 0.6;
    m.shininess = 80.0;
  }
  return m;
}

/// A random object standing on the table in the workspace.
Primitive randomObject(std::mt19937_64& rng, const Material& m) {
  const Eigen::Vector3d base(uniform(rng, 0.18, 0.72), uniform(rng, -0.32, 0.32), 0.0);
  switch (uniformInt(rng, 0, 2)) {
    case 0: {
      const Eigen::Vector3d size(uniform(rng, 0.04, 0.12), uniform(rng, 0.04, 0.12),
                                 uniform(rng, 0.03, 0.15));
      return Primitive::box(
          at(base + Eigen::Vector3d(0, 0, 0.5 * size.z()), uniform(rng, 0.0, M_PI)), size, m);
    }
    case 1: {
      const double r = uniform(rng, 0.02, 0.05);
      const double h = uniform(rng, 0.05, 0.2);
      return Primitive::cylinder(at(base + Eigen::Vector3d(0, 0, 0.5 * h)), r, h, m);
    }
    default: {
      const double r = uniform(rng, 0.02, 0.05);
      return Primitive::sphere(base + Eigen::Vector3d(0, 0, r), r, m);
    }
  }
}

Eigen::Vector3d ledColor(std::mt19937_64& rng) {
  const double k = uniform(rng, 1.5, 4.0);
  switch (uniformInt(rng, 0, 5)) {
    case 0:
    case 1:
      return k * Eigen::Vector3d(1.0, 0.08, 0.04);  // red, a third of them
    case 2:
      return k * Eigen::Vector3d(0.1, 1.0, 0.2);
    case 3:
      return k * Eigen::Vector3d(0.15, 0.3, 1.0);
    case 4:
      return k * Eigen::Vector3d(1.0, 0.6, 0.1);
    default:
      return k * Eigen::Vector3d(1.0, 1.0, 1.0);
  }
}

struct Layout {
  Scene scene;
  std::vector<int> objects;  // indices of the standing objects (not LEDs, not the room)
  int keyboard = -1;
};

Layout buildScene(const SceneConditions& c, std::mt19937_64& rng) {
  ReferenceSceneOptions options;
  options.table = tableMaterial(c.surface, rng);
  options.objects = false;
  options.lighting.ambient = c.ambient * c.light_tint;
  options.lighting.key = c.key * c.light_tint;
  options.lighting.key_position =
      Eigen::Vector3d(uniform(rng, -0.2, 1.2), uniform(rng, -0.8, 0.8), uniform(rng, 1.2, 2.2));
  options.lighting.exposure = c.exposure;
  options.keyboard = false;
  Layout layout;
  layout.scene = makeReferenceScene(options);
  layout.scene.lighting.row_gain = c.row_gain;
  // The keyboard print is the same in every frame: render it once.
  static const TextureImage keyboard_image = makeKeyboardImage(options.keyboard_print);
  const int image = layout.scene.addImage(keyboard_image);
  layout.keyboard = layout.scene.add(
      Primitive::rectangle(options.X_BaseKeyboard, options.keyboard_print.sheet_size.x(),
                           options.keyboard_print.sheet_size.y(), Material::printed(image)));
  const int neutral = uniformInt(rng, 1, 3);
  for (int i = 0; i < neutral; ++i) {
    layout.objects.push_back(layout.scene.add(randomObject(rng, objectMaterial(rng))));
  }
  for (int i = 0; i < c.red_objects; ++i) {
    layout.objects.push_back(layout.scene.add(randomObject(rng, redMaterial(rng))));
  }
  for (int i = 0; i < c.glossy_objects; ++i) {
    const Eigen::Vector3d color(uniform(rng, 0.05, 0.8), uniform(rng, 0.05, 0.8),
                                uniform(rng, 0.05, 0.8));
    Primitive p = randomObject(rng, Material::glossy(color));
    layout.objects.push_back(layout.scene.add(p));
  }
  for (int i = 0; i < c.leds; ++i) {
    // On top of an object when there is one, else on the table (a device's status light).
    Eigen::Vector3d where(uniform(rng, 0.05, 0.78), uniform(rng, -0.55, 0.55), 0.004);
    if (!layout.objects.empty() && chance(rng, 0.6)) {
      const Primitive& o =
          layout.scene.primitives[static_cast<std::size_t>(layout.objects[static_cast<std::size_t>(
              uniformInt(rng, 0, static_cast<int>(layout.objects.size()) - 1))])];
      const double top = o.shape == Shape::kBox        ? 0.5 * o.dims.z()
                         : o.shape == Shape::kCylinder ? 0.5 * o.dims.y()
                                                       : o.dims.x();
      where = o.X_BaseShape.translation() + Eigen::Vector3d(0, 0, top + 0.002);
    }
    layout.scene.add(
        Primitive::sphere(where, uniform(rng, 0.002, 0.005), Material::led(ledColor(rng))));
  }
  return layout;
}

std::optional<LaserSpot> aimAt(const Scene& scene, const Eigen::Vector3d& emitter,
                               const Eigen::Vector3d& target) {
  const auto hit = castRay(scene, emitter, target - emitter, 5.0);
  if (!hit) return std::nullopt;
  LaserSpot spot;
  spot.emitter = emitter;
  spot.point = hit->point;
  spot.normal = hit->normal;
  return spot;
}

Eigen::Vector3d topCenter(const Primitive& o) {
  const double top = o.shape == Shape::kBox        ? 0.5 * o.dims.z()
                     : o.shape == Shape::kCylinder ? 0.5 * o.dims.y()
                                                   : o.dims.x();
  return o.X_BaseShape.translation() + Eigen::Vector3d(0, 0, top);
}

/// True when at least one of 12 rays on a ring of `ring_px` around the spot's pixel meets a
/// surface clearly in front of the spot: part of its halo is hidden.
bool partlyHidden(const Scene& scene, const CameraRenderer& renderer, const Eigen::Vector3d& p) {
  const auto px = renderer.project(p);
  if (!px) return false;
  const CameraParams& cam = renderer.params();
  const Eigen::Vector3d eye = cam.X_BaseCamera.translation();
  const double dist = (p - eye).norm();
  int hidden = 0;
  for (int i = 0; i < 12; ++i) {
    const double a = 2.0 * M_PI * i / 12.0;
    const double u = px->x() + 5.0 * std::cos(a);
    const double v = px->y() + 5.0 * std::sin(a);
    const Eigen::Vector3d d_C((u - cam.intrinsics.cx) / cam.intrinsics.fx,
                              (v - cam.intrinsics.cy) / cam.intrinsics.fy, 1.0);
    const auto hit = castRay(scene, eye, cam.X_BaseCamera.linear() * d_C, 10.0);
    if (hit && hit->distance < dist - 0.02) ++hidden;
  }
  return hidden >= 1 && hidden <= 8;
}

std::optional<LaserSpot> placeSpot(const SceneConditions& c, const Layout& layout,
                                   const CameraRenderer& renderer, const Eigen::Vector3d& emitter,
                                   std::mt19937_64& rng) {
  const Scene& scene = layout.scene;
  const auto randomObjectIndex = [&]() {
    return layout.objects[static_cast<std::size_t>(
        uniformInt(rng, 0, static_cast<int>(layout.objects.size()) - 1))];
  };
  switch (c.placement) {
    case SpotPlacement::kOff:
      return std::nullopt;
    case SpotPlacement::kTable:
      return aimAt(scene, emitter,
                   Eigen::Vector3d(uniform(rng, 0.15, 0.75), uniform(rng, -0.35, 0.35), 0.0));
    case SpotPlacement::kKeyboard: {
      const Primitive& k = scene.primitives[static_cast<std::size_t>(layout.keyboard)];
      const Eigen::Vector3d local(uniform(rng, -0.45, 0.45) * k.dims.x(),
                                  uniform(rng, -0.45, 0.45) * k.dims.y(), 0.0);
      return aimAt(scene, emitter, k.X_BaseShape * local);
    }
    case SpotPlacement::kObject: {
      if (layout.objects.empty()) return std::nullopt;
      const Primitive& o = scene.primitives[static_cast<std::size_t>(randomObjectIndex())];
      const Eigen::Vector3d center = o.X_BaseShape.translation();
      const Eigen::Vector3d top = topCenter(o);
      const double f = uniform(rng, 0.0, 1.0);
      const Eigen::Vector3d target =
          center + f * (top - center) +
          Eigen::Vector3d(uniform(rng, -0.01, 0.01), uniform(rng, -0.01, 0.01), 0.0);
      return aimAt(scene, emitter, target);
    }
    case SpotPlacement::kEdge: {
      // The beam centre just inside an edge of an object's top: part of the beam goes past.
      for (int attempt = 0; attempt < 20; ++attempt) {
        if (layout.objects.empty()) return std::nullopt;
        const Primitive& o = scene.primitives[static_cast<std::size_t>(randomObjectIndex())];
        if (o.shape == Shape::kSphere) continue;
        Eigen::Vector3d local;
        if (o.shape == Shape::kBox) {
          const int side = uniformInt(rng, 0, 3);
          const double along = uniform(rng, -0.4, 0.4);
          const double inset = uniform(rng, 0.0, 0.003);
          const Eigen::Vector3d h = 0.5 * o.dims;
          local = side == 0   ? Eigen::Vector3d(h.x() - inset, along * o.dims.y(), h.z())
                  : side == 1 ? Eigen::Vector3d(-h.x() + inset, along * o.dims.y(), h.z())
                  : side == 2 ? Eigen::Vector3d(along * o.dims.x(), h.y() - inset, h.z())
                              : Eigen::Vector3d(along * o.dims.x(), -h.y() + inset, h.z());
        } else {
          const double a = uniform(rng, 0.0, 2.0 * M_PI);
          const double r = o.dims.x() - uniform(rng, 0.0, 0.003);
          local = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.5 * o.dims.y());
        }
        const Eigen::Vector3d target = o.X_BaseShape * local;
        // The emitter must see the top face near the edge.
        auto spot = aimAt(scene, emitter, target);
        if (spot && (spot->point - target).norm() < 0.004) return spot;
      }
      return aimAt(scene, emitter,
                   Eigen::Vector3d(uniform(rng, 0.15, 0.75), uniform(rng, -0.35, 0.35), 0.0));
    }
    case SpotPlacement::kOccluded: {
      // On the table close to an object, where the object hides part of the halo from the
      // camera but not the centre.
      for (int attempt = 0; attempt < 40; ++attempt) {
        if (layout.objects.empty()) break;
        const Primitive& o = scene.primitives[static_cast<std::size_t>(randomObjectIndex())];
        const Eigen::Vector3d c0 = o.X_BaseShape.translation();
        const double reach = 0.5 * o.dims.head<2>().norm() + uniform(rng, 0.0, 0.08);
        const double a = uniform(rng, 0.0, 2.0 * M_PI);
        const Eigen::Vector3d target(c0.x() + reach * std::cos(a), c0.y() + reach * std::sin(a),
                                     0.0);
        auto spot = aimAt(scene, emitter, target);
        if (!spot) continue;
        if (partlyHidden(scene, renderer, spot->point)) return spot;
      }
      return aimAt(scene, emitter,
                   Eigen::Vector3d(uniform(rng, 0.15, 0.75), uniform(rng, -0.35, 0.35), 0.0));
    }
  }
  return std::nullopt;
}

void setBeam(LaserSpot& spot, double power) {
  spot.power = power;
  // A pointer's beam: ~1 mm radius at the exit, ~1.5 mrad divergence.
  spot.beam_radius = 0.001 + 0.0015 * (spot.point - spot.emitter).norm();
}

Eigen::Isometry3d jitteredPose(const SceneConditions& c, std::mt19937_64& rng) {
  const auto jitter = [&](double s) {
    return Eigen::Vector3d(uniform(rng, -s, s), uniform(rng, -s, s), uniform(rng, -s, s));
  };
  return lookAt(kPolePosition + jitter(c.camera_position_jitter),
                kWorkspaceCenter + jitter(c.camera_target_jitter));
}

/// The user's head for this attempt, and the spot the placement asks for (power and beam set).
std::pair<Eigen::Vector3d, std::optional<LaserSpot>> placeBeam(const SceneConditions& c,
                                                               const Layout& layout,
                                                               const CameraRenderer& renderer,
                                                               std::mt19937_64& rng) {
  const Eigen::Vector3d emitter =
      kUserHead + Eigen::Vector3d(uniform(rng, -0.05, 0.05), uniform(rng, -0.15, 0.15),
                                  uniform(rng, -0.05, 0.08));
  std::optional<LaserSpot> spot = placeSpot(c, layout, renderer, emitter, rng);
  if (spot) setBeam(*spot, c.spot_power);
  return {emitter, spot};
}

constexpr int kSpotAttempts = 6;

// The camera gain that puts white paper (albedo 0.85) facing the key light at `target` of the
// white level: the rule of the hard sets' auto exposure (target 1) and of applyExposureTarget.
double whitePaperGain(const SceneConditions& c, double target) {
  return target / (0.85 * (c.ambient + c.key));
}

}  // namespace

DatasetKind parseDatasetKind(const std::string& name) {
  if (name == "easy") return DatasetKind::kEasy;
  if (name == "hard") return DatasetKind::kHard;
  if (name == "no_spot_mix") return DatasetKind::kNoSpotMix;
  throw std::invalid_argument("unknown dataset set '" + name +
                              "' (known: easy, hard, no_spot_mix)");
}

const char* toString(DatasetKind kind) {
  switch (kind) {
    case DatasetKind::kEasy:
      return "easy";
    case DatasetKind::kHard:
      return "hard";
    case DatasetKind::kNoSpotMix:
      return "no_spot_mix";
  }
  return "?";
}

const char* toString(Surface surface) {
  switch (surface) {
    case Surface::kWhite:
      return "white";
    case Surface::kBlack:
      return "black";
    case Surface::kGlossy:
      return "glossy";
    case Surface::kWood:
      return "wood";
    case Surface::kCloth:
      return "cloth";
    case Surface::kTiles:
      return "tiles";
    case Surface::kChecker:
      return "checker";
  }
  return "?";
}

const char* toString(SpotPlacement placement) {
  switch (placement) {
    case SpotPlacement::kTable:
      return "table";
    case SpotPlacement::kObject:
      return "object";
    case SpotPlacement::kEdge:
      return "edge";
    case SpotPlacement::kOccluded:
      return "occluded";
    case SpotPlacement::kKeyboard:
      return "keyboard";
    case SpotPlacement::kOff:
      return "off";
  }
  return "?";
}

SceneConditions sampleConditions(DatasetKind kind, double no_spot_fraction, std::mt19937_64& rng) {
  SceneConditions c;
  if (kind == DatasetKind::kEasy) {
    static const std::array<Surface, 3> easy = {Surface::kWhite, Surface::kWood, Surface::kTiles};
    c.surface = easy[static_cast<std::size_t>(uniformInt(rng, 0, 2))];
    c.ambient = uniform(rng, 0.25, 0.35);
    c.key = uniform(rng, 0.6, 0.8);
    const double r = uniform(rng, 0.0, 1.0);
    c.placement = r < 0.8   ? SpotPlacement::kTable
                  : r < 0.9 ? SpotPlacement::kObject
                            : SpotPlacement::kKeyboard;
    c.spot_power = uniform(rng, 0.8, 1.2);
    c.camera_position_jitter = 0.03;
    c.camera_target_jitter = 0.03;
    return c;
  }
  const double fraction = kind == DatasetKind::kNoSpotMix ? 0.5 : no_spot_fraction;
  c.surface = static_cast<Surface>(uniformInt(rng, 0, 6));
  const int light = uniformInt(rng, 0, 2);
  if (light == 0) {  // dim room, camera gain up
    c.ambient = uniform(rng, 0.05, 0.12);
    c.key = uniform(rng, 0.15, 0.3);
    c.exposure = uniform(rng, 1.5, 2.5);
  } else if (light == 1) {
    c.ambient = uniform(rng, 0.2, 0.35);
    c.key = uniform(rng, 0.5, 0.8);
  } else {  // bright: sun through a window
    c.ambient = uniform(rng, 0.5, 0.7);
    c.key = uniform(rng, 0.8, 1.0);
  }
  if (light != 0) {
    // Auto exposure: white paper facing the key light stays just below the white level.
    c.exposure = std::min(1.0, whitePaperGain(c, 1.0));
  }
  const double tint = uniform(rng, -0.15, 0.15);  // warm (>0) or cool (<0) light
  c.light_tint = Eigen::Vector3d(1.0 + tint, 1.0, 1.0 - tint);
  c.red_objects = chance(rng, 0.6) ? uniformInt(rng, 1, 3) : 0;
  c.glossy_objects = chance(rng, 0.5) ? uniformInt(rng, 1, 2) : 0;
  c.leds = chance(rng, 0.5) ? uniformInt(rng, 1, 4) : 0;
  if (chance(rng, fraction)) {
    c.placement = SpotPlacement::kOff;
    // Frames without a spot always carry a distractor, so false positives can be measured.
    if (c.red_objects + c.glossy_objects + c.leds == 0) {
      switch (uniformInt(rng, 0, 2)) {
        case 0:
          c.red_objects = 1;
          break;
        case 1:
          c.glossy_objects = 1;
          break;
        default:
          c.leds = 2;
          break;
      }
    }
  } else {
    const double r = uniform(rng, 0.0, 1.0);
    c.placement = r < 0.35   ? SpotPlacement::kTable
                  : r < 0.55 ? SpotPlacement::kObject
                  : r < 0.70 ? SpotPlacement::kEdge
                  : r < 0.85 ? SpotPlacement::kOccluded
                             : SpotPlacement::kKeyboard;
  }
  c.spot_power = uniform(rng, 0.4, 1.5);
  c.blur_length = chance(rng, 0.3) ? uniform(rng, 0.005, 0.05) : 0.0;
  c.camera_position_jitter = 0.08;
  c.camera_target_jitter = 0.08;
  return c;
}

void applyExposureTarget(SceneConditions& c, double target) {
  c.exposure = std::min(c.exposure, whitePaperGain(c, target));
}

RenderedFrame renderConditions(const SceneConditions& c, CameraRenderer& renderer,
                               std::mt19937_64& rng) {
  renderer.setPose(jitteredPose(c, rng));
  Layout layout = buildScene(c, rng);
  RenderedFrame frame;
  for (int attempt = 0; attempt < kSpotAttempts; ++attempt) {
    std::optional<LaserSpot> spot = placeBeam(c, layout, renderer, rng).second;
    if (spot && c.blur_length > 0.0) {
      // Streak along a random direction in the surface plane.
      const Eigen::Vector3d n = spot->normal;
      const Eigen::Vector3d t1 = n.unitOrthogonal();
      const Eigen::Vector3d t2 = n.cross(t1);
      const double a = uniform(rng, 0.0, 2.0 * M_PI);
      spot->blur = c.blur_length * (std::cos(a) * t1 + std::sin(a) * t2);
    }
    renderer.render(layout.scene, spot, rng, frame);
    const bool wanted = c.placement != SpotPlacement::kOff;
    if (!wanted || frame.spot.visible) break;
  }
  return frame;
}

ConditionsScene sceneForConditions(const SceneConditions& c, CameraRenderer& renderer,
                                   std::mt19937_64& rng) {
  ConditionsScene out;
  out.X_BaseCamera = jitteredPose(c, rng);
  renderer.setPose(out.X_BaseCamera);
  Layout layout = buildScene(c, rng);
  RenderedFrame frame;
  for (int attempt = 0; attempt < kSpotAttempts && c.placement != SpotPlacement::kOff; ++attempt) {
    auto [emitter, spot] = placeBeam(c, layout, renderer, rng);
    out.emitter = emitter;
    if (!spot) continue;
    renderer.render(layout.scene, spot, rng, frame);
    if (frame.spot.visible) {
      out.spot = spot;
      break;
    }
  }
  out.scene = std::move(layout.scene);
  return out;
}

std::optional<LaserSpot> beamSpot(const Scene& scene, const Eigen::Vector3d& emitter,
                                  const Eigen::Vector3d& direction, double power) {
  std::optional<LaserSpot> spot = aimAt(scene, emitter, emitter + direction);
  if (spot) setBeam(*spot, power);
  return spot;
}

LabelledFolderWriter::LabelledFolderWriter(const std::filesystem::path& dir, bool write_depth,
                                           double min_spot_contrast)
    : dir_(dir), write_depth_(write_depth), min_spot_contrast_(min_spot_contrast) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!ec && write_depth) std::filesystem::create_directories(dir / "depth", ec);
  if (ec) {
    result_.error = "cannot create " + dir.string() + ": " + ec.message();
    return;
  }
  labels_.open(dir / "labels.csv");
  conditions_.open(dir / "conditions.csv");
  if (!labels_ || !conditions_) {
    result_.error = "cannot write " + (dir / (labels_ ? "conditions.csv" : "labels.csv")).string();
    return;
  }
  labels_ << "image,x,y,visible\n";
  conditions_ << "image,surface,ambient,key,exposure,red_objects,glossy_objects,leds,placement,"
                 "spot_power,blur_length,spot_contrast\n";
}

std::string LabelledFolderWriter::nextName() const {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", result_.frames + 1);
  return name;
}

bool LabelledFolderWriter::write(const RenderedFrame& frame, const SceneConditions& c) {
  if (!ok()) return false;
  const std::string name = nextName();
  const ColorImage& color = frame.frame.color;
  const cv::Mat bgr(color.height, color.width, CV_8UC3,
                    const_cast<std::uint8_t*>(color.bgr.data()));
  try {
    if (!cv::imwrite((dir_ / name).string(), bgr)) {
      result_.error = "cannot write " + (dir_ / name).string();
      return false;
    }
    if (write_depth_) {
      const DepthImage& depth = frame.frame.depth;
      const cv::Mat mm(depth.height, depth.width, CV_16UC1,
                       const_cast<std::uint16_t*>(depth.mm.data()));
      if (!cv::imwrite((dir_ / "depth" / name).string(), mm)) {
        result_.error = "cannot write " + (dir_ / "depth" / name).string();
        return false;
      }
    }
  } catch (const cv::Exception& e) {
    result_.error = "cannot write " + (dir_ / name).string() + ": " + e.what();
    return false;
  }
  const bool recorded = frame.spot.visible && frame.spot.contrast >= min_spot_contrast_;
  if (frame.spot.visible && !recorded) ++result_.unrecorded;
  if (recorded) {
    char xy[64];
    std::snprintf(xy, sizeof(xy), "%.2f,%.2f", frame.spot.x, frame.spot.y);
    labels_ << name << ',' << xy << ",1\n";
    ++result_.with_spot;
  } else {
    labels_ << name << ",,,0\n";
  }
  conditions_ << name << ',' << toString(c.surface) << ',' << c.ambient << ',' << c.key << ','
              << c.exposure << ',' << c.red_objects << ',' << c.glossy_objects << ',' << c.leds
              << ',' << toString(c.placement) << ',' << c.spot_power << ',' << c.blur_length << ','
              << frame.spot.contrast << '\n';
  ++result_.frames;
  return true;
}

const DatasetResult& LabelledFolderWriter::finish() {
  if (!ok()) return result_;
  labels_.flush();
  conditions_.flush();
  if (!labels_ || !conditions_) {
    result_.error = "error while writing " + (dir_ / "labels.csv").string();
    return result_;
  }
  result_.ok = true;
  return result_;
}

void flickerRowGains(const LampFlicker& lamps, double t, double exposure_s, int rows,
                     std::vector<double>& out) {
  out.clear();
  if (lamps.mains_hz <= 0.0) return;
  const double f = 2.0 * lamps.mains_hz;
  const double x = M_PI * f * exposure_s;
  const double smear = x > 1e-9 ? std::sin(x) / x : 1.0;
  out.resize(static_cast<std::size_t>(rows));
  for (int y = 0; y < rows; ++y) {
    const double start = t + lamps.phase_s + y * lamps.readout_s / rows;
    out[static_cast<std::size_t>(y)] =
        1.0 + lamps.depth * smear * std::cos(2.0 * M_PI * f * (start + 0.5 * exposure_s));
  }
}

LampFlicker drawLampFlicker(double share, std::mt19937_64& rng) {
  const bool flickers = uniform(rng, 0.0, 1.0) < share;
  const double mains = uniform(rng, 0.0, 1.0) < 0.5 ? 50.0 : 60.0;
  const double depth = uniform(rng, 0.2, 1.0);
  const double readout = uniform(rng, 0.02, 0.033);
  const double phase = uniform(rng, 0.0, 1.0 / (2.0 * mains));
  if (!flickers) return {};
  return {mains, depth, readout, phase};
}

namespace {

/// A frame's room light beyond its SceneConditions (DatasetOptions::flicker, light_changes;
/// one row of lights.csv). Every frame takes the same draws whatever the shares are.
struct FrameLight {
  LampFlicker lamps;
  double exposure_factor = 1.0;

  static FrameLight draw(double flicker, double light_changes, std::mt19937_64& rng) {
    FrameLight l;
    l.lamps = drawLampFlicker(flicker, rng);
    const bool off = uniform(rng, 0.0, 1.0) < light_changes;
    const double factor = std::exp(uniform(rng, -std::log(2.5), std::log(2.5)));
    if (off) l.exposure_factor = factor;
    return l;
  }

  /// Applies the light to `c` (its exposure, its row gains) for an image of `rows` rows.
  void apply(SceneConditions& c, int rows) const {
    if (exposure_factor != 1.0) c.exposure = std::clamp(c.exposure * exposure_factor, 0.3, 3.0);
    flickerRowGains(lamps, 0.0, kFlickerExposureS * std::max(1.0, c.exposure), rows, c.row_gain);
  }

  /// Exposure time at camera gain 1 [s], as the dwell clips' (world::ClipSetOptions).
  static constexpr double kFlickerExposureS = 0.01;
};

}  // namespace

DatasetResult writeDataset(const DatasetOptions& options, const std::filesystem::path& dir) {
  if (options.frames < 0) {
    throw std::invalid_argument("writeDataset: frames must be >= 0, got " +
                                std::to_string(options.frames));
  }
  if (!(options.min_spot_contrast >= 0.0)) {
    throw std::invalid_argument("writeDataset: min_spot_contrast must be >= 0, got " +
                                std::to_string(options.min_spot_contrast));
  }
  if (!(options.hard_no_spot_fraction >= 0.0 && options.hard_no_spot_fraction <= 1.0)) {
    throw std::invalid_argument("writeDataset: hard_no_spot_fraction must be in [0, 1], got " +
                                std::to_string(options.hard_no_spot_fraction));
  }
  if (!(options.exposure_target >= 0.2 && options.exposure_target <= 1.0)) {
    throw std::invalid_argument("writeDataset: exposure_target must be in [0.2, 1], got " +
                                std::to_string(options.exposure_target));
  }
  const bool hard = options.kind != DatasetKind::kEasy;
  const auto share = [](double v) { return v >= 0.0 && v <= 1.0; };
  if (!share(options.flicker) || !share(options.light_changes) ||
      (!hard && (options.flicker > 0.0 || options.light_changes > 0.0))) {
    std::ostringstream msg;
    msg << "writeDataset: flicker and light_changes must be in [0, 1] and 0 for the easy set, got "
        << options.flicker << " and " << options.light_changes;
    throw std::invalid_argument(msg.str());
  }
  LabelledFolderWriter writer(dir, options.write_depth, options.min_spot_contrast);
  if (!writer.ok()) return writer.result();
  std::ofstream lights;
  if (hard) {
    lights.open(dir / "lights.csv");
    if (!lights) {
      DatasetResult failed = writer.result();
      failed.error = "cannot write " + (dir / "lights.csv").string();
      return failed;
    }
    lights << "image,mains_hz,flicker_depth,readout_s,flicker_phase_s,exposure_factor\n";
  }
  CameraParams camera;
  camera.intrinsics = options.intrinsics;
  CameraRenderer renderer(camera, options.noise);
  renderer.setMeasureSpotContrast(true);  // the labels need it
  for (int i = 0; i < options.frames; ++i) {
    // Each frame has its own generator, so frame i is the same whatever the set size.
    std::seed_seq seq{static_cast<std::uint32_t>(options.seed),
                      static_cast<std::uint32_t>(options.seed >> 32), static_cast<std::uint32_t>(i),
                      static_cast<std::uint32_t>(options.kind)};
    std::mt19937_64 rng(seq);
    SceneConditions c = sampleConditions(options.kind, options.hard_no_spot_fraction, rng);
    if (options.exposure_target != 1.0) applyExposureTarget(c, options.exposure_target);
    if (hard) {
      // A stream of its own, so the scenes are the same whatever the shares are.
      std::seed_seq light_seq{static_cast<std::uint32_t>(options.seed),
                              static_cast<std::uint32_t>(options.seed >> 32),
                              static_cast<std::uint32_t>(i),
                              static_cast<std::uint32_t>(options.kind), 0x4c495445u /* "LITE" */};
      std::mt19937_64 light_rng(light_seq);
      const FrameLight light = FrameLight::draw(options.flicker, options.light_changes, light_rng);
      light.apply(c, options.intrinsics.height);
      lights << writer.nextName() << ',' << light.lamps.mains_hz << ',' << light.lamps.depth
             << ',' << light.lamps.readout_s << ',' << light.lamps.phase_s << ','
             << light.exposure_factor << '\n';
    }
    if (!writer.write(renderConditions(c, renderer, rng), c)) return writer.result();
  }
  if (hard) {
    lights.flush();
    if (!lights) {
      DatasetResult failed = writer.result();
      failed.error = "error while writing " + (dir / "lights.csv").string();
      return failed;
    }
  }
  return writer.finish();
}

}  // namespace laserbt::drivers::sim
