#pragma once
// The demo's picture of what the camera saw: a handful of camera frames rendered at chosen
// moments of a simulated run, a detector run on each (the demo: the daemon's default), the
// detection drawn, all tiled into one PNG ("camera strip").

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "drivers/sim/camera_renderer.h"
#include "drivers/types.h"

namespace laserbt::drivers::sim::world {
class SimWorld;
}
namespace laserbt::perception {
class SpotDetector;
}

namespace laserbt::apps::demo {

/// One frame of the strip with what was found in it.
struct StripTile {
  drivers::ColorImage image;  ///< the camera frame, BGR
  std::string caption;        ///< first caption line, e.g. "bread 12.3 s: point at bread"
  std::optional<Eigen::Vector2d> detected;  ///< the detector's best candidate [px]; none: no spot
  double confidence = 0.0;                  ///< its confidence, 0..1
  std::optional<Eigen::Vector2d> truth;     ///< where the spot really is [px], when visible
};

/// Layout of the strip. Defaults: 4 tiles a row, each frame scaled to 320 px wide.
struct StripParams {
  int columns = 4;          ///< tiles per row, > 0
  int tile_width = 320;     ///< [px], > 0; the height keeps the frame's aspect ratio
  int caption_height = 34;  ///< band under each frame for two caption lines [px], >= 0
  double match_radius = 8;  ///< a detection within this of the truth counts as correct [px]
};

/// Second caption line for a tile: "spot 0.93, 1.4 px off" / "spot 0.61, 42.0 px off (wrong)" /
/// "no spot (none in view)" / "no spot (missed)" / "spot 0.40 (none in view)".
std::string detectionSummary(const StripTile& tile, double match_radius);

/// Draws each tile (the detection as a green circle, the true spot as a small white cross, the
/// captions below) and writes them row by row into one PNG. Throws std::invalid_argument for no
/// tiles, an image whose buffer does not match its size, or bad params (the value named), and
/// std::runtime_error when the file cannot be written (the path named).
void writeCameraStrip(const std::vector<StripTile>& tiles, const std::filesystem::path& png,
                      const StripParams& params = {});

/// Renders what a simulated world's camera sees at the current step and runs a detector on it.
/// The world runs in fast spot mode (no images); this renders the world's scene, with the laser
/// spot where the laser ray meets a surface, through the world file's camera, with D435-like
/// noise drawn from its own seeded generator. Stepping thread only (it reads the scene).
class CameraSnapshotter {
 public:
  /// `detector`: a name for perception::makeSpotDetector ("classical"). Throws what the
  /// renderer and makeSpotDetector throw for bad values.
  CameraSnapshotter(const drivers::sim::CameraParams& camera, std::uint64_t seed,
                    const std::string& detector = "classical",
                    const drivers::sim::SensorNoise& noise = {});
  ~CameraSnapshotter();
  CameraSnapshotter(const CameraSnapshotter&) = delete;
  CameraSnapshotter& operator=(const CameraSnapshotter&) = delete;

  /// One tile of the world as it is now, captioned `caption`.
  StripTile snapshot(drivers::sim::world::SimWorld& world, const std::string& caption);

 private:
  drivers::sim::CameraRenderer renderer_;
  std::unique_ptr<perception::SpotDetector> detector_;
  std::mt19937_64 rng_;
};

}  // namespace laserbt::apps::demo
