#include "drivers/sim/textures.h"

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace laserbt::drivers::sim {
namespace {

TextureImage fromMat(const cv::Mat& bgr_or_gray) {
  cv::Mat rgb;
  if (bgr_or_gray.channels() == 1) {
    cv::cvtColor(bgr_or_gray, rgb, cv::COLOR_GRAY2RGB);
  } else {
    cv::cvtColor(bgr_or_gray, rgb, cv::COLOR_BGR2RGB);
  }
  TextureImage image;
  image.width = rgb.cols;
  image.height = rgb.rows;
  image.rgb.resize(static_cast<std::size_t>(rgb.cols) * rgb.rows * 3);
  for (int r = 0; r < rgb.rows; ++r) {
    const std::uint8_t* row = rgb.ptr<std::uint8_t>(r);
    std::copy(row, row + 3 * rgb.cols,
              image.rgb.begin() + static_cast<std::ptrdiff_t>(r) * 3 * rgb.cols);
  }
  return image;
}

}  // namespace

KeyboardPrint KeyboardPrint::paperDefault() {
  KeyboardPrint print;
  print.sheet_size = {0.25, 0.53};
  const char* labels[5][2] = {
      {"+x", "-x"}, {"+y", "-y"}, {"+z", "-z"}, {"+yaw", "-yaw"}, {"open", "close"}};
  const double w = 0.105;
  const double h = 0.099;
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 2; ++col) {
      PrintedButton b;
      b.label = labels[row][col];
      b.size = {w, h};
      b.center = {(col - 0.5) * w, (2 - row) * h};
      print.buttons.push_back(b);
    }
  }
  return print;
}

TextureImage makeKeyboardImage(const KeyboardPrint& print) {
  if (!(print.sheet_size.x() > 0.0) || !(print.sheet_size.y() > 0.0) ||
      !(print.pixels_per_meter > 0.0)) {
    std::ostringstream msg;
    msg << "makeKeyboardImage: sheet size (" << print.sheet_size.transpose()
        << ") m and pixels_per_meter " << print.pixels_per_meter << " must be positive";
    throw std::invalid_argument(msg.str());
  }
  const double ppm = print.pixels_per_meter;
  const int width = static_cast<int>(std::lround(print.sheet_size.x() * ppm));
  const int height = static_cast<int>(std::lround(print.sheet_size.y() * ppm));
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(242, 244, 245));  // BGR, slightly blue paper
  const int line = std::max(1, static_cast<int>(std::lround(print.line_width * ppm)));
  const double hx = 0.5 * print.sheet_size.x();
  const double hy = 0.5 * print.sheet_size.y();
  for (const PrintedButton& b : print.buttons) {
    const Eigen::Vector2d lo = b.center - 0.5 * b.size;
    const Eigen::Vector2d hi = b.center + 0.5 * b.size;
    if (lo.x() < -hx - 1e-9 || lo.y() < -hy - 1e-9 || hi.x() > hx + 1e-9 || hi.y() > hy + 1e-9) {
      std::ostringstream msg;
      msg << "makeKeyboardImage: button '" << b.label << "' at (" << b.center.transpose()
          << ") size (" << b.size.transpose() << ") leaves the sheet of size ("
          << print.sheet_size.transpose() << ")";
      throw std::invalid_argument(msg.str());
    }
    // Sheet (x right, y up) to image (column right, row down).
    const auto toPx = [&](double x, double y) {
      return cv::Point(static_cast<int>(std::lround((x + hx) * ppm)),
                       static_cast<int>(std::lround((hy - y) * ppm)));
    };
    const int inset = line / 2 + 1;
    cv::rectangle(img, toPx(lo.x(), hi.y()) + cv::Point(inset, inset),
                  toPx(hi.x(), lo.y()) - cv::Point(inset, inset), cv::Scalar(25, 25, 25), line,
                  cv::LINE_AA);
    const double scale = 0.045 * ppm / 22.0;  // glyph height about 2.5 cm
    int baseline = 0;
    const int thickness = std::max(1, static_cast<int>(std::lround(0.004 * ppm)));
    const cv::Size text =
        cv::getTextSize(b.label, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
    const double fit = std::min(1.0, 0.8 * b.size.x() * ppm / std::max(1, text.width));
    const cv::Size fitted =
        cv::getTextSize(b.label, cv::FONT_HERSHEY_SIMPLEX, scale * fit, thickness, &baseline);
    const cv::Point c = toPx(b.center.x(), b.center.y());
    cv::putText(img, b.label, c + cv::Point(-fitted.width / 2, fitted.height / 2),
                cv::FONT_HERSHEY_SIMPLEX, scale * fit, cv::Scalar(30, 30, 30), thickness,
                cv::LINE_AA);
  }
  return fromMat(img);
}

TextureImage makeArucoImage(int dictionary, int marker_id, int bit_pixels, int quiet_zone_bits) {
  if (dictionary < 0 || dictionary > cv::aruco::DICT_APRILTAG_36h11) {
    std::ostringstream msg;
    msg << "makeArucoImage: unknown ArUco dictionary " << dictionary << " (valid 0.."
        << static_cast<int>(cv::aruco::DICT_APRILTAG_36h11) << ")";
    throw std::invalid_argument(msg.str());
  }
  if (bit_pixels <= 0 || quiet_zone_bits < 0) {
    std::ostringstream msg;
    msg << "makeArucoImage: bit_pixels " << bit_pixels << " must be > 0 and quiet_zone_bits "
        << quiet_zone_bits << " >= 0";
    throw std::invalid_argument(msg.str());
  }
  const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(dictionary);
  if (marker_id < 0 || marker_id >= dict->bytesList.rows) {
    std::ostringstream msg;
    msg << "makeArucoImage: marker id " << marker_id << " is outside dictionary " << dictionary
        << " (0.." << dict->bytesList.rows - 1 << ")";
    throw std::invalid_argument(msg.str());
  }
  const int bits = dict->markerSize + 2;  // data bits plus the black border
  cv::Mat marker;
  cv::aruco::drawMarker(dict, marker_id, bits * bit_pixels, marker, 1);
  const int pad = quiet_zone_bits * bit_pixels;
  cv::Mat padded;
  cv::copyMakeBorder(marker, padded, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(255));
  return fromMat(padded);
}

int addArucoMarker(Scene& scene, const Eigen::Isometry3d& X_BaseMarker, double marker_side,
                   int dictionary, int marker_id, int quiet_zone_bits) {
  if (!(marker_side > 0.0)) {
    std::ostringstream msg;
    msg << "addArucoMarker: marker_side must be > 0 m, got " << marker_side;
    throw std::invalid_argument(msg.str());
  }
  TextureImage image = makeArucoImage(dictionary, marker_id, 16, quiet_zone_bits);
  const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(dictionary);
  const int bits = dict->markerSize + 2;
  const double side = marker_side * (bits + 2.0 * quiet_zone_bits) / bits;
  const int index = scene.addImage(std::move(image));
  Material m = Material::printed(index);
  m.scattering = 1.2;
  return scene.add(Primitive::rectangle(X_BaseMarker, side, side, m));
}

}  // namespace laserbt::drivers::sim
