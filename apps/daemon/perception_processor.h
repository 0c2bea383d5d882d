#pragma once
// The perception pipeline as the daemon's frame processor: detector -> steady lights dropped ->
// temporal gate -> pixel to point (aligned depth, calibrated camera pose) -> smoothing ->
// SpotObservation.

#include <Eigen/Geometry>

#include <memory>
#include <string>

#include "apps/daemon/frame_processor.h"
#include "perception/steady_light_filter.h"

namespace laserbt::daemon {

/// `detector`: a name perception::makeSpotDetector knows ("classical", ...); X_BaseCamera: pose
/// of the camera optical frame in base_link (from `laserbt calibrate`); `spot_gate`: the
/// temporal gate's minimum detector confidence (DaemonConfig::spot_gate), 0..1; `steady`: when a
/// light is too steady to be a pointer (DaemonConfig::steady). Throws
/// std::invalid_argument naming an unknown detector.
std::unique_ptr<FrameProcessor> makePerceptionProcessor(
    const std::string& detector, const Eigen::Isometry3d& X_BaseCamera, double spot_gate,
    const perception::SteadyLightParams& steady = {});

}  // namespace laserbt::daemon
