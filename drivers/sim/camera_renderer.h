#pragma once
// A deterministic software RGB-D camera: ray casts a Scene into colour + aligned depth the way
// a RealSense D435 at 640x480 gives them (see drivers/sim/README.md for the model), and draws
// the laser spot as a real one looks: a saturated near-white core in a red halo.
//
// Determinism: the output depends only on (params, scene, spot, state of the rng passed in).
// The renderer is single-threaded and keeps its buffers between frames (construct once).

#include <Eigen/Geometry>

#include <memory>
#include <optional>
#include <random>

#include "drivers/sim/scene.h"
#include "drivers/types.h"

namespace laserbt::drivers::sim {

/// The camera: intrinsics and where it is.
struct CameraParams {
  CameraIntrinsics intrinsics;  ///< default: D435 colour at 640x480 (fx = fy = 615, 320, 240)
  /// Pose of the camera optical frame (z forward, x right, y down) in base_link. Default: the
  /// reference pole, lookAt((0.4, -0.9, 0.9), (0.45, 0, 0)) -- see referenceCameraPose().
  Eigen::Isometry3d X_BaseCamera = referenceCameraPose();
  double min_depth = 0.17;  ///< closer surfaces read 0 (no depth) [m]
  double max_depth = 6.0;   ///< further surfaces, and rays that hit nothing, read 0 [m]

  /// lookAt((0.4, -0.9, 0.9), (0.45, 0.0, 0.0)): the pole camera of DESIGN.md.
  static Eigen::Isometry3d referenceCameraPose();
};

/// How the sensor deviates from the ideal image. Defaults: a D435 indoors. `enabled = false`
/// gives exact depth (rounded to mm) and noise-free colour, useful for geometry tests.
struct SensorNoise {
  bool enabled = true;
  /// Depth noise sigma(z) = depth_sigma_constant + depth_sigma_quadratic * z^2 [m], z in m:
  /// about 1.6 mm at 0.5 m, 3.2 mm at 1 m, 6 mm at 1.5 m.
  double depth_sigma_constant = 0.001;    ///< [m]
  double depth_sigma_quadratic = 0.0022;  ///< [1/m]
  /// Pixels whose 4-neighbour true depth differs by more than this fraction of their depth
  /// read 0, as the D435 invalidates stereo edges.
  double edge_relative_jump = 0.03;
  int edge_invalid_width = 1;     ///< width [px] of the zero band on each side of an edge
  double hole_blobs_mean = 2.0;   ///< mean number of random zero blobs per frame (Poisson)
  double hole_radius_min = 2.0;   ///< [px]
  double hole_radius_max = 10.0;  ///< [px]
  /// Probability that a frame with a visible spot gets a zero blob overlapping the spot.
  double spot_hole_probability = 0.3;
  double color_noise_sigma = 1.5;  ///< colour noise [8-bit levels] at exposure 1
};

/// The laser as it reaches a surface. Point and normal usually come from castRay() from the
/// emitter; the renderer re-casts from the emitter itself to find what each part of the beam
/// lights, so a spot on an edge splits across the surfaces it meets.
struct LaserSpot {
  Eigen::Vector3d point{0.45, 0.0, 0.0};     ///< beam centre on the surface [m], base_link
  Eigen::Vector3d normal{0.0, 0.0, 1.0};     ///< unit surface normal there, base_link
  Eigen::Vector3d emitter{1.05, 0.0, 0.45};  ///< laser origin (user's head) [m], base_link
  /// Optical power relative to a typical 1 mW red pointer (1.0). The core saturates the
  /// camera on every surface down to albedo ~0.03 at power 1.
  double power = 1.0;
  double beam_radius = 0.0015;  ///< 1/e^2 beam radius at the surface [m]
  /// Motion of the spot point during the exposure [m], base_link: the spot is drawn as a
  /// streak from point - blur / 2 to point + blur / 2. Zero: no motion blur.
  Eigen::Vector3d blur{0.0, 0.0, 0.0};
};

/// Ground truth of the spot in a rendered frame.
struct SpotLabel {
  /// The spot centre is in the image and not hidden: its pixel shows the surface the spot is
  /// on (within 5 mm along the camera ray). False when no spot was rendered.
  bool visible = false;
  double x = 0.0;      ///< projection of LaserSpot::point, image column [px] (pixel centres at .0)
  double y = 0.0;      ///< image row [px]
  double depth = 0.0;  ///< z of LaserSpot::point in the camera optical frame [m]
  Eigen::Vector3d point_camera{0.0, 0.0, 0.0};  ///< LaserSpot::point in the optical frame [m]
  /// What the spot changes in the colour image: the largest rise it causes in any channel of
  /// any pixel, in 8-bit levels, measured against the same frame rendered without the spot
  /// (same noise). Near 0 when the camera cannot record it, e.g. a core on paper that is
  /// already at the white level. 0 when no spot was rendered or its centre is hidden, and
  /// when the renderer does not measure it (CameraRenderer::setMeasureSpotContrast).
  double contrast = 0.0;
};

/// Colour + depth and the spot ground truth.
struct RenderedFrame {
  RgbdFrame frame;  ///< stamp and sequence left at 0: the caller's clock sets them
  SpotLabel spot;
};

/// Renders scenes through one camera. Construct once and reuse (buffers are kept).
class CameraRenderer {
 public:
  /// Throws std::invalid_argument on non-positive image size or focal length, or on
  /// min_depth >= max_depth.
  explicit CameraRenderer(const CameraParams& params, const SensorNoise& noise = {});
  ~CameraRenderer();
  CameraRenderer(CameraRenderer&&) noexcept;
  CameraRenderer& operator=(CameraRenderer&&) noexcept;
  CameraRenderer(const CameraRenderer&) = delete;
  CameraRenderer& operator=(const CameraRenderer&) = delete;

  const CameraParams& params() const;
  const SensorNoise& noise() const;
  /// Moves the camera (the rest of the parameters stay).
  void setPose(const Eigen::Isometry3d& X_BaseCamera);
  /// Whether render() fills SpotLabel::contrast (default: off). Measuring it renders the
  /// colour pass a second time, without the spot, for frames whose spot centre is in view:
  /// labelled datasets need it, a simulated camera does not.
  void setMeasureSpotContrast(bool on);

  /// Renders one frame. `spot` = nullopt: laser off. Draws from `rng` (noise and holes).
  /// Throws std::invalid_argument when a Pattern::kImage material names a missing image, or
  /// when Lighting::row_gain is neither empty nor one gain >= 0 per image row.
  RenderedFrame render(const Scene& scene, const std::optional<LaserSpot>& spot,
                       std::mt19937_64& rng);
  /// Same, into `out`: its image buffers and the renderer's are reused, so after the first
  /// frame only a few small buffers for the spot and the bloom are allocated.
  void render(const Scene& scene, const std::optional<LaserSpot>& spot, std::mt19937_64& rng,
              RenderedFrame& out);

  /// Projects a point [m, base_link] to pixel coordinates; nullopt when behind the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& point_base) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace laserbt::drivers::sim
