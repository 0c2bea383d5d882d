#include "drivers/sim/camera_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "drivers/sim/geometry_detail.h"
#include "drivers/sim/patterns_detail.h"
#include "drivers/sim/random_detail.h"

namespace laserbt::drivers::sim {
namespace {

// Camera response to the 650 nm laser line: red, with some crosstalk into green and blue, so
// a bright enough spot clips all three channels (the near-white core of real spot images).
const Eigen::Vector3d kLaserRgb(1.0, 0.10, 0.08);
// Peak radiance of the beam centre on a white Lambertian surface at power 1, in units of the
// camera white level: far beyond saturation, as real spots are.
constexpr double kCoreGain = 700.0;
// Sideways scattering (the red halo), per unit Material::scattering.
constexpr double kHaloGain = 5.0;
constexpr double kHaloLength = 0.003;  // decay length of the halo on the surface [m]
// Lens bloom: what the optics spread from very bright pixels (two Gaussians, sigma in px).
constexpr double kBloomNear = 0.05;
constexpr double kBloomNearSigma = 2.2;
constexpr double kBloomFar = 0.015;
constexpr double kBloomFarSigma = 6.0;
constexpr float kOverexposureClip = 6.0f;  // radiance the optical blur still sees above white
constexpr float kBackground = 0.02f;       // radiance of rays that hit nothing (dark room)

// Small fast generator for per-pixel noise (xoshiro256**), seeded from the caller's rng once
// per frame, so a frame costs one draw of the caller's generator per stream.
class FastRng {
 public:
  explicit FastRng(std::uint64_t seed) {
    for (auto& s : s_) {
      seed += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      s = z ^ (z >> 31);
    }
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Standard normal, by table lookup: one 64-bit draw gives five samples.
  float gauss() {
    if (left_ == 0) {
      bits_ = next();
      left_ = 5;
    }
    const float g = gaussTable()[bits_ & 0xFFF];
    bits_ >>= 12;
    --left_;
    return g;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  // Inverse normal CDF at the 4096 cell centres (Acklam-free: bisection on erf, built once).
  static const std::array<float, 4096>& gaussTable() {
    static const std::array<float, 4096> table = [] {
      std::array<float, 4096> t{};
      for (std::size_t i = 0; i < t.size(); ++i) {
        const double p = (static_cast<double>(i) + 0.5) / t.size();
        double lo = -8.0, hi = 8.0;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi);
          (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
        }
        t[i] = static_cast<float>(0.5 * (lo + hi));
      }
      return t;
    }();
    return table;
  }
  std::array<std::uint64_t, 4> s_{};
  std::uint64_t bits_ = 0;
  int left_ = 0;
};

using detail::uniform01;

int poisson(std::mt19937_64& rng, double mean) {
  const double limit = std::exp(-mean);
  int k = 0;
  double p = uniform01(rng);
  while (p > limit && k < 1000) {
    ++k;
    p *= uniform01(rng);
  }
  return k;
}

// 3x3 times vector, written out: Eigen's generic product is not always inlined at -O2.
inline Eigen::Vector3d mul(const Eigen::Matrix3d& m, const Eigen::Vector3d& v) {
  return Eigen::Vector3d(m(0, 0) * v.x() + m(0, 1) * v.y() + m(0, 2) * v.z(),
                         m(1, 0) * v.x() + m(1, 1) * v.y() + m(1, 2) * v.z(),
                         m(2, 0) * v.x() + m(2, 1) * v.y() + m(2, 2) * v.z());
}

struct PreparedPrimitive {
  Shape shape = Shape::kBox;
  Eigen::Vector3d half;
  Eigen::Matrix3d R_ShapeCamera;  // camera-frame vectors to the shape frame
  Eigen::Vector3d o_Shape;        // camera origin in the shape frame
  Eigen::Matrix3d R_CameraShape;
  const Material* material = nullptr;
  const TextureImage* image = nullptr;
  Eigen::Vector2d image_extent;  // rectangle half sizes for image textures, else 0
  int x0 = 0;                    // screen rectangle that may show it (inclusive)
  int x1 = -1;
  int y0 = 0;
  int y1 = -1;
  bool emissive = false;
};

struct Window {
  int x0, y0, x1, y1;  // inclusive
  bool empty() const { return x1 < x0 || y1 < y0; }
};

}  // namespace

Eigen::Isometry3d CameraParams::referenceCameraPose() {
  return lookAt(Eigen::Vector3d(0.4, -0.9, 0.9), Eigen::Vector3d(0.45, 0.0, 0.0));
}

struct CameraRenderer::Impl {
  CameraParams params;
  SensorNoise noise;
  bool measure_contrast = false;  // setMeasureSpotContrast
  Eigen::Isometry3d X_CameraBase;
  double inv_fx = 1.0;
  double inv_fy = 1.0;

  std::vector<float> zbuf;      // camera z of the visible surface [m], +inf where nothing
  std::vector<int> ids;         // index into prepared, -1 where nothing
  std::vector<float> radiance;  // linear RGB, 3 per pixel
  std::vector<float> scratch;
  std::vector<float> unlit;  // radiance before the spot was drawn (for SpotLabel::contrast)
  ColorImage unlit_color;    // the frame without the spot, same noise

