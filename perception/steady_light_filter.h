#pragma once
// Drops candidates that sit on a steady light: a status LED, a glint that stays put, or any
// spot in a camera stream that has frozen while still sending new frames.
//
// Why: the temporal gate rejects flickers, but a light the detector accepts in every frame is a
// steady track, and held long enough it dwells into a button press or a PlanAndGo with nobody
// pointing. What tells them apart is that a pointer worn on the head moves with the head: the
// physiological tremor (6-10 Hz) and postural sway of a resting head move the spot by a pixel or
// so at table distances, all the time, while the centre of a fixed light moves only by image
// noise (a few hundredths of a pixel). So each candidate's blob centre is measured in the image
// (an intensity-weighted centroid, steadier than any detector's pixel) and followed from frame
// to frame; a candidate whose centre has stayed within `steady_px` of its running mean for
// `steady_for_s` is dropped before the gate sees it. The first excursion beyond `steady_px`
// makes it live again, from that frame on. Where the window starts decides the centroid of
// what is no single blob (an edge the window walks along, a texture with several resting
// places), so a candidate near a followed light is measured from that light's centre.
//
// With the defaults (0.1 px for 0.5 s) a steady light is reported for at most about half a
// second after it appears, half the 1 s button dwell. On the rendered dwell clips the centre of
// an LED stays within 0.03 px of its mean for the whole clip, while the rule at 0.05 px drops
// no frame of the simulated user's resting spot (3 mrad tremor); 0.1 px sits between the two.
// Real users' heads may be steadier than the simulated one, and a head on a rest with the
// pointer fixed to it can be very still: steady_s and steady_px are in the daemon's config, and
// DETECTOR.md ("Steady lights", "Dwell clips") says what was measured, down to 0.5 mrad.
//
// A candidate too faint for a centroid (a dim edge, a faint glint, a pale glow) is judged by
// its patch instead. When it is first seen, the channel sums of the (4 h + 1)^2 window around
// it are kept, and of four windows of that size 6 h away on the same surface. In every later
// frame each window's change against what was kept is smoothed by a 3x3 mean (the change of a
// blob that moved is smooth, image noise is not) and its mean square taken: in the four far
// windows that is image noise, so a fixed light's window changes about as much (ratio about
// 1), while a spot that moves with the head, even a wide pale glow, changes it by more. Such a
// candidate is dropped once it has been followed for steady_for_s without a frame above
// faint_moved_ratio and with a mean ratio of at most faint_still_ratio; a frame above
// faint_moved_ratio makes it live again, with that frame's patch kept from then on.
//
// A light that changes its level (an LED that pulses on standby, or fades in and out) moves its
// centroid by a few tenths of a pixel as it does, because which pixels pass the halfway mark
// changes with the level: enough for the centre rule to call it live for as long as it keeps
// changing. So a light the centre rule calls live is also judged by its pixels: the
// (2 h + 1)^2 window at where it was first seen is kept for every frame it is seen in, and once
// it has been followed for steady_for_s, the windows of the last steady_for_s are compared. A
// blob that moves by d changes its window by d times its gradient; one that only grows or
// fades (or clips at white) changes it symmetrically about its centre, which has no part along
// its gradient. So the windows' change is projected on the mean window's two gradient
// directions; where that is at most level_rule_ratio times what the image noise gives (the
// noise from the smaller principal values of the change), only the level changed and the light
// is steady. A spot that moves, even along one line and by a fifth of a pixel, is not. The rule
// is for lights whose level changes (by level_rule_min_change of it or more over those
// windows): one whose level holds is judged by its centre alone, so that a user's spot that
// rests very still is not dropped more often than before.

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/clock.h"
#include "drivers/types.h"
#include "perception/spot_detector.h"

namespace laserbt::perception {

struct SteadyLightParams {
  /// A candidate whose centre stayed within steady_px for this long is dropped [s]; 0 turns
  /// the filter off.
  double steady_for_s = 0.5;
  double steady_px = 0.1;  ///< largest excursion from the running mean of a steady light [px]
  double match_px = 3.0;   ///< a centre within this of a followed light is that light [px]
  double forget_s = 1.0;   ///< a light not seen for this long is forgotten [s]
  int window_half_px = 4;  ///< the centroid window is (2 h + 1)^2 around the brightest pixel
  /// Centroid only where the brightest pixel rises at least this above the window's border
  /// (sum of the three channels, 0..765); fainter candidates are judged by their patch.
  double min_contrast = 24.0;
  /// A faint candidate whose window changed on average at most this much more than the noise
  /// windows (mean squared change against the patch kept) is still...
  double faint_still_ratio = 1.5;
  /// ...and one frame that changed this much more means it moved.
  double faint_moved_ratio = 2.2;
  /// A light whose windows changed along its own gradient at most this many times as much as
  /// noise does is steady, whatever its level did (header comment); 0 turns that rule off.
  double level_rule_ratio = 4.0;
  /// ...when its level changed at all: its rise over the background, largest against smallest
  /// over those windows, by at least this share of the largest.
  double level_rule_min_change = 0.25;
};

/// Intensity-weighted centre [px] of the bright blob at `pixel`: in a (2 h + 1)^2 window, the
/// border's median is the background, and pixels above halfway from background to the window's
/// peak weigh by their excess (brightness: sum of the channels). The window starts at the
/// brightest pixel within 2 px of `pixel` and is re-centred on the centroid until it stays put
/// (at most 4 times), so the centre does not depend on where in the blob `pixel` was.
/// Nothing when `pixel` is outside the image, the image is malformed, or the peak rises less
/// than min_contrast above the background.
std::optional<Eigen::Vector2d> blobCentre(const drivers::ColorImage& image,
                                          const Eigen::Vector2d& pixel, int window_half_px,
                                          double min_contrast);

class SteadyLightFilter {
 public:
  /// Throws std::invalid_argument for negative steady_for_s, non-positive steady_px, match_px
  /// or forget_s, window_half_px outside 1..16, negative min_contrast, faint_still_ratio
  /// below 1, faint_moved_ratio not above faint_still_ratio, a negative level_rule_ratio or
  /// level_rule_min_change outside 0..1.
  explicit SteadyLightFilter(const SteadyLightParams& params = {});

