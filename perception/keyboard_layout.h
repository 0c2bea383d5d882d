#pragma once
// Paper-keyboard layouts: where the keyboard lies in base_link and where its buttons are.
//
// XML schema (trees/keyboards/paper_keyboard.xml is the shipped default):
//   <keyboard name="NAME" plane_tolerance="0.03">         plane_tolerance [m], default 0.03
//     <pose x="0.45" y="0.50" z="0.0" roll="0" pitch="0" yaw="1.5707963"/>
//         keyboard frame in base_link: position [m], roll-pitch-yaw [rad] (R = Rz(yaw) Ry(pitch)
//         Rx(roll)); the keyboard frame is the sheet frame: origin at the sheet centre, x to the
//         right and y up as the sheet is read, +z out of the paper
//     <button name="x_plus" x="-0.0525" y="0.198" width="0.105" height="0.099"/>
//         centre in the keyboard frame [m]; width/height default to 0.105/0.099 m
//   </keyboard>
// A button's `width` is its extent along keyboard x and `height` along keyboard y [m] (the
// paper's 0.105 x 0.099 m buttons). Names are unique and non-empty.

#include <Eigen/Geometry>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace laserbt::perception {

struct KeyboardButton {
  std::string name;
  Eigen::Vector2d center{0.0, 0.0};  ///< in the keyboard frame (x, y) [m]
  double width = 0.105;              ///< extent along keyboard x [m]
  double height = 0.099;             ///< extent along keyboard y [m]
};

struct KeyboardLayout {
  std::string name;
  Eigen::Isometry3d X_BaseKeyboard = Eigen::Isometry3d::Identity();
  double plane_tolerance_m = 0.03;  ///< max |distance| of a point from the keyboard plane [m]
  std::vector<KeyboardButton> buttons;

  /// The button under `point_base` (base_link [m]): the point must be within
  /// plane_tolerance_m of the keyboard plane and inside the button's rectangle.
  std::optional<std::string> buttonAt(const Eigen::Vector3d& point_base) const;
  /// The button with this name, or nullptr.
  const KeyboardButton* find(const std::string& name) const;
  /// Centre of a button in base_link [m]. Throws std::out_of_range for an unknown name.
  Eigen::Vector3d buttonCenterInBase(const std::string& name) const;
};

/// A malformed layout; what() is "FILE:LINE: error: message".
class LayoutError : public std::runtime_error {
 public:
  LayoutError(const std::string& file, int line, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

/// Loads a layout file. Throws LayoutError (with file and line) on any problem.
KeyboardLayout loadKeyboardLayout(const std::string& path);
/// Parses layout XML text; `source_name` is used as the file name in errors.
KeyboardLayout parseKeyboardLayout(const std::string& xml, const std::string& source_name);

}  // namespace laserbt::perception
