#pragma once
// Printed images for the simulated world: the paper keyboard and ArUco markers, made once and
// stored in Scene::images. Geometry is in metres on the sheet; images are 8-bit sRGB.

#include <Eigen/Core>

#include <string>
#include <vector>

#include "drivers/sim/scene.h"

namespace laserbt::drivers::sim {

/// One printed button: an outline with its label in the middle.
struct PrintedButton {
  std::string label;                   ///< printed text (short: "+x", "open")
  Eigen::Vector2d center{0.0, 0.0};    ///< centre [m] in the sheet frame (x right, y up)
  Eigen::Vector2d size{0.105, 0.099};  ///< width (along x), height (along y) [m]
};

/// A sheet of paper with buttons printed on it. The sheet frame is at the sheet centre, x to
/// the right and y up as the sheet is read; placed with Primitive::rectangle (whose shape
/// frame is the sheet frame) the buttons land where `center` says.
struct KeyboardPrint {
  Eigen::Vector2d sheet_size{0.297, 0.594};  ///< [m]
  std::vector<PrintedButton> buttons;
  double line_width = 0.003;         ///< outline width [m]
  double pixels_per_meter = 1500.0;  ///< texture resolution

  /// The paper's 10 buttons (0.105 x 0.099 m), 2 columns x 5 rows, on a 0.25 x 0.53 m sheet:
  /// rows from the top "+x -x", "+y -y", "+z -z", "+yaw -yaw", "open close", no gaps, centred.
  static KeyboardPrint paperDefault();
};

/// Renders the keyboard print. Throws std::invalid_argument on a non-positive sheet size or
/// resolution, or when a button leaves the sheet (the message names the button).
TextureImage makeKeyboardImage(const KeyboardPrint& print);

/// An ArUco marker of OpenCV's predefined dictionary `dictionary` (cv::aruco::DICT_* value,
/// e.g. 0 = DICT_4X4_50, 10 = DICT_6X6_250) with `quiet_zone_bits` white bits on each side.
/// `bit_pixels` pixels per marker bit. Throws std::invalid_argument on an unknown dictionary,
/// an id outside it, or non-positive sizes.
TextureImage makeArucoImage(int dictionary, int marker_id, int bit_pixels = 16,
                            int quiet_zone_bits = 1);

/// A rectangle textured with an ArUco marker whose black square is `marker_side` [m] wide,
/// plus the white quiet zone around it. The shape frame X_BaseMarker is OpenCV's marker frame:
/// origin at the marker centre, z out of the printed face, x to the marker image's right, y to
/// its top, so its corners (top-left first, clockwise) are (-s/2, s/2), (s/2, s/2), (s/2, -s/2),
/// (-s/2, -s/2). Adds the image to `scene` and returns the primitive's index.
int addArucoMarker(Scene& scene, const Eigen::Isometry3d& X_BaseMarker, double marker_side,
                   int dictionary, int marker_id, int quiet_zone_bits = 1);

}  // namespace laserbt::drivers::sim
