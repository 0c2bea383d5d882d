#include "drivers/sim/world/dwell_clips.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/clock.h"
#include "drivers/sim/random_detail.h"
#include "drivers/sim/world/simulated_user.h"

namespace laserbt::drivers::sim::world {
namespace {

void check(bool ok, const std::string& what, double value) {
  if (ok) return;
  std::ostringstream m;
  m << "writeClipSet: " << what << ", got " << value;
  throw std::invalid_argument(m.str());
}

using detail::uniform;

/// The spot of the user's beam at `t`, drawn as the streak it makes while the shutter is open.
std::optional<LaserSpot> spotAt(const Scene& scene, const SimulatedUser& user, double power,
                                double t, double exposure_s) {
  std::optional<LaserSpot> spot =
      beamSpot(scene, user.head(), user.laserDirection(fromSeconds(t)), power);
  if (!spot) return spot;
  const auto before =
      beamSpot(scene, user.head(), user.laserDirection(fromSeconds(t - 0.5 * exposure_s)), power);
  const auto after =
      beamSpot(scene, user.head(), user.laserDirection(fromSeconds(t + 0.5 * exposure_s)), power);
  // A streak across two surfaces is left sharp: the renderer draws a streak on one plane.
  if (before && after && before->normal.dot(spot->normal) > 0.999 &&
      after->normal.dot(spot->normal) > 0.999) {
    spot->blur = after->point - before->point;
  }
  return spot;
}

/// Clip k's random stream `tag` of a set made with `seed`: the scene and user ("CLIP"), and
/// streams of their own for what options add to it, so that those leave the rest alone.
std::mt19937_64 clipStream(std::uint64_t seed, int k, std::uint32_t tag) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(k), tag};
  return std::mt19937_64(seq);
}

/// How one LED's light goes over a clip (leds.csv in the header).
struct LedLight {
  enum class Kind { kSteady, kBlink, kPulse };
  std::size_t primitive = 0;
  Eigen::Vector3d emission{0.0, 0.0, 0.0};  ///< when fully lit
  Kind kind = Kind::kSteady;
  double period_s = 0.0;
  double on_share = 0.0;  ///< kBlink
  double floor = 0.0;     ///< kPulse
  double phase = 0.0;

  double level(double t) const {
    if (kind == Kind::kSteady) return 1.0;
    const double cycle = t / period_s + phase;
    const double f = cycle - std::floor(cycle);
    if (kind == Kind::kBlink) return f < on_share ? 1.0 : 0.0;
    return floor + (1.0 - floor) * 0.5 * (1.0 - std::cos(2.0 * M_PI * f));
  }
  const char* kindName() const {
    return kind == Kind::kSteady ? "steady" : kind == Kind::kBlink ? "blink" : "pulse";
  }
};

/// The scene's LEDs (its self-luminous primitives) and how each one's light goes: a share
/// `changing` of them blink or pulse. Every LED takes the same number of draws whatever
/// `changing` is, so two shares give the same patterns to the LEDs that change in both.
std::vector<LedLight> ledLights(const Scene& scene, double changing, std::mt19937_64& rng) {
  std::vector<LedLight> out;
  for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
    const Material& m = scene.primitives[i].material;
    if (!(m.emission.maxCoeff() > 0.0)) continue;
    LedLight led;
    led.primitive = i;
    led.emission = m.emission;
    const bool changes = uniform(rng, 0.0, 1.0) < changing;
    const bool blinks = uniform(rng, 0.0, 1.0) < 0.5;
    const double blink_period = uniform(rng, 0.4, 3.0);
    const double on_share = uniform(rng, 0.2, 0.8);
    const double pulse_period = uniform(rng, 1.5, 5.0);
    const double floor = uniform(rng, 0.0, 0.3);
    const double phase = uniform(rng, 0.0, 1.0);
    if (changes) {
      led.kind = blinks ? LedLight::Kind::kBlink : LedLight::Kind::kPulse;
      led.period_s = blinks ? blink_period : pulse_period;
      led.on_share = blinks ? on_share : 0.0;
      led.floor = blinks ? 0.0 : floor;
      led.phase = phase;
    }
    out.push_back(led);
  }
  return out;
}

/// An object that moves across the table (moving.csv in the header).
struct Mover {
  std::size_t primitive = 0;
  const char* kind = "";
  Eigen::Vector3d start{0.0, 0.0, 0.0};
  Eigen::Vector2d velocity{0.0, 0.0};
  double stop_s = 0.0;

  Eigen::Vector3d at(double t) const {
    const double s = std::min(t, stop_s);
    return start + Eigen::Vector3d(velocity.x() * s, velocity.y() * s, 0.0);
  }
};

