#pragma once
// The simulated RGB-D camera of the world (rendered spot mode): a drivers::Camera whose frames
// are rendered with the sim renderer from snapshots the world takes at its frame times.
//
// SimWorld calls capture() on each world step that crosses a frame time (frame_rate_hz on
// the world clock): the snapshot holds the primitives and the laser spot at that step, stamped
// with the clock's time then. grab() renders the newest snapshot not yet grabbed (older ones
// are dropped, as a camera queue does) and returns at once when there is none: the world
// clock is simulated, waiting could never end. Sequence numbers count frame times since the
// start (from the caller), so they increase by at least one per new frame and jump over
// dropped/frozen ones. freeze(true) makes the camera deliver nothing new (captures are dropped)
// until unfrozen; repeatPicture(true) keeps frames coming with the last picture in them.

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>

#include "drivers/camera.h"
#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/scene.h"

namespace laserbt::drivers::sim::world {

struct SimCameraParams {
  std::string name = "sim:world";
  CameraParams camera;          ///< intrinsics and pose (the world file's)
  SensorNoise noise;            ///< D435-like by default
  double frame_rate_hz = 30.0;  ///< [Hz], > 0
  std::uint64_t seed = 1;       ///< renderer noise
};

class SimCamera final : public Camera {
 public:
  /// `scene_template`: its images (textures) and lighting are copied once. Throws
  /// std::invalid_argument as CameraRenderer does, or on a non-positive frame rate.
  SimCamera(SimCameraParams params, const Scene& scene_template);
  ~SimCamera() override;

  /// Takes the world's state at `stamp` as the newest frame number `sequence` (called by
  /// SimWorld; `sequence` must increase from call to call).
  void capture(const Scene& scene, const std::optional<LaserSpot>& spot, Timestamp stamp,
               std::uint64_t sequence);
  /// Frozen: no new frames (grab() returns nullopt) until unfrozen.
  void freeze(bool frozen);
  /// A broken driver re-sending its last buffer: while on, frames keep coming with new
  /// sequence numbers and stamps but carry the last rendered picture (colour and depth), and
  /// lastLabel() stays that picture's.
  void repeatPicture(bool repeat);
  bool frozen() const;
  /// Frame period [ns].
  Duration period() const;
  /// Ground truth of the spot in the frame the last grab() returned.
  SpotLabel lastLabel() const;

  std::optional<RgbdFrame> grab(Duration timeout) override;
  CameraInfo info() const override;

 private:
  SimCameraParams p_;
  CameraRenderer renderer_;
  std::mt19937_64 rng_;
  Scene render_scene_;  // images set once; primitives swapped in from pending_
  // Filled by capture(), taken by grab().
  std::vector<Primitive> pending_primitives_;
  std::optional<LaserSpot> pending_spot_;
  Timestamp pending_stamp_{0};
  std::uint64_t pending_sequence_ = 0;
  bool has_pending_ = false;
  bool frozen_ = false;
  bool repeat_ = false;        // under pending_mutex_
  bool rendered_any_ = false;  // under render_mutex_
  SpotLabel last_label_;
  RenderedFrame out_;
  mutable std::mutex pending_mutex_;
  mutable std::mutex render_mutex_;
};

}  // namespace laserbt::drivers::sim::world
