#pragma once
// Private to laserbt_sim: ray/shape intersection and surface attributes in a shape's frame.
// Rays are o + t * d with any non-zero d; t is in units of |d|.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

#include "drivers/sim/scene.h"

namespace laserbt::drivers::sim::detail {

inline constexpr double kNoHit = std::numeric_limits<double>::infinity();

/// Nearest t > t_min of a ray against a sphere of radius r at the origin.
inline double hitSphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double t_min,
                        const Eigen::Vector3d& center = Eigen::Vector3d::Zero()) {
  const Eigen::Vector3d oc = o - center;
  const double a = d.squaredNorm();
  const double b = oc.dot(d);
  const double c = oc.squaredNorm() - r * r;
  const double disc = b * b - a * c;
  if (disc < 0.0) return kNoHit;
  const double s = std::sqrt(disc);
  double t = (-b - s) / a;
  if (t > t_min) return t;
  t = (-b + s) / a;
  return t > t_min ? t : kNoHit;
}

/// Axis-aligned box with half extents h centred at the origin (slab test).
inline double hitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& h,
                     double t_min) {
  double t0 = -kNoHit;
  double t1 = kNoHit;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-300) {
      if (o[i] < -h[i] || o[i] > h[i]) return kNoHit;
      continue;
    }
    const double inv = 1.0 / d[i];
    double ta = (-h[i] - o[i]) * inv;
    double tb = (h[i] - o[i]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kNoHit;
  }
  if (t0 > t_min) return t0;
  return t1 > t_min ? t1 : kNoHit;
}

/// Rectangle in z = 0 with half sizes hx, hy; seen from both sides.
inline double hitRectangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double hx, double hy,
                           double t_min) {
  if (std::abs(d.z()) < 1e-300) return kNoHit;
  const double t = -o.z() / d.z();
  if (!(t > t_min)) return kNoHit;
  const double x = o.x() + t * d.x();
  const double y = o.y() + t * d.y();
  return (std::abs(x) <= hx && std::abs(y) <= hy) ? t : kNoHit;
}

/// Side of an infinite cylinder of radius r about z, limited to |z| <= hz.
inline double hitTube(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double hz,
                      double t_min) {
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a < 1e-300) return kNoHit;
  const double b = o.x() * d.x() + o.y() * d.y();
  const double c = o.x() * o.x() + o.y() * o.y() - r * r;
  const double disc = b * b - a * c;
  if (disc < 0.0) return kNoHit;
  const double s = std::sqrt(disc);
  for (const double t : {(-b - s) / a, (-b + s) / a}) {
    if (t > t_min && std::abs(o.z() + t * d.z()) <= hz) return t;
  }
  return kNoHit;
}

/// Capped cylinder of radius r and half length hz about z.
inline double hitCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double hz,
                          double t_min) {
  double best = hitTube(o, d, r, hz, t_min);
  if (std::abs(d.z()) > 1e-300) {
    for (const double zc : {-hz, hz}) {
      const double t = (zc - o.z()) / d.z();
      if (t > t_min && t < best) {
        const double x = o.x() + t * d.x();
        const double y = o.y() + t * d.y();
        if (x * x + y * y <= r * r) best = t;
      }
    }
  }
  return best;
}

/// Capsule: segment z in [-hz, hz], radius r.
inline double hitCapsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double hz,
                         double t_min) {
  double best = hitTube(o, d, r, hz, t_min);
  best = std::min(best, hitSphere(o, d, r, t_min, Eigen::Vector3d(0, 0, hz)));
  best = std::min(best, hitSphere(o, d, r, t_min, Eigen::Vector3d(0, 0, -hz)));
  return best;
}

