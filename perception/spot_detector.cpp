#include "perception/spot_detector.h"

#include <stdexcept>

#include "perception/learned_detector.h"

namespace laserbt::perception {

std::unique_ptr<SpotDetector> makeSpotDetector(const std::string& name) {
  static const std::string kMotion = "+motion";
  if (name.size() > kMotion.size() &&
      name.compare(name.size() - kMotion.size(), kMotion.size(), kMotion) == 0) {
    const std::string base = name.substr(0, name.size() - kMotion.size());
    LearnedDetectorParams p;
    if (base == "combined" || base.rfind("combined:", 0) == 0) {
      p = combinedDetectorParams(base == "combined" ? defaultLearnedModelPath() : base.substr(9));
    } else if (base == "learned" || base.rfind("learned:", 0) == 0) {
      if (base != "learned") p.model_path = base.substr(8);
    } else {
      throw std::invalid_argument("spot detector '" + name +
                                  "': only learned and combined detectors take '+motion'");
    }
    p.motion_proposals = kDefaultMotionProposals;
    p.motion_lift_snr = kDefaultMotionLiftSnr;
    return makeLearnedDetector(p);
  }
  if (name == "classical") return makeClassicalDetector();
  if (name == "hsv_baseline") return makeHsvBaselineDetector();
  if (name == "learned") return makeLearnedDetector();
  if (name == "combined") return makeLearnedDetector(combinedDetectorParams());
  if (name.rfind("learned:", 0) == 0) return makeLearnedDetector({.model_path = name.substr(8)});
  if (name.rfind("combined:", 0) == 0) {
    return makeLearnedDetector(combinedDetectorParams(name.substr(9)));
  }
  if (name.rfind("yolov5:", 0) == 0) return makeYoloV5Detector(parseYoloV5Spec(name.substr(7)));
  throw std::invalid_argument("unknown spot detector '" + name +
                              "'; known: classical, hsv_baseline, learned, learned:PATH, "
                              "combined, combined:PATH, any of these four with +motion, "
                              "yolov5:PATH");
}

}  // namespace laserbt::perception
