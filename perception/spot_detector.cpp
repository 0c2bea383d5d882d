#include "perception/spot_detector.h"

#include <optional>
#include <stdexcept>

#include "perception/learned_detector.h"

namespace laserbt::perception {

namespace {

// The parameters of "learned", "learned:PATH", "combined" and "combined:PATH"; nothing for
// another name.
std::optional<LearnedDetectorParams> learnedParamsByBaseName(const std::string& name) {
  if (name == "learned") return LearnedDetectorParams{};
  if (name == "combined") return combinedDetectorParams();
  if (name.rfind("learned:", 0) == 0) {
    LearnedDetectorParams p;
    p.model_path = name.substr(8);
    return p;
  }
  if (name.rfind("combined:", 0) == 0) return combinedDetectorParams(name.substr(9));
  return std::nullopt;
}

// The same names followed by ",KEY=VALUE" options (applyLearnedDetectorOptions). `full` is the
// whole detector name, for messages.
std::optional<LearnedDetectorParams> learnedParamsByName(const std::string& name,
                                                         const std::string& full) {
  const auto comma = name.find(',');
  std::optional<LearnedDetectorParams> p = learnedParamsByBaseName(name.substr(0, comma));
  if (p && comma != std::string::npos)
    applyLearnedDetectorOptions(name.substr(comma + 1), full, *p);
  return p;
}

}  // namespace

std::unique_ptr<SpotDetector> makeSpotDetector(const std::string& name) {
  static const std::string kMotion = "+motion";
  if (name.size() > kMotion.size() &&
      name.compare(name.size() - kMotion.size(), kMotion.size(), kMotion) == 0) {
    std::optional<LearnedDetectorParams> p =
        learnedParamsByName(name.substr(0, name.size() - kMotion.size()), name);
    if (!p) {
      throw std::invalid_argument("spot detector '" + name +
                                  "': only learned and combined detectors take '+motion'");
    }
    p->motion_proposals = kDefaultMotionProposals;
    p->motion_lift_snr = kDefaultMotionLiftSnr;
    return makeLearnedDetector(*p);
  }
  if (const auto p = learnedParamsByName(name, name)) return makeLearnedDetector(*p);
  if (name == "classical") return makeClassicalDetector();
  if (name == "hsv_baseline") return makeHsvBaselineDetector();
  if (name.rfind("yolov5:", 0) == 0) return makeYoloV5Detector(parseYoloV5Spec(name.substr(7)));
  throw std::invalid_argument("unknown spot detector '" + name +
                              "'; known: classical, hsv_baseline, learned, learned:PATH, "
                              "combined, combined:PATH, any of these four with "
                              "',verifier=PATH|none' and/or '+motion', yolov5:PATH");
}

}  // namespace laserbt::perception
