#pragma once
// Labelled image sets for detector evaluation, in the folder format of DESIGN.md:
// DIR/000001.png ..., DIR/depth/000001.png (16-bit, mm), DIR/labels.csv (image,x,y,visible).

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/scene.h"

namespace laserbt::drivers::sim {

/// Which mix of conditions a set samples.
enum class DatasetKind {
  kEasy,       ///< matte white/wood/tiles table, office light, no distractors, spot always on
  kHard,       ///< every condition below mixed, ~20% frames without a spot (with distractors)
  kNoSpotMix,  ///< hard conditions, half of the frames without a spot
};

/// Parses "easy", "hard", "no_spot_mix". Throws std::invalid_argument naming the value.
DatasetKind parseDatasetKind(const std::string& name);
const char* toString(DatasetKind kind);

/// What the table surface under the workspace is made of.
enum class Surface { kWhite, kBlack, kGlossy, kWood, kCloth, kTiles, kChecker };
const char* toString(Surface surface);

/// Where the spot goes in a frame.
enum class SpotPlacement {
  kTable,     ///< on the table in the workspace (x 0.15..0.75, y -0.35..0.35)
  kObject,    ///< on top of or on the side of an object
  kEdge,      ///< across an object's edge: part of the beam on the object, part beyond
  kOccluded,  ///< close behind an object's silhouette, so part of the halo is hidden
  kKeyboard,  ///< on the paper keyboard
  kOff,       ///< laser off, or pointing off the table: no spot in the image
};
const char* toString(SpotPlacement placement);

/// The conditions of one frame (sampled by sampleConditions, or set by hand in tests).
struct SceneConditions {
  Surface surface = Surface::kWood;
  double ambient = 0.3;  ///< ambient irradiance (grey level; dim 0.05..0.12, bright 0.5..0.7)
  double key = 0.7;      ///< key light irradiance (dim 0.15..0.3, bright 0.8..1.0)
  Eigen::Vector3d light_tint{1.0, 1.0, 1.0};  ///< multiplies both lights (warm / cool rooms)
  double exposure = 1.0;   ///< camera gain (dim 1.5..2.5; else auto exposure <= 1)
  int red_objects = 0;     ///< red boxes / cylinders / balls in view
  int glossy_objects = 0;  ///< lacquered objects whose highlights may face the camera
  int leds = 0;            ///< small bright LEDs (about a third red)
  SpotPlacement placement = SpotPlacement::kTable;
  double spot_power = 1.0;   ///< LaserSpot::power
  double blur_length = 0.0;  ///< motion-blur streak length [m] on the surface (0: none)
  /// Camera pose jitter around the reference pole: position [m] and aim point [m].
  /// Lighting::row_gain: one gain per image row on the room's light, as lamps that flicker
  /// give under a rolling shutter (flickerRowGains); empty: steady lamps.
  std::vector<double> row_gain;
  double camera_position_jitter = 0.05;
  double camera_target_jitter = 0.05;
};

/// How a set is made. Defaults: 100 easy frames, seed 1, depth written.
struct DatasetOptions {
  DatasetKind kind = DatasetKind::kEasy;
  int frames = 100;             ///< images to write (>= 0)
  std::uint64_t seed = 1;       ///< every frame is a function of (seed, frame index)
  bool write_depth = true;      ///< also write DIR/depth/*.png
  CameraIntrinsics intrinsics;  ///< D435 640x480 by default
  SensorNoise noise;
  /// Hard sets: share of frames without a spot (the rest mix all placements).
  double hard_no_spot_fraction = 0.2;
  /// A rendered spot is labelled visible only when its centre is in view and not hidden AND
  /// it changes the image by at least this much (SpotLabel::contrast, 8-bit levels): a spot
  /// the camera does not record (a core on paper already at the white level) is no spot to
  /// any detector, and counting it as one would make recall measure the renderer, not the
  /// detector. 8 levels is over 3 noise sigmas at the highest gain of the hard sets.
  double min_spot_contrast = 8.0;
  /// hard and no_spot_mix: share of the frames lit by lamps that flicker at twice the mains
  /// frequency (50 or 60 Hz), by 20 to 100 % of their light, under a rolling shutter that
  /// reads the rows out over 20 to 33 ms (flickerRowGains), at a random instant, with an
  /// exposure time of 10 ms times the camera gain when that is above 1: the dwell clips' lamps
  /// (world::ClipSetOptions::flicker) in a single frame. 0..1.
  double flicker = 0.0;
  /// hard and no_spot_mix: share of the frames taken while auto exposure has not yet caught up
  /// with a change of the room's light: the camera gain is off from its settled value by a
  /// factor of 1/2.5 to 2.5 (log-uniform; kept within 0.3..3), so white paper clips or the image
  /// is dark. 0..1.
  double light_changes = 0.0;
  /// Where the camera's auto exposure puts white paper facing the key light, as a share of the
  /// white level (0.2..1; 1: just below clipping, the hard sets' kind auto exposure). Below 1 the
  /// camera runs darker than its auto exposure would (applyExposureTarget); a gain that is
  /// already at its limit in a dim room stays there.
  double exposure_target = 1.0;
};

/// `c` taken by a camera whose exposure puts white paper facing the key light at `target` of
/// the white level (DatasetOptions::exposure_target): the gain becomes at most
/// target / (0.85 (ambient + key)), the rule the hard sets' auto exposure follows at 1.
void applyExposureTarget(SceneConditions& c, double target);

/// Lamps that flicker: their light is 1 + depth * cos(2 pi (2 mains_hz) (t + phase_s)), seen
/// by a rolling shutter whose rows start readout_s / rows apart. mains_hz 0: steady lamps.
struct LampFlicker {
  double mains_hz = 0.0;
  double depth = 0.0;
  double readout_s = 0.0;
  double phase_s = 0.0;
};

/// The gain of each of `rows` image rows (out, resized) under `lamps`, for a frame whose first
/// row starts its exposure of `exposure_s` at t [s]: the mean light over each row's exposure.
/// Empty for steady lamps.
void flickerRowGains(const LampFlicker& lamps, double t, double exposure_s, int rows,
                     std::vector<double>& out);

/// With probability `share`, lamps that flicker at 50 or 60 Hz mains (even odds), depth 0.2 to
/// 1, a readout of 20 to 33 ms and a phase within one flicker period; else steady lamps. Takes
/// the same five draws from `rng` either way.
LampFlicker drawLampFlicker(double share, std::mt19937_64& rng);

/// Draws the conditions of a frame of `kind` from `rng`.
SceneConditions sampleConditions(DatasetKind kind, double no_spot_fraction, std::mt19937_64& rng);

/// Builds the scene, camera pose and spot for `conditions` (random layout from `rng`) and
/// renders it with `renderer` (whose pose is moved to the jittered pole pose). When the
/// placement asks for a spot but none could be placed visibly, the spot is re-drawn a few
/// times; the label tells what was rendered.
RenderedFrame renderConditions(const SceneConditions& conditions, CameraRenderer& renderer,
                               std::mt19937_64& rng);

/// What renderConditions draws before it renders: the scene, the camera pose (the renderer is
/// moved to it) and where the laser comes from and lands. For callers that render several
/// frames of one scene (clips). The spot is checked visible with one rendered frame, re-drawn
/// a few times like renderConditions; nullopt for SpotPlacement::kOff or when no visible
/// spot could be placed.
struct ConditionsScene {
  Scene scene;
  Eigen::Isometry3d X_BaseCamera = Eigen::Isometry3d::Identity();
  Eigen::Vector3d emitter{1.05, 0.0, 0.45};  ///< where the beam leaves the pointer [m, base_link]
  std::optional<LaserSpot> spot;             ///< no motion blur set
};
ConditionsScene sceneForConditions(const SceneConditions& conditions, CameraRenderer& renderer,
                                   std::mt19937_64& rng);

/// The spot of a pointer at `emitter` aimed along `direction` (any length), with `power` and
/// the beam radius of a pointer at that distance (~1 mm at the exit, ~1.5 mrad divergence);
/// nullopt when the beam meets nothing within 5 m.
std::optional<LaserSpot> beamSpot(const Scene& scene, const Eigen::Vector3d& emitter,
                                  const Eigen::Vector3d& direction, double power);

/// Result of writing a dataset (I/O failures are normal-operation failures, not exceptions).
struct DatasetResult {
  bool ok = false;
  std::string error;  ///< what failed, with the path, when !ok
  int frames = 0;     ///< images written
  int with_spot = 0;  ///< frames labelled visible = 1
  /// frames whose spot is in view but below min_spot_contrast (labelled visible = 0)
  int unrecorded = 0;
};

/// Writes a labelled folder frame by frame: DIR/NNNNNN.png (1-based), DIR/depth/NNNNNN.png,
/// labels.csv with the min_spot_contrast rule of DatasetOptions, and conditions.csv.
class LabelledFolderWriter {
 public:
  /// Creates `dir` (and depth/) and opens the CSV files; check ok() / error().
  LabelledFolderWriter(const std::filesystem::path& dir, bool write_depth,
                       double min_spot_contrast);
  bool ok() const { return result_.error.empty(); }
  /// Appends one frame; false (with result().error naming the file) on an I/O failure.
  bool write(const RenderedFrame& frame, const SceneConditions& conditions);
  /// Name of the image the next write() gives ("000001.png" first).
  std::string nextName() const;
  /// Flushes the CSV files; the result, ok when nothing failed.
  const DatasetResult& finish();
  const DatasetResult& result() const { return result_; }

 private:
  std::filesystem::path dir_;
  bool write_depth_;
  double min_spot_contrast_;
  std::ofstream labels_, conditions_;
  DatasetResult result_;
};

/// Writes the set into `dir` (created if missing; existing files of the same names are
/// overwritten). Throws std::invalid_argument on frames < 0 or a fraction outside [0, 1].
DatasetResult writeDataset(const DatasetOptions& options, const std::filesystem::path& dir);

}  // namespace laserbt::drivers::sim