  // Largest rise in any channel from `without` to `with` inside `win` grown by `margin` [levels].
  double largestRise(const ColorImage& with, const ColorImage& without, Window win,
                     int margin) const {
    const int W = width();
    const int x0 = std::max(0, win.x0 - margin), x1 = std::min(W - 1, win.x1 + margin);
    const int y0 = std::max(0, win.y0 - margin), y1 = std::min(height() - 1, win.y1 + margin);
    int rise = 0;
    for (int y = y0; y <= y1; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * W * 3;
      for (std::size_t i = row + 3 * static_cast<std::size_t>(x0);
           i < row + 3 * static_cast<std::size_t>(x1 + 1); ++i) {
        rise = std::max(rise, static_cast<int>(with.bgr[i]) - static_cast<int>(without.bgr[i]));
      }
    }
    return rise;
  }
  std::vector<PreparedPrimitive> prepared;   // primitives that may show in the image
  std::vector<PreparedPrimitive> occluders;  // all primitives, for rays toward the laser
  std::vector<float> bloom_src;
  std::vector<float> bloom_tmp;
  std::vector<std::uint8_t> invalid;
  std::array<float, 4097> encode{};  // linear [0, 1] in 4096 steps to sRGB levels 0..255

  Impl(const CameraParams& p, const SensorNoise& n) : params(p), noise(n) {
    const CameraIntrinsics& k = params.intrinsics;
    if (k.width <= 0 || k.height <= 0 || !(k.fx > 0.0) || !(k.fy > 0.0)) {
      std::ostringstream msg;
      msg << "CameraRenderer: image size " << k.width << "x" << k.height << " and focal lengths "
          << k.fx << ", " << k.fy << " must be positive";
      throw std::invalid_argument(msg.str());
    }
    if (!(params.min_depth >= 0.0) || !(params.min_depth < params.max_depth)) {
      std::ostringstream msg;
      msg << "CameraRenderer: need 0 <= min_depth < max_depth, got min_depth " << params.min_depth
          << " m, max_depth " << params.max_depth << " m";
      throw std::invalid_argument(msg.str());
    }
    X_CameraBase = params.X_BaseCamera.inverse();
    inv_fx = 1.0 / k.fx;
    inv_fy = 1.0 / k.fy;
    const std::size_t n_px = static_cast<std::size_t>(k.width) * k.height;
    zbuf.resize(n_px);
    ids.resize(n_px);
    radiance.resize(3 * n_px);
    scratch.resize(3 * n_px);
    invalid.resize(n_px);
    for (std::size_t i = 0; i < encode.size(); ++i) {
      const double c = static_cast<double>(i) / 4096.0;
      const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
      encode[i] = static_cast<float>(std::clamp(s, 0.0, 1.0) * 255.0);
    }
  }

  int width() const { return params.intrinsics.width; }
  int height() const { return params.intrinsics.height; }

  // Ray through pixel coordinates (px, py) in the optical frame, scaled to z = 1, so that the
  // ray parameter of a hit is its depth.
  Eigen::Vector3d rayDir(double px, double py) const {
    const CameraIntrinsics& k = params.intrinsics;
    return Eigen::Vector3d((px - k.cx) * inv_fx, (py - k.cy) * inv_fy, 1.0);
  }

  void prepare(const Scene& scene) {
    prepared.clear();
    prepared.reserve(scene.primitives.size());
    occluders.clear();
    occluders.reserve(scene.primitives.size());
    const CameraIntrinsics& k = params.intrinsics;
    for (const Primitive& p : scene.primitives) {
      PreparedPrimitive pp;
      pp.shape = p.shape;
      pp.half = detail::halfDims(p);
      const Eigen::Isometry3d X_CameraShape = X_CameraBase * p.X_BaseShape;
      pp.R_CameraShape = X_CameraShape.linear();
      pp.R_ShapeCamera = pp.R_CameraShape.transpose();
      pp.o_Shape = -(pp.R_ShapeCamera * X_CameraShape.translation());
      pp.material = &p.material;
      pp.image = nullptr;
      pp.image_extent = Eigen::Vector2d::Zero();
      if (p.material.pattern == Pattern::kImage) {
        if (p.material.image < 0 || p.material.image >= static_cast<int>(scene.images.size())) {
          std::ostringstream msg;
          msg << "CameraRenderer: material image index " << p.material.image
              << " is not in the scene's " << scene.images.size() << " images";
          throw std::invalid_argument(msg.str());
        }
        pp.image = &scene.images[static_cast<std::size_t>(p.material.image)];
        if (p.shape == Shape::kRectangle) pp.image_extent = pp.half.head<2>();
      }
      pp.emissive = p.material.emission.maxCoeff() > 0.0;
      occluders.push_back(pp);  // an object out of view may still shade the spot
      // Screen rectangle from the corners of the shape's bounding box.
      bool behind = false;
      double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner((c & 1 ? 1 : -1) * pp.half.x(), (c & 2 ? 1 : -1) * pp.half.y(),
                                     (c & 4 ? 1 : -1) * pp.half.z());
        const Eigen::Vector3d q = X_CameraShape * corner;
        if (q.z() < 1e-3) {
          behind = true;
          break;
        }
        const double u = k.fx * q.x() / q.z() + k.cx;
        const double v = k.fy * q.y() / q.z() + k.cy;
        xmin = std::min(xmin, u);
        xmax = std::max(xmax, u);
        ymin = std::min(ymin, v);
        ymax = std::max(ymax, v);
      }
      if (behind) {
        // Check whether it is wholly behind: then skip it, else cover the whole image.
        bool all_behind = true;
        for (int c = 0; c < 8 && all_behind; ++c) {
          const Eigen::Vector3d corner((c & 1 ? 1 : -1) * pp.half.x(),
                                       (c & 2 ? 1 : -1) * pp.half.y(),
                                       (c & 4 ? 1 : -1) * pp.half.z());
          all_behind = (X_CameraShape * corner).z() <= 0.0;
        }
        if (all_behind) continue;
        pp.x0 = 0;
        pp.y0 = 0;
        pp.x1 = width() - 1;
        pp.y1 = height() - 1;
      } else {
        pp.x0 = std::max(0, static_cast<int>(std::floor(xmin)) - 1);
        pp.y0 = std::max(0, static_cast<int>(std::floor(ymin)) - 1);
        pp.x1 = std::min(width() - 1, static_cast<int>(std::ceil(xmax)) + 1);
        pp.y1 = std::min(height() - 1, static_cast<int>(std::ceil(ymax)) + 1);
        if (pp.x1 < pp.x0 || pp.y1 < pp.y0) continue;
      }
      prepared.push_back(pp);
    }
  }

