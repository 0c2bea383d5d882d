#pragma once
// Where light has newly appeared in a fixed camera's view: the cue a single image does not
// have. The camera is fixed and the pointer moves with the head, so the spot is light that was
// not there a moment ago, while print, texture, LEDs and glints stay put. A faint spot on
// printed paper in bright light can be invisible among the print in one image (DETECTOR.md,
// "How far a better single-frame detector can go") and still stand out clearly against the
// scene as it was before the spot arrived.
//
// Method (half resolution, the 2x2 block means): a background of R and of max(G, B) is kept per
// pixel as a running mean. The change d of the brightness s = R + max(G, B) / 2 is made compact by
// subtracting its local mean (a 3x3 mean minus a 9x9 mean), so a slow gradient or a large region
// does not count, and measured in units of the image's own noise (1.4826 x the median absolute
// deviation of that map). Local maxima at least min_snr noise units high are the peaks, strongest
// first. The background learns quickly where nothing changed (learn_rate) and slowly where light
// was added (hold_rate, a few seconds), so a resting spot is not learned into the background within
// a dwell, and a thing put down for good is after a while; where light went away the background
// follows quickly. Only light a red pointer could have added is reported (MotionPeak::pointerLike):
// R rose clearly more than G and B, and nothing beside it got darker, as a moving edge does. When
// the image changes at once (the camera moved, the exposure jumped, a new scene) the background
// starts again from that frame and the first warmup_frames frames give no peaks.
//
// A peak says "something small and new and brighter is here", not "this is a laser spot": a
// moving robot arm, a hand or a flickering lamp make peaks too. The "+motion" detectors crop a
// peak as a place to look and let it raise the network's confidence only where the network
// does not rule a spot out (learned_detector.h); a peak alone is never a spot.

#include <Eigen/Core>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "drivers/types.h"

namespace laserbt::perception {

struct MotionCueParams {
  double learn_rate = 0.05;    ///< background update per frame where nothing changed, (0, 1]
  double hold_rate = 0.004;    ///< update per frame where light was added, [0, learn_rate]
  double min_snr = 8.0;        ///< a peak is at least this many noise units high, > 0
  double hold_snr = 3.0;       ///< pixels changed by at least this (dilated 2 px) are held, > 0
  int max_peaks = 2;           ///< at most this many peaks, strongest first, >= 0
  int suppress_radius_px = 4;  ///< peaks closer than this (half res, Chebyshev) merge, >= 1
  /// The scene changed when the median |d| of the image exceeds this [levels of s]; the
  /// background then restarts. Sensor noise gives a median near 1 at half resolution.
  double scene_change_level = 6.0;
  /// ... or when more than scene_change_share of the pixels changed by more than
  /// scene_change_clear_level [levels of s].
  double scene_change_share = 0.2;
  double scene_change_clear_level = 24.0;
  /// Only light a red pointer could have added is reported (MotionPeak::pointerLike): R rose
  /// clearly more than G and B, and nothing within 3 half-res px got darker by more than this
  /// many noise units (a moving edge darkens one side).
  double max_darkening = 6.0;
  /// The first this many frames of a (re)start, the one it restarted on included, give no
  /// peaks, >= 1.
  int warmup_frames = 3;
};

/// A place where light newly appeared.
struct MotionPeak {
  Eigen::Vector2d pixel{0.0, 0.0};  ///< full-resolution centre [px] (pixel centres at integers)
  double snr = 0.0;                 ///< height in noise units
  double red_rise = 0.0;            ///< change of R at the peak (3x3 half-res mean) [levels]
  double rest_rise = 0.0;           ///< change of max(G, B) there [levels]
  /// Deepest darkening within 3 half-res px (3x3 means of the change of s), in noise units
  /// (0 when nothing got darker). Light added by a pointer darkens nothing; a moving edge does.
  double darkening = 0.0;
  /// Light a red pointer could have added: R rose, clearly more than G and B (by a tenth and
  /// a level: white light, a glint or a white object, raises all three alike), and nothing
  /// within 3 half-res px got darker by more than `max_darkening` noise units.
  bool pointerLike(double max_darkening) const {
    return red_rise > 1.1 * std::max(rest_rise, 0.0) + 1.0 && darkening <= max_darkening;
  }
};

/// Not thread-safe; one instance per image stream. Keeps its buffers between frames.
class MotionCue {
 public:
  /// Throws std::invalid_argument naming the first parameter out of range.
  explicit MotionCue(const MotionCueParams& params = {});
  ~MotionCue();
  MotionCue(MotionCue&&) noexcept;
  MotionCue& operator=(MotionCue&&) noexcept;

  /// Learns from `image`, the next frame of the stream, and replaces `peaks` with the places
  /// where light appeared in it. A malformed image, one smaller than 32x32, or one of another
  /// size than the last restarts the background and gives no peaks.
  void observe(const drivers::ColorImage& image, std::vector<MotionPeak>& peaks);
  /// Forgets the background (a new stream).
  void reset();

  /// Frames since the background (re)started (0: none yet).
  int framesSinceRestart() const { return frames_; }
  /// Background restarts so far, the first frame of a stream included.
  std::uint64_t restarts() const { return restarts_; }
  const MotionCueParams& params() const { return p_; }

 private:
  struct Buffers;
  MotionCueParams p_;
  int frames_ = 0;
  std::uint64_t restarts_ = 0;
  std::unique_ptr<Buffers> b_;  // OpenCV matrices stay out of this header
};

}  // namespace laserbt::perception
