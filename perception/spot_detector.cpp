#include "perception/spot_detector.h"

#include <algorithm>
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

// The same names followed by ",KEY=VALUE" options: verifier=PATH|none, verifier_weight=W.
// `full` is the whole detector name, for messages.
std::optional<LearnedDetectorParams> learnedParamsByName(const std::string& name,
                                                         const std::string& full) {
  const auto comma = name.find(',');
  std::optional<LearnedDetectorParams> p = learnedParamsByBaseName(name.substr(0, comma));
  if (!p || comma == std::string::npos) return p;
  const auto bad = [&](const std::string& entry, const std::string& why) {
    return std::invalid_argument("spot detector '" + full + "': option '" + entry + "' " + why +
                                 "; options are verifier=PATH, verifier=none and "
                                 "verifier_weight=W (0 to 1)");
  };
  std::size_t start = comma + 1;
  while (start <= name.size()) {
    const auto end = std::min(name.find(',', start), name.size());
    const std::string entry = name.substr(start, end - start);
    const auto eq = entry.find('=');
    const std::string key = entry.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : entry.substr(eq + 1);
    if (eq == std::string::npos || value.empty()) throw bad(entry, "needs KEY=VALUE");
    if (key == "verifier") {
      p->verifier_path = value == "none" ? std::string() : value;
    } else if (key == "verifier_weight") {
      std::size_t used = 0;
      double w = -1.0;
      try {
        w = std::stod(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != value.size() || !(w >= 0.0 && w <= 1.0)) throw bad(entry, "is not 0 to 1");
      p->verifier_weight = w;
    } else {
      throw bad(entry, "is unknown");
    }
    start = end + 1;
  }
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