/// Adds `count` moving objects to `scene`; every one takes the same draws.
std::vector<Mover> addMovers(Scene& scene, int count, std::mt19937_64& rng) {
  std::vector<Mover> out;
  for (int i = 0; i < count; ++i) {
    const int kind = static_cast<int>(uniform(rng, 0.0, 4.0));
    const double size = uniform(rng, 0.0, 1.0);
    const double x = uniform(rng, 0.1, 0.7);
    const double y = uniform(rng, -0.45, 0.45);
    const double heading = uniform(rng, 0.0, 2.0 * M_PI);
    const double speed = uniform(rng, 0.05, 0.3);
    const double hue = uniform(rng, 0.0, 1.0);
    Mover m;
    m.velocity = speed * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    m.stop_s = uniform(rng, 0.5, 4.5);
    Primitive p;
    switch (kind) {
      case 0: {
        const double r = 0.02 + 0.02 * size;
        Material red = Material::glossy({0.75, 0.04 + 0.06 * hue, 0.03});
        p = Primitive::sphere({x, y, r}, r, red);
        m.kind = "red_ball";
        break;
      }
      case 1: {
        const double side = 0.04 + 0.04 * size;
        Material red = Material::plain({0.6 + 0.3 * hue, 0.05, 0.04});
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, 0.5 * side);
        X.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        p = Primitive::box(X, {side, side, side}, red);
        m.kind = "red_box";
        break;
      }
      case 2: {
        const double r = 0.03 + 0.01 * size;
        const double h = 0.1 + 0.05 * size;
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, 0.5 * h);
        p = Primitive::cylinder(X, r, h, Material::glossy({0.2 + 0.6 * hue, 0.3, 0.8 - 0.6 * hue}));
        m.kind = "glossy_can";
        break;
      }
      default: {
        // A forearm and hand lying along the direction it moves, a little above the table.
        const double r = 0.03 + 0.015 * size;
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, r + 0.01);
        X.linear() = (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitY()))
                         .toRotationMatrix();
        p = Primitive::capsule(X, r, 0.12 + 0.08 * size, Material::plain({0.72, 0.5, 0.4}));
        m.kind = "hand";
        break;
      }
    }
    m.start = p.X_BaseShape.translation();
    m.primitive = scene.primitives.size();
    scene.add(p);
    out.push_back(m);
  }
  return out;
}

/// How a clip's room light goes (lights.csv in the header).
struct RoomLight {
  LampFlicker lamps;      ///< mains_hz 0: the lamps do not flicker
  double change_s = 0.0;  ///< 0: the light does not change
  double key_factor = 1.0;
  double ambient_factor = 1.0;
  int ae_delay_frames = 0;
  int ae_step_frames = 0;
  double ae_rate = 0.0;

  /// Draws the clip's light; every clip takes the same draws whatever the shares are.
  static RoomLight draw(double flicker, double changes, std::mt19937_64& rng) {
    RoomLight r;
    r.lamps = drawLampFlicker(flicker, rng);
    const bool changes_now = uniform(rng, 0.0, 1.0) < changes;
    const double at = uniform(rng, 0.5, 4.0);
    const double factor = uniform(rng, 1.5, 2.5);
    const bool brighter = uniform(rng, 0.0, 1.0) < 0.5;
    const bool key_only = uniform(rng, 0.0, 1.0) < 0.5;
    const int delay = static_cast<int>(uniform(rng, 1.0, 4.0));
    const int step = static_cast<int>(uniform(rng, 2.0, 5.0));
    const double rate = uniform(rng, 0.3, 0.6);
    if (changes_now) {
      r.change_s = at;
      r.key_factor = brighter ? factor : 1.0 / factor;
      r.ambient_factor = key_only ? 1.0 : r.key_factor;
      r.ae_delay_frames = delay;
      r.ae_step_frames = step;
      r.ae_rate = rate;
    }
    return r;
  }
};

}  // namespace

