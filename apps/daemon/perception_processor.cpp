#include "apps/daemon/perception_processor.h"

#include "perception/spot_detector.h"
#include "perception/spot_pipeline.h"

namespace laserbt::daemon {

namespace {

class PerceptionProcessor final : public FrameProcessor {
 public:
  PerceptionProcessor(std::unique_ptr<perception::SpotDetector> detector,
                      const Eigen::Isometry3d& X_BaseCamera,
                      const perception::SpotPipelineParams& params)
      : pipeline_(std::move(detector), X_BaseCamera, params) {}
  perception::SpotObservation process(const drivers::RgbdFrame& frame) override {
    return pipeline_.process(frame);
  }

 private:
  perception::SpotPipeline pipeline_;
};

}  // namespace

perception::SpotPipelineParams spotPathParams(const DaemonConfig& config) {
  perception::SpotPipelineParams params;
  params.gate.min_confidence = config.spot_gate;
  params.steady = config.steady;
  params.split_rise_m = config.split_rise_m;
  params.up = config.up;
  return params;
}

std::unique_ptr<FrameProcessor> makePerceptionProcessor(
    const std::string& detector, const Eigen::Isometry3d& X_BaseCamera,
    const perception::SpotPipelineParams& params) {
  return std::make_unique<PerceptionProcessor>(perception::makeSpotDetector(detector), X_BaseCamera,
                                               params);
}

}  // namespace laserbt::daemon