  /// Removes from `candidates` (order kept) those at a steady light in `image`, acquired at
  /// `stamp`, and follows every candidate's centre for the next frames.
  void filter(const drivers::ColorImage& image, Timestamp stamp,
              std::vector<SpotCandidate>& candidates);

  void reset();
  /// Candidates removed from the last frame given to filter().
  std::size_t removedLastFrame() const { return removed_.size(); }
  /// Their pixels, in the order the detector gave them.
  const std::vector<Eigen::Vector2d>& removedPixels() const { return removed_; }
  const SteadyLightParams& params() const { return params_; }

 private:
  struct Light {
    Eigen::Vector2d mean{0.0, 0.0};  ///< running mean of the centre since steady_since [px]
    int samples = 0;
    Timestamp steady_since{0};
    Timestamp last_seen{0};
    bool updated = false;  ///< already followed in the current frame
    bool steady = false;   ///< the decision of the current frame, once updated
    /// Its windows (level rule): slot in windows_, the pixel they are centred on (where
    /// the light was first seen), and how many of the ring's entries are filled, newest at head.
    int slot = -1;
    Eigen::Vector2i anchor{0, 0};
    int kept = 0;
    int head = 0;
  };
  /// A followed candidate too faint for a centroid; faint_[i] keeps its patch from when it was
  /// first seen (or last moved) at patches_[i * patch size].
  struct FaintLight {
    bool active = false;
    int x = 0;  ///< the patch's centre pixel
    int y = 0;
    double ratio_sum = 0.0;  ///< sum of the frames' change ratios since steady_since
    int ratios = 0;
    Timestamp steady_since{0};
    Timestamp last_seen{0};
    bool updated = false;
    bool steady = false;  ///< the decision of the current frame
  };
  /// The followed light whose mean is nearest to `centre`, within `within_px`.
  Light* nearest(const Eigen::Vector2d& centre, double within_px);
  /// The centre of a candidate near a followed light, measured again with the window started
  /// at that light's centre: for what is no single blob (an edge the window walks along, a
  /// plateau or texture with several resting places), the start decides the centroid, and
  /// the brightest pixel near the candidate, which noise and the detector's pixel move, would
  /// make it jump by pixels between frames of a still picture. `centre` itself where no light
  /// is within 2 match_px, or where the measure from there lands more than match_px from it
  /// or from the light (a spot beside the light is not taken for it).
  Eigen::Vector2d measuredAsFollowed(const drivers::ColorImage& image,
                                     const Eigen::Vector2d& centre);
  /// A new light at `centre`, seen at `stamp`, in the place of `l` (a fresh entry or one
  /// that makes room): its windows start afresh.
  void startLight(Light& l, const Eigen::Vector2d& centre, Timestamp stamp);
  /// Empties the light's ring of windows and centres the next ones at `centre`.
  static void restartWindows(Light& l, const Eigen::Vector2d& centre);
  /// Keeps the light's window of this frame; where it does not lie in the image, empties the
  /// ring instead.
  void keepWindow(const drivers::ColorImage& image, Light& l, Timestamp stamp);
  /// The level rule (header comment) on the windows of the last steady_for_s.
  bool onlyLevelChanged(const Light& l, Timestamp stamp);
  bool faintSteady(const drivers::ColorImage& image, const Eigen::Vector2d& pixel, Timestamp stamp);
  struct Window {
    int x;
    int y;
    int half;
  };
  std::array<Window, 5> windows(int x, int y) const;
  void keepPatch(const drivers::ColorImage& image, std::size_t slot);
  /// How much more the light's window changed against the patch of slot than the noise
  /// windows did (mean squared 3x3 means of the change); nothing when too little of either
  /// lies in the image.
  std::optional<double> changeRatio(const drivers::ColorImage& image, std::size_t slot);

  SteadyLightParams params_;
  std::vector<Light> lights_;
  std::vector<FaintLight> faint_;      ///< a fixed number of slots
  std::size_t patch_size_ = 0;         ///< channel sums kept per faint light
  std::vector<std::int16_t> patches_;  ///< one patch per slot of faint_
  std::vector<float> change_;          ///< scratch: one window's change
  std::vector<Eigen::Vector2d> removed_;  ///< pixels of the last frame's removed candidates
  std::size_t window_size_ = 0;           ///< pixels of one light window, (2 h + 1)^2
  std::vector<std::int16_t> windows_;     ///< per slot: a ring of kRing windows (channel sums)
  std::vector<Timestamp> window_stamps_;  ///< per slot: the ring's stamps
  std::vector<int> free_slots_;
  std::vector<double> scratch_;  ///< the windows being compared, as doubles
};

}  // namespace laserbt::perception