ClipSetResult writeClipSet(const ClipSetOptions& o, const std::filesystem::path& dir) {
  check(o.clips >= 0, "clips must be >= 0", o.clips);
  check(o.frames_per_clip >= 2, "frames_per_clip must be >= 2", o.frames_per_clip);
  check(o.fps > 0.0, "fps must be > 0", o.fps);
  check(o.no_spot_fraction >= 0.0 && o.no_spot_fraction <= 1.0,
        "no_spot_fraction must be in [0, 1]", o.no_spot_fraction);
  check(o.hold_s >= 0.0, "hold_s must be >= 0", o.hold_s);
  check(o.start_distance_min_m > 0.0, "start_distance_min_m must be > 0", o.start_distance_min_m);
  check(o.start_distance_max_m >= o.start_distance_min_m,
        "start_distance_max_m must be >= start_distance_min_m", o.start_distance_max_m);
  check(o.tremor_amplitude >= 0.0, "tremor_amplitude must be >= 0", o.tremor_amplitude);
  check(o.exposure_s >= 0.0, "exposure_s must be >= 0", o.exposure_s);
  check(o.min_spot_contrast >= 0.0, "min_spot_contrast must be >= 0", o.min_spot_contrast);
  check(o.changing_leds >= 0.0 && o.changing_leds <= 1.0, "changing_leds must be in [0, 1]",
        o.changing_leds);
  check(o.moving_objects >= 0, "moving_objects must be >= 0", o.moving_objects);
  check(o.flicker >= 0.0 && o.flicker <= 1.0, "flicker must be in [0, 1]", o.flicker);
  check(o.light_changes >= 0.0 && o.light_changes <= 1.0, "light_changes must be in [0, 1]",
        o.light_changes);
  check(o.exposure_target >= 0.2 && o.exposure_target <= 1.0, "exposure_target must be in [0.2, 1]",
        o.exposure_target);

  ClipSetResult result;
  LabelledFolderWriter writer(dir, /*write_depth=*/true, o.min_spot_contrast);
  if (!writer.ok()) {
    result.frames = writer.result();
    return result;
  }
  // The set's own CSV files, each opened with its header; one that cannot be made is the error.
  std::ofstream clips, leds, moving, room;
  const std::pair<std::ofstream*, const char*> files[] = {{&clips, "clips.csv"},
                                                          {&leds, "leds.csv"},
                                                          {&moving, "moving.csv"},
                                                          {&room, "lights.csv"}};
  const char* const headers[] = {
      "clip,first_image,frames,fps,spot,arrive_s,target_x,target_y,target_z,camera_x,camera_y,"
      "camera_z,camera_qw,camera_qx,camera_qy,camera_qz,fx,fy,cx,cy\n",
      "clip,x,y,z,kind,period_s,on_share,floor,phase\n", "clip,kind,x0,y0,z,vx,vy,stop_s\n",
      "clip,mains_hz,flicker_depth,readout_s,flicker_phase_s,change_s,key_factor,ambient_factor,"
      "ae_delay_frames,ae_step_frames,ae_rate\n"};
  for (std::size_t i = 0; i < std::size(files); ++i) {
    const auto& [file, name] = files[i];
    file->open(dir / name);
    if (!*file) {
      result.frames.error = "cannot write " + (dir / name).string();
      return result;
    }
    *file << headers[i];
    file->precision(9);
  }
  CameraParams camera;
  camera.intrinsics = o.intrinsics;
  CameraRenderer renderer(camera, o.noise);
  renderer.setMeasureSpotContrast(true);  // the labels need it
  RenderedFrame frame;
  for (int k = 0; k < o.clips; ++k) {
    std::mt19937_64 rng = clipStream(o.seed, k, 0x434c4950u /* "CLIP" */);
    SceneConditions c = o.conditions
                            ? *o.conditions
                            : sampleConditions(DatasetKind::kHard, o.no_spot_fraction, rng);
    if (!o.conditions && o.exposure_target != 1.0) applyExposureTarget(c, o.exposure_target);
    // Within a clip the spot streaks only as fast as the head moves (below).
    c.blur_length = 0.0;
    ConditionsScene cs = sceneForConditions(c, renderer, rng);
    const bool pointing = cs.spot.has_value();
    if (!pointing) c.placement = SpotPlacement::kOff;
    std::optional<SimulatedUser> user;
    double arrive_s = 0.0;
    if (pointing) {
      const double r = uniform(rng, o.start_distance_min_m, o.start_distance_max_m);
      const double a = uniform(rng, 0.0, 2.0 * M_PI);
      const Eigen::Vector3d start(cs.spot->point.x() + r * std::cos(a),
                                  cs.spot->point.y() + r * std::sin(a), 0.0);
      UserParams up;
      up.head = cs.emitter;
      up.tremor_amplitude = o.tremor_amplitude;
      user.emplace(up, std::map<std::string, Eigen::Vector3d>{}, start, rng());
      user->turnTo(UserTarget::toward(cs.spot->point), fromSeconds(o.hold_s));
      arrive_s = toSeconds(user->turnEnd());
    }
    std::mt19937_64 led_rng = clipStream(o.seed, k, 0x4c454453u /* "LEDS" */);
    const std::vector<LedLight> lights = ledLights(cs.scene, o.changing_leds, led_rng);
    for (const LedLight& l : lights) {
      const Eigen::Vector3d at = cs.scene.primitives[l.primitive].X_BaseShape.translation();
      leds << k + 1 << ',' << at.x() << ',' << at.y() << ',' << at.z() << ',' << l.kindName() << ','
           << l.period_s << ',' << l.on_share << ',' << l.floor << ',' << l.phase << '\n';
    }
    std::mt19937_64 move_rng = clipStream(o.seed, k, 0x4d4f5645u /* "MOVE" */);
    const std::vector<Mover> movers = addMovers(cs.scene, o.moving_objects, move_rng);
    for (const Mover& m : movers) {
      moving << k + 1 << ',' << m.kind << ',' << m.start.x() << ',' << m.start.y() << ','
             << m.start.z() << ',' << m.velocity.x() << ',' << m.velocity.y() << ',' << m.stop_s
             << '\n';
    }
    std::mt19937_64 light_rng = clipStream(o.seed, k, 0x4c495445u /* "LITE" */);
    const RoomLight light = RoomLight::draw(o.flicker, o.light_changes, light_rng);
    room << k + 1 << ',' << light.lamps.mains_hz << ',' << light.lamps.depth << ','
         << light.lamps.readout_s << ',' << light.lamps.phase_s << ',' << light.change_s << ','
         << light.key_factor << ',' << light.ambient_factor << ',' << light.ae_delay_frames << ','
         << light.ae_step_frames << ',' << light.ae_rate << '\n';
    const Lighting lit = cs.scene.lighting;
    const double ambient0 = c.ambient;
    const double key0 = c.key;
    // The gain that keeps the brightness of the clip's start once the light has changed.
    const double ae_target =
        std::clamp(c.exposure * (ambient0 + key0) /
                       (ambient0 * light.ambient_factor + key0 * light.key_factor),
                   0.3, 3.0);
    int changed_at = -1;  // the first frame under the changed light
    const std::string first = writer.nextName();
    for (int j = 0; j < o.frames_per_clip; ++j) {
      const double t = j / o.fps;
      if (light.change_s > 0.0 && t >= light.change_s) {
        if (changed_at < 0) {
          changed_at = j;
          cs.scene.lighting.ambient = lit.ambient * light.ambient_factor;
          cs.scene.lighting.key = lit.key * light.key_factor;
          c.ambient = ambient0 * light.ambient_factor;
          c.key = key0 * light.key_factor;
        }
        const int since = j - changed_at - light.ae_delay_frames;
        if (since >= 0 && since % light.ae_step_frames == 0) {
          c.exposure *= std::pow(ae_target / c.exposure, light.ae_rate);
          cs.scene.lighting.exposure = c.exposure;
        }
      }
      const double exposure = o.exposure_s * std::max(1.0, c.exposure);
      flickerRowGains(light.lamps, t, exposure, o.intrinsics.height, cs.scene.lighting.row_gain);
      std::optional<LaserSpot> spot;
      for (const LedLight& l : lights) {
        cs.scene.primitives[l.primitive].material.emission = l.level(t) * l.emission;
      }
      for (const Mover& m : movers) {
        cs.scene.primitives[m.primitive].X_BaseShape.translation() = m.at(t);
      }
      if (user) spot = spotAt(cs.scene, *user, c.spot_power, t, exposure);
      renderer.render(cs.scene, spot, rng, frame);
      if (!writer.write(frame, c)) {
        result.frames = writer.result();
        return result;
      }
    }
    const Eigen::Vector3d target = pointing ? cs.spot->point : Eigen::Vector3d::Zero();
    const Eigen::Quaterniond q(cs.X_BaseCamera.linear());
    const Eigen::Vector3d& p = cs.X_BaseCamera.translation();
    const CameraIntrinsics& in = o.intrinsics;
    clips << k + 1 << ',' << first << ',' << o.frames_per_clip << ',' << o.fps << ','
          << (pointing ? 1 : 0) << ',' << arrive_s << ',' << target.x() << ',' << target.y() << ','
          << target.z() << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << q.w() << ','
          << q.x() << ',' << q.y() << ',' << q.z() << ',' << in.fx << ',' << in.fy << ',' << in.cx
          << ',' << in.cy << '\n';
    ++result.clips;
    result.spot_clips += pointing ? 1 : 0;
  }
  for (const auto& [file, name] : files) file->flush();
  result.frames = writer.finish();
  for (const auto& [file, name] : files) {
    if (result.frames.ok && !*file) {
      result.frames.ok = false;
      result.frames.error = "error while writing " + (dir / name).string();
    }
  }
  return result;
}

}  // namespace laserbt::drivers::sim::world