  // Pass 1: nearest surface per pixel, primitive by primitive over its screen rectangle.
  void castPrimary() {
    std::fill(zbuf.begin(), zbuf.end(), std::numeric_limits<float>::infinity());
    std::fill(ids.begin(), ids.end(), -1);
    for (std::size_t i = 0; i < prepared.size(); ++i) {
      switch (prepared[i].shape) {
        case Shape::kRectangle:
          castOne<Shape::kRectangle>(i);
          break;
        case Shape::kBox:
          castOne<Shape::kBox>(i);
          break;
        case Shape::kSphere:
          castOne<Shape::kSphere>(i);
          break;
        case Shape::kCylinder:
          castOne<Shape::kCylinder>(i);
          break;
        case Shape::kCapsule:
          castOne<Shape::kCapsule>(i);
          break;
      }
    }
  }

  // One primitive over its screen rectangle; the shape is a template argument so that the
  // intersection test is inlined into the pixel loop.
  template <Shape S>
  void castOne(std::size_t i) {
    const PreparedPrimitive& pp = prepared[i];
    const Eigen::Vector3d du = pp.R_ShapeCamera.col(0) * inv_fx;
    const Eigen::Vector3d& h = pp.half;
    const Eigen::Vector3d& o = pp.o_Shape;
    for (int y = pp.y0; y <= pp.y1; ++y) {
      Eigen::Vector3d d = mul(pp.R_ShapeCamera, rayDir(pp.x0, y));
      std::size_t idx = static_cast<std::size_t>(y) * width() + pp.x0;
      for (int x = pp.x0; x <= pp.x1; ++x, ++idx, d += du) {
        double t;
        if constexpr (S == Shape::kRectangle) {
          t = detail::hitRectangle(o, d, h.x(), h.y(), 1e-6);
        } else if constexpr (S == Shape::kBox) {
          t = detail::hitBox(o, d, h, 1e-6);
        } else if constexpr (S == Shape::kSphere) {
          t = detail::hitSphere(o, d, h.x(), 1e-6);
        } else if constexpr (S == Shape::kCylinder) {
          t = detail::hitCylinder(o, d, h.x(), h.z(), 1e-6);
        } else {
          t = detail::hitCapsule(o, d, h.x(), h.z() - h.x(), 1e-6);
        }
        if (t < zbuf[idx]) {
          zbuf[idx] = static_cast<float>(t);
          ids[idx] = static_cast<int>(i);
        }
      }
    }
  }

  struct SurfacePoint {
    Eigen::Vector3d p;  // camera frame [m]
    Eigen::Vector3d n;  // camera frame, unit, facing the camera side it was seen from
    Eigen::Vector3d albedo;
  };

  SurfacePoint surfaceAtPixel(int x, int y) const {
    const std::size_t idx = static_cast<std::size_t>(y) * width() + x;
    const PreparedPrimitive& pp = prepared[static_cast<std::size_t>(ids[idx])];
    const Eigen::Vector3d d = rayDir(x, y);
    SurfacePoint s;
    s.p = d * static_cast<double>(zbuf[idx]);
    const Eigen::Vector3d p_s = mul(pp.R_ShapeCamera, s.p) + pp.o_Shape;
    double u = 0.0;
    double v = 0.0;
    if (pp.shape == Shape::kRectangle) {
      // The common case (floor, table, walls, paper): the normal faces the camera side.
      const double dz = pp.R_ShapeCamera.row(2).dot(d);
      s.n = pp.R_CameraShape.col(2) * (dz > 0.0 ? -1.0 : 1.0);
      u = p_s.x();
      v = p_s.y();
    } else {
      Eigen::Vector3d n_s = Eigen::Vector3d::UnitZ();
      detail::surfaceAt(pp.shape, pp.half, p_s, mul(pp.R_ShapeCamera, d), n_s, u, v);
      s.n = mul(pp.R_CameraShape, n_s);
    }
    if (pp.material->pattern == Pattern::kPlain) {
      s.albedo = pp.material->color;
    } else if (pp.material->pattern == Pattern::kImage && pp.shape == Shape::kRectangle) {
      s.albedo = pp.material->color.cwiseProduct(printedAt(pp, x, y));
    } else {
      const double cos_view = std::abs(s.n.dot(d)) / d.norm();
      const double footprint = s.p.z() / params.intrinsics.fx / std::max(cos_view, 0.2);
      s.albedo = detail::patternColor(*pp.material, pp.image, u, v, footprint, pp.image_extent);
    }
    return s;
  }

