#include "drivers/sim/world/sim_camera.h"

#include <stdexcept>

namespace laserbt::drivers::sim::world {

SimCamera::SimCamera(SimCameraParams params, const Scene& scene_template)
    : p_(std::move(params)), renderer_(p_.camera, p_.noise), rng_(p_.seed) {
  if (!(p_.frame_rate_hz > 0.0)) {
    throw std::invalid_argument("SimCamera: frame_rate_hz must be > 0, got " +
                                std::to_string(p_.frame_rate_hz));
  }
  render_scene_.images = scene_template.images;
  render_scene_.lighting = scene_template.lighting;
}

SimCamera::~SimCamera() = default;

void SimCamera::capture(const Scene& scene, const std::optional<LaserSpot>& spot, Timestamp stamp,
                        std::uint64_t sequence) {
  std::lock_guard lock(pending_mutex_);
  if (frozen_) return;
  pending_primitives_.assign(scene.primitives.begin(), scene.primitives.end());
  pending_spot_ = spot;
  pending_stamp_ = stamp;
  pending_sequence_ = sequence;
  has_pending_ = true;
}

void SimCamera::freeze(bool frozen) {
  std::lock_guard lock(pending_mutex_);
  frozen_ = frozen;
  if (frozen) has_pending_ = false;
}

void SimCamera::repeatPicture(bool repeat) {
  std::lock_guard lock(pending_mutex_);
  repeat_ = repeat;
}

bool SimCamera::frozen() const {
  std::lock_guard lock(pending_mutex_);
  return frozen_;
}

Duration SimCamera::period() const { return fromSeconds(1.0 / p_.frame_rate_hz); }

SpotLabel SimCamera::lastLabel() const {
  std::lock_guard lock(render_mutex_);
  return last_label_;
}

std::optional<RgbdFrame> SimCamera::grab(Duration /*timeout*/) {
  std::lock_guard render_lock(render_mutex_);
  std::optional<LaserSpot> spot;
  Timestamp stamp{0};
  std::uint64_t sequence = 0;
  bool repeat = false;
  {
    std::lock_guard lock(pending_mutex_);
    if (frozen_ || !has_pending_) return std::nullopt;
    render_scene_.primitives.swap(pending_primitives_);
    spot = pending_spot_;
    stamp = pending_stamp_;
    sequence = pending_sequence_;
    has_pending_ = false;
    repeat = repeat_ && rendered_any_;
  }
  if (!repeat) {
    try {
      renderer_.render(render_scene_, spot, rng_, out_);
    } catch (const std::exception&) {
      return std::nullopt;  // grab() never throws; a broken scene is a broken device
    }
    rendered_any_ = true;
    last_label_ = out_.spot;
  }
  RgbdFrame frame = out_.frame;
  frame.stamp = stamp;
  frame.sequence = sequence;
  return frame;
}

CameraInfo SimCamera::info() const {
  CameraInfo i;
  i.name = p_.name;
  i.intrinsics = p_.camera.intrinsics;
  i.frame_rate_hz = p_.frame_rate_hz;
  i.has_depth = true;
  return i;
}

}  // namespace laserbt::drivers::sim::world
