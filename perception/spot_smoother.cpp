#include "perception/spot_smoother.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace laserbt::perception {

SpotSmoother::SpotSmoother(const SmootherParams& params) : params_(params) {
  if (!(params.bandwidth_hz > 0.0)) {
    throw std::invalid_argument("SpotSmoother: bandwidth_hz must be > 0, got " +
                                std::to_string(params.bandwidth_hz));
  }
  if (!(params.reinit_gap_s > 0.0)) {
    throw std::invalid_argument("SpotSmoother: reinit_gap_s must be > 0, got " +
                                std::to_string(params.reinit_gap_s));
  }
  omega_ = 2.0 * std::numbers::pi * params.bandwidth_hz;
}

Eigen::Vector3d SpotSmoother::update(const Eigen::Vector3d& measurement, Timestamp stamp) {
  if (initialised_ && stamp <= last_) return x_;
  const bool jumped = initialised_ && params_.reinit_jump_m > 0.0 &&
                      (measurement - x_).norm() > params_.reinit_jump_m;
  if (!initialised_ || toSeconds(stamp - last_) > params_.reinit_gap_s || jumped) {
    x_ = measurement;
    v_.setZero();
    last_ = stamp;
    initialised_ = true;
    return x_;
  }
  // Exact solution of x'' = w^2 (u - x) - 2 w x' over dt with the input u held constant:
  // with e = x - u, e(t) = (e0 + (v0 + w e0) t) exp(-w t), v(t) = (v0 - w (v0 + w e0) t) exp(-w t).
  // Exact discretisation keeps the filter stable and rate-independent for any frame interval.
  const double dt = toSeconds(stamp - last_);
  const double decay = std::exp(-omega_ * dt);
  const Eigen::Vector3d e0 = x_ - measurement;
  const Eigen::Vector3d b = v_ + omega_ * e0;
  x_ = measurement + (e0 + b * dt) * decay;
  v_ = (v_ - omega_ * b * dt) * decay;
  last_ = stamp;
  return x_;
}

}  // namespace laserbt::perception