  // A printed image over the pixel's area (4 samples, averaged as sRGB levels so that an
  // edge's coverage maps linearly to the output level), in linear reflectance.
  Eigen::Vector3d printedAt(const PreparedPrimitive& pp, int x, int y) const {
    Eigen::Vector3d srgb = Eigen::Vector3d::Zero();
    const Eigen::Vector2d& ext = pp.image_extent;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d d =
          mul(pp.R_ShapeCamera, rayDir(x + ((k & 1) ? 0.25 : -0.25), y + ((k & 2) ? 0.25 : -0.25)));
      const double t = std::abs(d.z()) > 1e-12 ? -pp.o_Shape.z() / d.z() : 0.0;
      const double u = pp.o_Shape.x() + t * d.x();
      const double v = pp.o_Shape.y() + t * d.y();
      srgb += detail::sampleImageSrgb(*pp.image, (u + ext.x()) / (2.0 * ext.x()),
                                      (ext.y() - v) / (2.0 * ext.y()));
    }
    // Back to linear through the 8-bit table, interpolated between levels.
    const auto& lut = detail::srgbToLinearTable();
    for (int c = 0; c < 3; ++c) {
      const double level = std::clamp(srgb[c] * (255.0 / 4.0), 0.0, 255.0);
      const int i = std::min(static_cast<int>(level), 254);
      const double f = level - i;
      srgb[c] =
          lut[static_cast<std::size_t>(i)] * (1.0 - f) + lut[static_cast<std::size_t>(i + 1)] * f;
    }
    return srgb;
  }

  // Pass 2: Lambert + Phong under ambient and key light, plus emission.
  void shade(const Scene& scene) {
    const Lighting& light = scene.lighting;
    const Eigen::Vector3d key_C = X_CameraBase * light.key_position;
    const bool rows = !light.row_gain.empty();
    for (int y = 0; y < height(); ++y) {
      const double row = rows ? light.row_gain[static_cast<std::size_t>(y)] : 1.0;
      for (int x = 0; x < width(); ++x) {
        const std::size_t idx = static_cast<std::size_t>(y) * width() + x;
        float* out = &radiance[3 * idx];
        if (ids[idx] < 0) {
          out[0] = out[1] = out[2] = static_cast<float>(row * kBackground);
          continue;
        }
        const Material& m = *prepared[static_cast<std::size_t>(ids[idx])].material;
        const SurfacePoint s = surfaceAtPixel(x, y);
        const Eigen::Vector3d l = (key_C - s.p).normalized();
        const double ndl = std::max(0.0, s.n.dot(l));
        Eigen::Vector3d c = s.albedo.cwiseProduct(light.ambient + light.key * ndl);
        if (m.specular > 0.0 && ndl > 0.0) {
          const Eigen::Vector3d r = 2.0 * s.n.dot(l) * s.n - l;
          const double rv = -r.dot(s.p) / s.p.norm();
          // rv^shininess < 1e-3 below this: skip the pow for most pixels.
          if (rv > 1.0 - 7.0 / m.shininess) {
            c += light.key * (m.specular * std::pow(rv, m.shininess));
          }
        }
        if (rows) c *= row;
        c += m.emission;
        out[0] = static_cast<float>(c.x());
        out[1] = static_cast<float>(c.y());
        out[2] = static_cast<float>(c.z());
      }
    }
  }

  bool occludedTowards(const Eigen::Vector3d& from_C, const Eigen::Vector3d& to_C) const {
    const Eigen::Vector3d d = to_C - from_C;
    for (const PreparedPrimitive& pp : occluders) {
      const Eigen::Vector3d o_s = pp.R_ShapeCamera * from_C + pp.o_Shape;
      const Eigen::Vector3d d_s = pp.R_ShapeCamera * d;
      const double t = detail::hitShape(pp.shape, pp.half, o_s, d_s, 1e-5 / d.norm());
      if (t < 1.0) return true;
    }
    return false;
  }

