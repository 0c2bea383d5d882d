#pragma once
// The newest laser-spot observation, as the behaviour-tree nodes read it. Deliberately tiny:
// Eigen and the clock types only, no OpenCV or PCL.

#include <Eigen/Core>

#include <cstdint>

#include "core/clock.h"

namespace laserbt::perception {

/// Why an observation has or has no spot.
enum class SpotStatus {
  kPresent,  ///< a spot was seen and placed in base_link
  kNoSpot,   ///< no spot in the image (or not yet confirmed by temporal gating)
  kNoDepth,  ///< spot seen in colour but too little valid depth around it to place it
  kStale,    ///< the last frame is older than the allowed age (frozen or dead camera)
};

/// How far a frame's stamp may lie ahead of the clock reading that judges it and still be
/// believed. Stamps are acquisition times on the clock the camera was given, so they are never
/// later than "now"; one that is comes from a driver stamping with another clock, and taking it
/// as age 0 would keep a frozen camera's last spot fresh for as long as the lead.
inline constexpr Duration kMaxStampLead = std::chrono::milliseconds(10);

/// True when `stamp` lies more than kMaxStampLead after `now`: not to be believed.
inline bool stampAhead(Timestamp stamp, Timestamp now) { return stamp - now > kMaxStampLead; }

/// One observation of the spot, tied to the camera frame it came from.
struct SpotObservation {
  bool present = false;  ///< true only when status == kPresent
  SpotStatus status = SpotStatus::kNoSpot;
  Eigen::Vector2d pixel{0.0, 0.0};       ///< spot centre in the colour image [px], x right, y down
  double confidence = 0.0;               ///< detector confidence of the chosen candidate, 0..1
  Eigen::Vector3d point{0.0, 0.0, 0.0};  ///< smoothed spot position in base_link [m]
  Timestamp stamp{0};          ///< acquisition time of the frame this came from (camera clock)
  std::uint64_t sequence = 0;  ///< sequence number of that frame
  /// How many times so far the spot followed turned out to be a steady light (an LED, a glint
  /// that stays put) when the steady-light filter dropped it (spot_pipeline.h). Every
  /// observation carries the running count, whatever its status. A dwell that sees it change
  /// starts again: what it held was a light, not the user's spot.
  std::uint32_t retractions = 0;
};

}  // namespace laserbt::perception
