#pragma once
// What the camera thread does with a frame. Perception plugs in here: its spot pipeline turns a
// frame into a SpotObservation. Until then the daemon uses StampOnlyProcessor.

#include "drivers/types.h"
#include "perception/spot_observation.h"

namespace laserbt::daemon {

/// Turns camera frames into observations. Called on the camera thread only, once per new frame,
/// in frame order. Must not throw in normal operation (report "no spot" instead).
class FrameProcessor {
 public:
  virtual ~FrameProcessor() = default;
  virtual perception::SpotObservation process(const drivers::RgbdFrame& frame) = 0;
};

/// No detection: an observation without a spot carrying the frame's stamp and sequence.
class StampOnlyProcessor final : public FrameProcessor {
 public:
  perception::SpotObservation process(const drivers::RgbdFrame& frame) override {
    perception::SpotObservation obs;
    obs.status = perception::SpotStatus::kNoSpot;
    obs.stamp = frame.stamp;
    obs.sequence = frame.sequence;
    return obs;
  }
};

}  // namespace laserbt::daemon