  // Pass 3: the laser. Returns the window it touched (for bloom).
  Window drawSpot(const LaserSpot& spot) {
    const CameraIntrinsics& k = params.intrinsics;
    const Eigen::Vector3d P = X_CameraBase * spot.point;
    const Eigen::Vector3d E = X_CameraBase * spot.emitter;
    const Eigen::Vector3d blur = X_CameraBase.linear() * spot.blur;
    Window win{0, 0, -1, -1};
    if (P.z() <= 1e-3) return win;
    const double w = std::max(spot.beam_radius, 1e-5);
    const double px_per_m = k.fx / P.z();
    const int samples =
        std::clamp(static_cast<int>(std::ceil(blur.norm() * px_per_m / 0.75)) + 1, 1, 64);
    std::vector<Eigen::Vector3d> centers(static_cast<std::size_t>(samples));
    std::vector<Eigen::Vector3d> beams(static_cast<std::size_t>(samples));
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    for (int s = 0; s < samples; ++s) {
      const double f = samples == 1 ? 0.0 : static_cast<double>(s) / (samples - 1) - 0.5;
      centers[static_cast<std::size_t>(s)] = P + f * blur;
      beams[static_cast<std::size_t>(s)] = (centers[static_cast<std::size_t>(s)] - E).normalized();
      const Eigen::Vector3d& c = centers[static_cast<std::size_t>(s)];
      if (c.z() <= 1e-3) continue;
      const double u = k.fx * c.x() / c.z() + k.cx;
      const double v = k.fy * c.y() / c.z() + k.cy;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
    if (umin > umax) return win;
    // Window: the halo reach of the most scattering material, elongated up to 1 / 0.3 on
    // surfaces seen at a grazing angle.
    const double reach = std::max(7.0 * kHaloLength * 1.5, 4.0 * w) * px_per_m / 0.3 + 2.0;
    const double r = std::min(reach, 120.0);
    win.x0 = std::max(0, static_cast<int>(std::floor(umin - r)));
    win.y0 = std::max(0, static_cast<int>(std::floor(vmin - r)));
    win.x1 = std::min(width() - 1, static_cast<int>(std::ceil(umax + r)));
    win.y1 = std::min(height() - 1, static_cast<int>(std::ceil(vmax + r)));
    if (win.empty()) return win;

    const Eigen::Vector3d b_mid = (P - E).normalized();
    const Eigen::Vector3d blur_perp = blur - blur.dot(b_mid) * b_mid;
    const double blur_perp2 = blur_perp.squaredNorm();
    const double power = spot.power / samples;
    const int halo_stride = samples > 8 ? 2 : 1;
    constexpr int kSub = 3;  // 3x3 samples per pixel: the core is only a few pixels wide
    for (int y = win.y0; y <= win.y1; ++y) {
      for (int x = win.x0; x <= win.x1; ++x) {
        const std::size_t idx = static_cast<std::size_t>(y) * width() + x;
        if (ids[idx] < 0) continue;
        const Material& m = *prepared[static_cast<std::size_t>(ids[idx])].material;
        // Quick reject before any shading: distance of the surface point from the swept beam
        // (the beam axes are parallel to within blur / range, so they form a strip).
        const Eigen::Vector3d a = rayDir(x, y) * static_cast<double>(zbuf[idx]) - P;
        const Eigen::Vector3d a_perp = a - a.dot(b_mid) * b_mid;
        const double f =
            blur_perp2 > 0.0 ? std::clamp(a_perp.dot(blur_perp) / blur_perp2, -0.5, 0.5) : 0.0;
        const double halo_len = kHaloLength * std::max(m.scattering, 0.05);
        const double reject = std::max(7.0 * halo_len, 4.0 * w) + 2.0 / px_per_m;
        if ((a_perp - f * blur_perp).squaredNorm() > reject * reject) continue;
        const SurfacePoint sp = surfaceAtPixel(x, y);
        if (occludedTowards(sp.p + sp.n * 1e-4, E)) continue;
        const double halo_reach2 = (7.0 * halo_len) * (7.0 * halo_len);  // exp(-7) = 9e-4
        const double core_reach2 = 6.0 * w * w;  // exp(-12): 6e-6 of the peak
        const double plane_d = sp.p.dot(sp.n);
        const Eigen::Vector3d view = -sp.p.normalized();
        // The smooth halo needs one sample per pixel; pixels near the core get kSub x kSub.
        const double core_px = std::sqrt(core_reach2) + 1.5 / px_per_m;
        const int sub = (a_perp - f * blur_perp).squaredNorm() < core_px * core_px ? kSub : 1;
        double core_sum = 0.0;
        double halo_sum = 0.0;
        double spec_sum = 0.0;
        for (int sy = 0; sy < sub; ++sy) {
          for (int sx = 0; sx < sub; ++sx) {
            const Eigen::Vector3d d =
                rayDir(x + (sx + 0.5) / sub - 0.5, y + (sy + 0.5) / sub - 0.5);
            const double dn = d.dot(sp.n);
            if (std::abs(dn) < 1e-9) continue;
            const Eigen::Vector3d q = d * (plane_d / dn);
            for (int s = 0; s < samples; ++s) {
              const Eigen::Vector3d& b = beams[static_cast<std::size_t>(s)];
              const double cos_in = -b.dot(sp.n);
              if (cos_in <= 0.0) continue;
              const Eigen::Vector3d rel = q - centers[static_cast<std::size_t>(s)];
              const double along = rel.dot(b);
              const double r2 = std::max(0.0, rel.squaredNorm() - along * along);
              if (r2 > halo_reach2) continue;  // negligible: skip the exps
              // The halo is smooth over the sample spacing: every halo_stride-th sample, weighted.
              if (s % halo_stride == 0) {
                halo_sum += halo_stride * cos_in * std::exp(-std::sqrt(r2) / halo_len);
              }
              if (r2 > core_reach2) continue;
              const double core = std::exp(-2.0 * r2 / (w * w));
              core_sum += cos_in * core;
              if (m.specular > 0.0) {
                const Eigen::Vector3d refl = b - 2.0 * b.dot(sp.n) * sp.n;
                spec_sum += core * std::pow(std::max(0.0, refl.dot(view)), m.shininess);
              }
            }
          }
        }
        const double norm = power / (sub * sub);
        const double red = sp.albedo.x();
        const double diffuse =
            norm * (kCoreGain * red * core_sum + kHaloGain * m.scattering * red * halo_sum);
        const double glare = norm * kCoreGain * m.specular * spec_sum;
        float* out = &radiance[3 * idx];
        for (int c = 0; c < 3; ++c) {
          out[c] += static_cast<float>((diffuse + glare) * kLaserRgb[c]);
        }
      }
    }
    return win;
  }

  // Lens bloom: spreads the light above the white level found in `win` (grown by `margin`)
  // with two Gaussians. Separable, and each pass only reads the rows/columns that hold
  // bright pixels, so a small bright source costs little.
  void bloom(Window win, int margin) {
    const int W = width();
    win.x0 = std::max(0, win.x0 - margin);
    win.y0 = std::max(0, win.y0 - margin);
    win.x1 = std::min(W - 1, win.x1 + margin);
    win.y1 = std::min(height() - 1, win.y1 + margin);
    if (win.empty()) return;
    Window bright{win.x1 + 1, win.y1 + 1, win.x0 - 1, win.y0 - 1};
    for (int y = win.y0; y <= win.y1; ++y) {
      for (int x = win.x0; x <= win.x1; ++x) {
        const float* in = &radiance[3 * (static_cast<std::size_t>(y) * W + x)];
        if (in[0] > 1.0f || in[1] > 1.0f || in[2] > 1.0f) {
          bright.x0 = std::min(bright.x0, x);
          bright.y0 = std::min(bright.y0, y);
          bright.x1 = std::max(bright.x1, x);
          bright.y1 = std::max(bright.y1, y);
        }
      }
    }
    if (bright.empty()) return;
    const int reach = static_cast<int>(std::ceil(3.0 * kBloomFarSigma));
    const Window out{std::max(0, bright.x0 - reach), std::max(0, bright.y0 - reach),
                     std::min(W - 1, bright.x1 + reach), std::min(height() - 1, bright.y1 + reach)};
    const int bw = bright.x1 - bright.x0 + 1;
    const int bh = bright.y1 - bright.y0 + 1;
    const int ow = out.x1 - out.x0 + 1;
    const int oh = out.y1 - out.y0 + 1;
    // Excess over the white level, over the bright rectangle only.
    bloom_src.assign(static_cast<std::size_t>(3 * bw * bh), 0.0f);
    for (int y = 0; y < bh; ++y) {
      for (int x = 0; x < bw; ++x) {
        const float* in =
            &radiance[3 * (static_cast<std::size_t>(y + bright.y0) * W + x + bright.x0)];
        for (int c = 0; c < 3; ++c) {
          bloom_src[3 * (static_cast<std::size_t>(y) * bw + x) + c] = std::max(0.0f, in[c] - 1.0f);
        }
      }
    }
    std::vector<float> add(static_cast<std::size_t>(3 * ow * oh), 0.0f);
    for (const auto& [gain, sigma] :
         {std::pair{kBloomNear, kBloomNearSigma}, std::pair{kBloomFar, kBloomFarSigma}}) {
      const int rad = static_cast<int>(std::ceil(3.0 * sigma));
      std::vector<float> kernel(static_cast<std::size_t>(2 * rad + 1));
      double sum = 0.0;
      for (int i = -rad; i <= rad; ++i) {
        kernel[static_cast<std::size_t>(i + rad)] =
            static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
        sum += kernel[static_cast<std::size_t>(i + rad)];
      }
      for (float& kv : kernel) kv = static_cast<float>(kv / sum);
      // Horizontal: bright rows x output columns.
      bloom_tmp.assign(static_cast<std::size_t>(3 * ow * bh), 0.0f);
      for (int y = 0; y < bh; ++y) {
        for (int x = 0; x < ow; ++x) {
          const int gx = x + out.x0;
          const int lo = std::max(bright.x0, gx - rad);
          const int hi = std::min(bright.x1, gx + rad);
          float* dst = &bloom_tmp[3 * (static_cast<std::size_t>(y) * ow + x)];
          for (int sx = lo; sx <= hi; ++sx) {
            const float k = kernel[static_cast<std::size_t>(sx - gx + rad)];
            const float* e = &bloom_src[3 * (static_cast<std::size_t>(y) * bw + sx - bright.x0)];
            dst[0] += k * e[0];
            dst[1] += k * e[1];
            dst[2] += k * e[2];
          }
        }
      }
      // Vertical: output rows from the bright rows.
      for (int y = 0; y < oh; ++y) {
        const int gy = y + out.y0;
        const int lo = std::max(bright.y0, gy - rad);
        const int hi = std::min(bright.y1, gy + rad);
        for (int sy = lo; sy <= hi; ++sy) {
          const float k =
              static_cast<float>(gain) * kernel[static_cast<std::size_t>(sy - gy + rad)];
          const float* src = &bloom_tmp[3 * static_cast<std::size_t>(sy - bright.y0) * ow];
          float* dst = &add[3 * static_cast<std::size_t>(y) * ow];
          for (int i = 0; i < 3 * ow; ++i) dst[i] += k * src[i];
        }
      }
    }
    for (int y = 0; y < oh; ++y) {
      float* dst = &radiance[3 * (static_cast<std::size_t>(y + out.y0) * W + out.x0)];
      const float* src = &add[3 * static_cast<std::size_t>(y) * ow];
      for (int i = 0; i < 3 * ow; ++i) dst[i] += src[i];
    }
  }

  // Pass 4: gain, sRGB, optics (a [1 2 1] x [1 2 1] blur), noise, 8-bit BGR.
  void toColor(const Scene& scene, FastRng& rng, ColorImage& out) {
    const int W = width();
    const int H = height();
    out.width = W;
    out.height = H;
    out.bgr.resize(static_cast<std::size_t>(3 * W * H));
    // Gain and sRGB encoding first, so that the blur below mixes encoded levels: a step edge
    // then stays where it is (blurring linear light and encoding afterwards would move dark-
    // light edges into the dark side by a fraction of a pixel, enough to bias calibration).
    const float gain = static_cast<float>(scene.lighting.exposure);
    const std::size_t n = radiance.size();
    // Above the white level the level keeps growing (up to 6x) so that the optics spread an
    // over-exposed pixel, and a one-pixel spot core still clips its neighbours, as in a real
    // camera; the final clip to 255 comes after the blur.
    for (std::size_t i = 0; i < n; ++i) {
      const float v = std::max(radiance[i] * gain, 0.0f);
      scratch[i] = v <= 1.0f ? encode[static_cast<std::size_t>(v * 4096.0f)]
                             : 255.0f * std::min(v, kOverexposureClip);
    }
    // [1 2 1] / 4 along rows (flat loops over interleaved RGB: neighbours are 3 floats away).
    const int row_len = 3 * W;
    for (int y = 0; y < H; ++y) {
      const float* row = &scratch[static_cast<std::size_t>(y) * row_len];
      float* dst = &radiance[static_cast<std::size_t>(y) * row_len];
      for (int i = 0; i < 3; ++i) {
        dst[i] = 0.75f * row[i] + 0.25f * row[i + 3];
        dst[row_len - 3 + i] = 0.75f * row[row_len - 3 + i] + 0.25f * row[row_len - 6 + i];
      }
      for (int i = 3; i < row_len - 3; ++i) {
        dst[i] = 0.25f * row[i - 3] + 0.5f * row[i] + 0.25f * row[i + 3];
      }
    }
    const bool noisy = noise.enabled && noise.color_noise_sigma > 0.0;
    const float sigma = static_cast<float>(noise.color_noise_sigma *
                                           std::sqrt(std::max(scene.lighting.exposure, 0.0)));
    std::vector<float>& line = bloom_tmp;
    line.resize(static_cast<std::size_t>(row_len));
    for (int y = 0; y < H; ++y) {
      const float* up = &radiance[static_cast<std::size_t>(std::max(0, y - 1)) * row_len];
      const float* mid = &radiance[static_cast<std::size_t>(y) * row_len];
      const float* dn = &radiance[static_cast<std::size_t>(std::min(H - 1, y + 1)) * row_len];
      for (int i = 0; i < row_len; ++i)
        line[static_cast<std::size_t>(i)] = 0.25f * up[i] + 0.5f * mid[i] + 0.25f * dn[i];
      if (noisy) {
        for (int i = 0; i < row_len; ++i) line[static_cast<std::size_t>(i)] += sigma * rng.gauss();
      }
      std::uint8_t* dst = &out.bgr[static_cast<std::size_t>(y) * row_len];
      for (int x = 0; x < W; ++x) {
        for (int c = 0; c < 3; ++c) {
          dst[3 * x + (2 - c)] = static_cast<std::uint8_t>(
              std::clamp(line[static_cast<std::size_t>(3 * x + c)] + 0.5f, 0.0f, 255.0f));
        }
      }
    }
  }

  // Grows the invalid mask by `radius` pixels (square neighbourhood), rows then columns.
  void dilate(int radius) {
    if (radius <= 0) return;
    const int W = width();
    const int H = height();
    std::vector<std::uint8_t> tmp(invalid.size(), 0);
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        if (!invalid[static_cast<std::size_t>(y) * W + x]) continue;
        for (int xx = std::max(0, x - radius); xx <= std::min(W - 1, x + radius); ++xx) {
          tmp[static_cast<std::size_t>(y) * W + xx] = 1;
        }
      }
    }
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        if (!tmp[static_cast<std::size_t>(y) * W + x]) continue;
        for (int yy = std::max(0, y - radius); yy <= std::min(H - 1, y + radius); ++yy) {
          invalid[static_cast<std::size_t>(yy) * W + x] = 1;
        }
      }
    }
  }

  void stampHole(double cx, double cy, double radius) {
    const int x0 = std::max(0, static_cast<int>(std::floor(cx - radius)));
    const int x1 = std::min(width() - 1, static_cast<int>(std::ceil(cx + radius)));
    const int y0 = std::max(0, static_cast<int>(std::floor(cy - radius)));
    const int y1 = std::min(height() - 1, static_cast<int>(std::ceil(cy + radius)));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double dx = x - cx;
        const double dy = y - cy;
        if (dx * dx + dy * dy <= radius * radius) {
          invalid[static_cast<std::size_t>(y) * width() + x] = 1;
        }
      }
    }
  }

  // Depth: true z, invalid at edges and in holes, noise growing with z^2, millimetres.
  void toDepth(std::mt19937_64& rng, FastRng& fast, const SpotLabel& label, DepthImage& out) {
    const int W = width();
    const int H = height();
    out.width = W;
    out.height = H;
    out.mm.resize(static_cast<std::size_t>(W * H));
    std::fill(invalid.begin(), invalid.end(), std::uint8_t{0});
    const auto zAt = [&](int x, int y) {
      const std::size_t idx = static_cast<std::size_t>(y) * W + x;
      return ids[idx] < 0 ? std::numeric_limits<float>::infinity() : zbuf[idx];
    };
    if (noise.enabled && noise.edge_relative_jump > 0.0) {
      const float rel = static_cast<float>(noise.edge_relative_jump);
      const auto step = [&](float a, float b) {
        return std::isinf(a) != std::isinf(b) || std::abs(a - b) > rel * std::min(a, b);
      };
      for (int y = 0; y < H; ++y) {
        for (int x = 0; x < W; ++x) {
          const float z = zAt(x, y);
          const std::size_t idx = static_cast<std::size_t>(y) * W + x;
          if (x + 1 < W && step(z, zAt(x + 1, y))) invalid[idx] = invalid[idx + 1] = 1;
          if (y + 1 < H && step(z, zAt(x, y + 1))) invalid[idx] = invalid[idx + W] = 1;
        }
      }
      dilate(std::max(0, noise.edge_invalid_width - 1));
    }
    if (noise.enabled) {
      const int blobs = poisson(rng, std::max(0.0, noise.hole_blobs_mean));
      for (int b = 0; b < blobs; ++b) {
        const double cx = uniform01(rng) * W;
        const double cy = uniform01(rng) * H;
        const double r =
            noise.hole_radius_min +
            uniform01(rng) * std::max(0.0, noise.hole_radius_max - noise.hole_radius_min);
        stampHole(cx, cy, r);
      }
      if (label.visible && uniform01(rng) < noise.spot_hole_probability) {
        const double r =
            noise.hole_radius_min +
            uniform01(rng) * std::max(0.0, noise.hole_radius_max - noise.hole_radius_min);
        const double angle = 2.0 * M_PI * uniform01(rng);
        const double off = uniform01(rng) * r;  // the hole always covers the spot centre
        stampHole(label.x + off * std::cos(angle), label.y + off * std::sin(angle), r);
      }
    }
    const double min_z = params.min_depth;
    const double max_z = params.max_depth;
    for (std::size_t i = 0; i < out.mm.size(); ++i) {
      const double z = zbuf[i];
      if (ids[i] < 0 || invalid[i] || z < min_z || z > max_z) {
        out.mm[i] = 0;
        continue;
      }
      double zn = z;
      if (noise.enabled) {
        const double sigma = noise.depth_sigma_constant + noise.depth_sigma_quadratic * z * z;
        zn += sigma * fast.gauss();
      }
      out.mm[i] = static_cast<std::uint16_t>(std::clamp(zn * 1000.0 + 0.5, 0.0, 65535.0));
    }
  }

  SpotLabel labelFor(const LaserSpot& spot) const {
    SpotLabel label;
    const CameraIntrinsics& k = params.intrinsics;
    label.point_camera = X_CameraBase * spot.point;
    const Eigen::Vector3d& P = label.point_camera;
    label.depth = P.z();
    if (P.z() <= 1e-3) return label;
    label.x = k.fx * P.x() / P.z() + k.cx;
    label.y = k.fy * P.y() / P.z() + k.cy;
    if (label.x < -0.5 || label.y < -0.5 || label.x > k.width - 0.5 || label.y > k.height - 0.5) {
      return label;
    }
    // Hidden when something lies on the camera ray more than 5 mm before the spot point.
    double nearest = P.norm();
    for (const PreparedPrimitive& pp : prepared) {
      const double t = detail::hitShape(pp.shape, pp.half, pp.o_Shape, pp.R_ShapeCamera * P, 1e-6);
      nearest = std::min(nearest, t * P.norm());
    }
    label.visible = nearest >= P.norm() - 0.005;
    return label;
  }
};

