#include "perception/spot_detector.h"

#include <stdexcept>

namespace laserbt::perception {

std::unique_ptr<SpotDetector> makeSpotDetector(const std::string& name) {
  if (name == "classical") return makeClassicalDetector();
  if (name == "hsv_baseline") return makeHsvBaselineDetector();
  throw std::invalid_argument("unknown spot detector '" + name +
                              "'; known: classical, hsv_baseline");
}

}  // namespace laserbt::perception
