#pragma once
// A detector that hands the spot pipeline candidates the caller already computed for the frame,
// so a tool can run the daemon's spot path (perception::SpotPipeline) on detections it also
// counts or times itself, without detecting twice.

#include <string>
#include <vector>

#include "perception/spot_detector.h"

namespace laserbt::apps {

class GivenCandidates final : public perception::SpotDetector {
 public:
  std::string name() const override { return "given"; }
  /// Copies *given (nothing when it is null) into `candidates`; the image is not looked at.
  perception::DetectStatus detect(const drivers::ColorImage&,
                                  std::vector<perception::SpotCandidate>& candidates) override {
    if (given != nullptr) {
      candidates = *given;
    } else {
      candidates.clear();
    }
    return perception::DetectStatus::kOk;
  }
  const std::vector<perception::SpotCandidate>* given = nullptr;  ///< owned by the caller
};

}  // namespace laserbt::apps