CameraRenderer::CameraRenderer(const CameraParams& params, const SensorNoise& noise)
    : impl_(std::make_unique<Impl>(params, noise)) {}
CameraRenderer::~CameraRenderer() = default;
CameraRenderer::CameraRenderer(CameraRenderer&&) noexcept = default;
CameraRenderer& CameraRenderer::operator=(CameraRenderer&&) noexcept = default;

const CameraParams& CameraRenderer::params() const { return impl_->params; }
const SensorNoise& CameraRenderer::noise() const { return impl_->noise; }

void CameraRenderer::setMeasureSpotContrast(bool on) { impl_->measure_contrast = on; }

void CameraRenderer::setPose(const Eigen::Isometry3d& X_BaseCamera) {
  impl_->params.X_BaseCamera = X_BaseCamera;
  impl_->X_CameraBase = X_BaseCamera.inverse();
}

RenderedFrame CameraRenderer::render(const Scene& scene, const std::optional<LaserSpot>& spot,
                                     std::mt19937_64& rng) {
  RenderedFrame out;
  render(scene, spot, rng, out);
  return out;
}

void CameraRenderer::render(const Scene& scene, const std::optional<LaserSpot>& spot,
                            std::mt19937_64& rng, RenderedFrame& out) {
  Impl& im = *impl_;
  const std::vector<double>& rows = scene.lighting.row_gain;
  if (!rows.empty() &&
      (rows.size() != static_cast<std::size_t>(im.height()) ||
       !std::all_of(rows.begin(), rows.end(), [](double g) { return g >= 0.0; }))) {
    std::ostringstream msg;
    msg << "CameraRenderer: Lighting::row_gain needs one gain >= 0 per image row (" << im.height()
        << "), got " << rows.size() << " entries";
    if (rows.size() == static_cast<std::size_t>(im.height())) msg << ", one of them negative or NaN";
    throw std::invalid_argument(msg.str());
  }
  // Fixed draw order from the caller's generator: colour stream, depth stream, then holes.
  FastRng color_rng(rng());
  FastRng depth_rng(rng());
  im.prepare(scene);
  im.castPrimary();
  im.shade(scene);
  out.spot = SpotLabel{};
  const int bloom_margin = static_cast<int>(std::ceil(3.0 * kBloomFarSigma));
  const auto bloomEmitters = [&] {
    for (const PreparedPrimitive& pp : im.prepared) {
      if (pp.emissive) im.bloom(Window{pp.x0, pp.y0, pp.x1, pp.y1}, bloom_margin);
    }
  };
  Window spot_win{0, 0, -1, -1};
  bool measure = false;
  if (spot) {
    out.spot = im.labelFor(*spot);
    // The frame without the spot, for the label's contrast (only worth it when the centre is
    // in view: a hidden spot's contrast stays 0).
    measure = im.measure_contrast && out.spot.visible;
    if (measure) im.unlit = im.radiance;
    spot_win = im.drawSpot(*spot);
    im.bloom(spot_win, bloom_margin);
  }
  bloomEmitters();
  const FastRng noise_state = color_rng;
  im.toColor(scene, color_rng, out.frame.color);
  if (measure && !spot_win.empty()) {
    im.radiance.swap(im.unlit);
    bloomEmitters();
    FastRng same_noise = noise_state;
    im.toColor(scene, same_noise, im.unlit_color);
    out.spot.contrast = im.largestRise(out.frame.color, im.unlit_color, spot_win, bloom_margin);
  }
  im.toDepth(rng, depth_rng, out.spot, out.frame.depth);
  out.frame.intrinsics = im.params.intrinsics;
  out.frame.stamp = Timestamp{0};
  out.frame.sequence = 0;
}

std::optional<Eigen::Vector2d> CameraRenderer::project(const Eigen::Vector3d& point_base) const {
  const Eigen::Vector3d p = impl_->X_CameraBase * point_base;
  if (p.z() <= 1e-9) return std::nullopt;
  const CameraIntrinsics& k = impl_->params.intrinsics;
  return Eigen::Vector2d(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
}

}  // namespace laserbt::drivers::sim