/// Half sizes used by the intersection routines, from Primitive::dims.
inline Eigen::Vector3d halfDims(const Primitive& p) {
  switch (p.shape) {
    case Shape::kRectangle:
      return Eigen::Vector3d(0.5 * p.dims.x(), 0.5 * p.dims.y(), 0.0);
    case Shape::kBox:
      return 0.5 * p.dims;
    case Shape::kSphere:
      return Eigen::Vector3d(p.dims.x(), p.dims.x(), p.dims.x());
    case Shape::kCylinder:
      return Eigen::Vector3d(p.dims.x(), p.dims.x(), 0.5 * p.dims.y());
    case Shape::kCapsule:
      return Eigen::Vector3d(p.dims.x(), p.dims.x(), 0.5 * p.dims.y() + p.dims.x());
  }
  return p.dims;
}

/// Ray against a primitive in its own frame; `h` from halfDims.
inline double hitShape(Shape shape, const Eigen::Vector3d& h, const Eigen::Vector3d& o,
                       const Eigen::Vector3d& d, double t_min) {
  switch (shape) {
    case Shape::kRectangle:
      return hitRectangle(o, d, h.x(), h.y(), t_min);
    case Shape::kBox:
      return hitBox(o, d, h, t_min);
    case Shape::kSphere:
      return hitSphere(o, d, h.x(), t_min);
    case Shape::kCylinder:
      return hitCylinder(o, d, h.x(), h.z(), t_min);
    case Shape::kCapsule:
      return hitCapsule(o, d, h.x(), h.z() - h.x(), t_min);
  }
  return kNoHit;
}

/// Outward normal and texture coordinates [m] at point p on the shape (shape frame). For a
/// rectangle the normal faces the side the ray came from (`d`), so both faces are lit.
inline void surfaceAt(Shape shape, const Eigen::Vector3d& h, const Eigen::Vector3d& p,
                      const Eigen::Vector3d& d, Eigen::Vector3d& normal, double& u, double& v) {
  switch (shape) {
    case Shape::kRectangle:
      normal = Eigen::Vector3d(0, 0, d.z() > 0.0 ? -1.0 : 1.0);
      u = p.x();
      v = p.y();
      return;
    case Shape::kBox: {
      // The face is the axis where the point is relatively closest to the half extent.
      int axis = 0;
      double best = -kNoHit;
      for (int i = 0; i < 3; ++i) {
        const double s = std::abs(p[i]) - h[i];
        if (s > best) {
          best = s;
          axis = i;
        }
      }
      normal = Eigen::Vector3d::Zero();
      normal[axis] = p[axis] >= 0.0 ? 1.0 : -1.0;
      const int a = (axis + 1) % 3;
      const int b = (axis + 2) % 3;
      u = p[a] + 3.0 * axis;  // offset faces so patterns do not line up across edges
      v = p[b];
      return;
    }
    case Shape::kSphere: {
      normal = p.normalized();
      const double r = h.x();
      u = std::atan2(p.y(), p.x()) * r;
      v = std::asin(std::clamp(normal.z(), -1.0, 1.0)) * r;
      return;
    }
    case Shape::kCylinder: {
      const double r = h.x();
      const double radial = std::hypot(p.x(), p.y());
      // The nearer of the cap plane and the side wall is the face that was hit.
      if (h.z() - std::abs(p.z()) < r - radial) {
        normal = Eigen::Vector3d(0, 0, p.z() > 0.0 ? 1.0 : -1.0);
        u = p.x();
        v = p.y();
      } else {
        normal = Eigen::Vector3d(p.x(), p.y(), 0.0) / std::max(radial, 1e-12);
        u = std::atan2(p.y(), p.x()) * r;
        v = p.z();
      }
      return;
    }
    case Shape::kCapsule: {
      const double hz = h.z() - h.x();
      const Eigen::Vector3d axis_point(0, 0, std::clamp(p.z(), -hz, hz));
      normal = (p - axis_point).normalized();
      u = std::atan2(p.y(), p.x()) * h.x();
      v = p.z();
      return;
    }
  }
}

}  // namespace laserbt::drivers::sim::detail
