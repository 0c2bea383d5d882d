#pragma once
// Critically damped second-order low-pass on the 3D spot position (the reference stack uses
// damping 1 at 9 Hz). Re-initialises on re-acquisition instead of gliding from the old position.

#include <Eigen/Core>

#include "core/clock.h"

namespace laserbt::perception {

struct SmootherParams {
  double bandwidth_hz = 9.0;  ///< natural frequency of the filter [Hz]
  /// A gap between two measurements longer than this restarts the filter at the new
  /// measurement [s] (the spot was lost and found again).
  double reinit_gap_s = 0.2;
  /// A jump larger than this restarts the filter at the new measurement [m]; <= 0 disables.
  double reinit_jump_m = 0.15;
};

/// Filters one 3D point stream (any frame; units of the input). Time comes from the
/// measurements' own stamps, so the output does not depend on when update() is called.
class SpotSmoother {
 public:
  /// Throws std::invalid_argument when bandwidth_hz <= 0 or reinit_gap_s <= 0.
  explicit SpotSmoother(const SmootherParams& params = {});

  /// Feeds a measurement taken at `stamp`; returns the filtered position. The first
  /// measurement, one after reset(), after a gap or a jump, is passed through unchanged.
  /// A stamp not newer than the previous one is ignored (returns the current estimate).
  Eigen::Vector3d update(const Eigen::Vector3d& measurement, Timestamp stamp);

  /// Forget the state: the next measurement starts the filter again.
  void reset() { initialised_ = false; }
  bool initialised() const { return initialised_; }
  const Eigen::Vector3d& position() const { return x_; }
  const Eigen::Vector3d& velocity() const { return v_; }  ///< [unit/s]

 private:
  SmootherParams params_;
  double omega_;  // [rad/s]
  bool initialised_ = false;
  Eigen::Vector3d x_{0.0, 0.0, 0.0};
  Eigen::Vector3d v_{0.0, 0.0, 0.0};
  Timestamp last_{0};
};

}  // namespace laserbt::perception
