#pragma once
// Labelled clips for judging the whole spot path (detector, temporal gate, depth, smoothing,
// dwell) the way a user meets it: the person turns the head to a target and rests the spot
// there, with head tremor, while the scene, the light and the distractors (LEDs, glints, red
// objects) stay put; or the laser is off while the distractors are in view.
//
// A clip set is a labelled folder (DESIGN.md format, plus conditions.csv) whose frames are
// consecutive frames of clips, and clips.csv with one row per clip:
//   clip,first_image,frames,fps,spot,arrive_s,target_x,target_y,target_z,
//   camera_x,camera_y,camera_z,camera_qw,camera_qx,camera_qy,camera_qz,fx,fy,cx,cy
// `spot` 1: the user points at target (base_link [m]), arriving at arrive_s after the clip's
// first frame; 0: the laser is off for the whole clip. The camera pose is the optical frame
// in base_link (x y z, then a unit quaternion w x y z), the intrinsics those of the images.
//
// leds.csv has one row per LED of every clip, steady or not:
//   clip,x,y,z,kind,period_s,on_share,floor,phase
// kind steady, blink or pulse; x y z its centre in base_link [m]. A blinking LED is lit while
// frac(t / period_s + phase) < on_share; a pulsing one fades between floor and full along a
// raised cosine, brightest where frac(t / period_s + phase) is 0.5 (t from the clip's first
// frame [s]; the other fields are 0 where they do not apply).
//
// moving.csv has one row per moving object (ClipSetOptions::moving_objects):
//   clip,kind,x0,y0,z,vx,vy,stop_s
// kind red_ball, red_box, glossy_can or hand; it starts at (x0, y0, z) and moves at (vx, vy)
// [m/s] until stop_s after the clip's first frame, then stays there.
//
// lights.csv has one row per clip, how its room light goes (ClipSetOptions::flicker and
// light_changes; 0 where a clip has none):
//   clip,mains_hz,flicker_depth,readout_s,flicker_phase_s,change_s,key_factor,ambient_factor,
//   ae_delay_frames,ae_step_frames,ae_rate
// The lamps' light is 1 + flicker_depth * cos(2 pi (2 mains_hz) (t + flicker_phase_s)); row y
// of a frame taken at t is exposed from t + y * readout_s / rows on, for the frame's exposure
// time. At change_s the key light is multiplied by key_factor and the ambient by
// ambient_factor; the camera gain then moves toward the gain that gives the old brightness,
// first ae_delay_frames frames later and again every ae_step_frames frames, each step going
// ae_rate of the way (in log gain). conditions.csv gives every frame's ambient, key and gain.

#include <cstdint>
#include <filesystem>
#include <optional>

#include "drivers/sim/dataset.h"

namespace laserbt::drivers::sim::world {

/// How a clip set is made. Defaults: 20 clips of 4.5 s at 30 Hz, hard conditions, a fifth
/// of the clips with the laser off, 3 mrad tremor (as SimulatedUser).
struct ClipSetOptions {
  int clips = 20;                 ///< >= 0
  int frames_per_clip = 135;      ///< >= 2
  double fps = 30.0;              ///< > 0
  std::uint64_t seed = 1;         ///< clip k is a function of (seed, k)
  double no_spot_fraction = 0.2;  ///< share of clips with the laser off, 0..1 (as render)
  double hold_s = 0.2;            ///< the gaze rests on the start point this long before turning
  /// The turn starts this far from the target on the table [m] (uniform in the range).
  double start_distance_min_m = 0.08;
  double start_distance_max_m = 0.2;
  double tremor_amplitude = 0.003;  ///< UserParams::tremor_amplitude [rad], >= 0
  /// Exposure time at camera gain 1 [s]; at gain g it is g times longer (dim rooms). The spot
  /// is drawn as the streak it makes during the exposure.
  double exposure_s = 0.01;
  /// Share of the LEDs that are not steady, 0..1 (drawn LED by LED): half of those blink (on
  /// for 20 to 80 % of a period of 0.4 to 3 s, as a charger or a router does), half pulse (fade
  /// out to 0 to 30 % and back over 1.5 to 5 s, as a device on standby does). 0 (the default)
  /// keeps every LED steady. These draws come from a random stream of their own, so a set
  /// made with another share has the same scenes, users and targets.
  double changing_leds = 0.0;
  /// Objects that move across the table in every clip, >= 0: a glossy red ball, a red box, a
  /// glossy can, a caregiver's hand and forearm, each at 0.05 to 0.3 m/s in a straight line
  /// until it stops, 0.5 to 4.5 s into the clip (so some move to the end). From a random
  /// stream of their own, as changing_leds; 0 (the default) moves nothing.
  int moving_objects = 0;
  /// Share of the clips lit by lamps that flicker at twice the mains frequency (50 or 60 Hz,
  /// drawn per clip) by 20 to 100 % of their light, as cheap LED lamps and old tubes do, 0..1.
  /// The rolling shutter exposes the rows one after the other over 20 to 33 ms and each row
  /// sums the light of its exposure time, so the flicker shows as horizontal bands that move
  /// from frame to frame (and vanishes when the exposure time is a whole number of flicker
  /// periods). LEDs and the laser do not flicker. From a random stream of their own, as
  /// changing_leds; 0 (the default): steady lamps.
  double flicker = 0.0;
  /// Share of the clips in which the room's light changes once, 0.5 to 4 s in, 0..1: a lamp
  /// switched on or off (the key light alone) or the daylight changing (key and ambient), by a
  /// factor of 1.5 to 2.5 up or down. The camera's auto exposure follows 1 to 3 frames later,
  /// a step every 2 to 4 frames, each going 30 to 60 % of the way, the gain kept within 0.3..3
  /// (so a dim room that gets dimmer stays darker). Same stream as flicker; 0 (the default):
  /// the light stays.
  double light_changes = 0.0;
  /// As DatasetOptions::exposure_target: where the camera's exposure puts white paper facing
  /// the key light, as a share of the white level (0.2..1; 1 is the hard sets' auto exposure).
  /// Applied to the sampled conditions, not to `conditions`.
  double exposure_target = 1.0;
  /// Every clip uses these conditions instead of sampling the hard mix (scene layout, camera
  /// jitter and target are still drawn); for tests.
  std::optional<SceneConditions> conditions;
  CameraIntrinsics intrinsics;
  SensorNoise noise;
  double min_spot_contrast = 8.0;  ///< as DatasetOptions::min_spot_contrast
};

struct ClipSetResult {
  DatasetResult frames;  ///< the labelled folder (ok, error, counts)
  int clips = 0;
  int spot_clips = 0;  ///< clips where the user points at a target
};

/// Writes the set into `dir` (depth included: the pipeline needs it). Throws
/// std::invalid_argument naming a bad option; I/O failures are returned.
ClipSetResult writeClipSet(const ClipSetOptions& options, const std::filesystem::path& dir);

}  // namespace laserbt::drivers::sim::world
