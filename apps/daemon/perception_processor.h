#pragma once
// The perception pipeline as the daemon's frame processor: detector -> steady lights dropped ->
// temporal gate -> pixel to point (aligned depth, calibrated camera pose) -> smoothing ->
// SpotObservation.

#include <Eigen/Geometry>

#include <memory>
#include <string>

#include "apps/daemon/config.h"
#include "apps/daemon/frame_processor.h"
#include "perception/spot_pipeline.h"

namespace laserbt::daemon {

/// The spot path's settings of a config: the gate (spot_gate) and the steady-light filter
/// (steady); the other pipeline parameters keep their defaults.
perception::SpotPipelineParams spotPathParams(const DaemonConfig& config);

/// `detector`: a name perception::makeSpotDetector knows ("classical", ...); X_BaseCamera: pose
/// of the camera optical frame in base_link (from `laserbt calibrate`); `params`: the spot
/// path's settings (spotPathParams). Throws std::invalid_argument naming an unknown detector
/// or a bad parameter.
std::unique_ptr<FrameProcessor> makePerceptionProcessor(
    const std::string& detector, const Eigen::Isometry3d& X_BaseCamera,
    const perception::SpotPipelineParams& params = {});

}  // namespace laserbt::daemon
