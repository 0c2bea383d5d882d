#include <chrono>
#include <cstdio>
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
constexpr double kHaloLength = 0.004;  // decay length of the halo on the surface [m]
// Lens bloom: what the optics spread from very bright pixels (two Gaussians, sigma in px).
constexpr double kBloomNear = 0.05;
constexpr double kBloomNearSigma = 2.2;
constexpr double kBloomFar = 0.015;
constexpr double kBloomFarSigma = 6.0;
constexpr float kBackground = 0.02f;  // radiance of rays that hit nothing (dark room)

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

double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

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
  Shape shape;
  Eigen::Vector3d half;
  Eigen::Matrix3d R_ShapeCamera;  // camera-frame vectors to the shape frame
  Eigen::Vector3d o_Shape;        // camera origin in the shape frame
  Eigen::Matrix3d R_CameraShape;
  const Material* material;
  const TextureImage* image;
  Eigen::Vector2d image_extent;  // rectangle half sizes for image textures, else 0
  int x0, x1, y0, y1;             // screen rectangle that may show it (inclusive)
  bool emissive;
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
  Eigen::Isometry3d X_CameraBase;
  double inv_fx = 1.0;
  double inv_fy = 1.0;

  std::vector<float> zbuf;  // camera z of the visible surface [m], +inf where nothing
  std::vector<int> ids;     // index into prepared, -1 where nothing
  std::vector<float> radiance;  // linear RGB, 3 per pixel
  std::vector<float> scratch;
  std::vector<PreparedPrimitive> prepared;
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
      msg << "CameraRenderer: need 0 <= min_depth < max_depth, got min_depth "
          << params.min_depth << " m, max_depth " << params.max_depth << " m";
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
    const CameraIntrinsics& k = params.intrinsics;
    for (std::size_t i = 0; i < prepared.size(); ++i) {
      const PreparedPrimitive& pp = prepared[i];
      const Eigen::Vector3d du = pp.R_ShapeCamera.col(0) / k.fx;
      for (int y = pp.y0; y <= pp.y1; ++y) {
        Eigen::Vector3d d = mul(pp.R_ShapeCamera, rayDir(pp.x0, y));
        std::size_t idx = static_cast<std::size_t>(y) * width() + pp.x0;
        for (int x = pp.x0; x <= pp.x1; ++x, ++idx, d += du) {
          const double t = detail::hitShape(pp.shape, pp.half, pp.o_Shape, d, 1e-6);
          if (t < zbuf[idx]) {
            zbuf[idx] = static_cast<float>(t);
            ids[idx] = static_cast<int>(i);
          }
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
    Eigen::Vector3d n_s;
    double u = 0.0;
    double v = 0.0;
    detail::surfaceAt(pp.shape, pp.half, p_s, mul(pp.R_ShapeCamera, d), n_s, u, v);
    s.n = mul(pp.R_CameraShape, n_s);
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
      const Eigen::Vector3d d = mul(pp.R_ShapeCamera, rayDir(x + ((k & 1) ? 0.25 : -0.25),
                                                              y + ((k & 2) ? 0.25 : -0.25)));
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
      srgb[c] = lut[static_cast<std::size_t>(i)] * (1.0 - f) + lut[static_cast<std::size_t>(i + 1)] * f;
    }
    return srgb;
  }

  // Pass 2: Lambert + Phong under ambient and key light, plus emission.
  void shade(const Scene& scene) {
    const Lighting& light = scene.lighting;
    const Eigen::Vector3d key_C = X_CameraBase * light.key_position;
    for (int y = 0; y < height(); ++y) {
      for (int x = 0; x < width(); ++x) {
        const std::size_t idx = static_cast<std::size_t>(y) * width() + x;
        float* out = &radiance[3 * idx];
        if (ids[idx] < 0) {
          out[0] = out[1] = out[2] = kBackground;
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
        c += m.emission;
        out[0] = static_cast<float>(c.x());
        out[1] = static_cast<float>(c.y());
        out[2] = static_cast<float>(c.z());
      }
    }
  }

  bool occludedTowards(const Eigen::Vector3d& from_C, const Eigen::Vector3d& to_C) const {
    const Eigen::Vector3d d = to_C - from_C;
    for (const PreparedPrimitive& pp : prepared) {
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
        std::clamp(static_cast<int>(std::ceil(blur.norm() * px_per_m / 0.5)) + 1, 1, 64);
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
    const double reach = std::max(8.0 * kHaloLength * 1.5, 4.0 * w) * px_per_m / 0.3 + 2.0;
    const double r = std::min(reach, 120.0);
    win.x0 = std::max(0, static_cast<int>(std::floor(umin - r)));
    win.y0 = std::max(0, static_cast<int>(std::floor(vmin - r)));
    win.x1 = std::min(width() - 1, static_cast<int>(std::ceil(umax + r)));
    win.y1 = std::min(height() - 1, static_cast<int>(std::ceil(vmax + r)));
    if (win.empty()) return win;

    const double power = spot.power / samples;
    constexpr int kSub = 3;  // 3x3 samples per pixel: the core is only a few pixels wide
    for (int y = win.y0; y <= win.y1; ++y) {
      for (int x = win.x0; x <= win.x1; ++x) {
        const std::size_t idx = static_cast<std::size_t>(y) * width() + x;
        if (ids[idx] < 0) continue;
        const Material& m = *prepared[static_cast<std::size_t>(ids[idx])].material;
        const SurfacePoint sp = surfaceAtPixel(x, y);
        // Quick reject: nearest approach of this surface point to any beam axis.
        double nearest = 1e300;
        for (int s = 0; s < samples; ++s) {
          const Eigen::Vector3d q = sp.p - centers[static_cast<std::size_t>(s)];
          const double along = q.dot(beams[static_cast<std::size_t>(s)]);
          nearest = std::min(nearest, q.squaredNorm() - along * along);
        }
        const double halo_len = kHaloLength * std::max(m.scattering, 0.05);
        if (std::sqrt(std::max(nearest, 0.0)) > std::max(8.0 * halo_len, 4.0 * w) + 2.0 / px_per_m)
          continue;
        if (occludedTowards(sp.p + sp.n * 1e-4, E)) continue;
        const double plane_d = sp.p.dot(sp.n);
        const Eigen::Vector3d view = -sp.p.normalized();
        double core_sum = 0.0;
        double halo_sum = 0.0;
        double spec_sum = 0.0;
        for (int sy = 0; sy < kSub; ++sy) {
          for (int sx = 0; sx < kSub; ++sx) {
            const Eigen::Vector3d d =
                rayDir(x + (sx + 0.5) / kSub - 0.5, y + (sy + 0.5) / kSub - 0.5);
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
              const double core = std::exp(-2.0 * r2 / (w * w));
              core_sum += cos_in * core;
              halo_sum += cos_in * std::exp(-std::sqrt(r2) / halo_len);
              if (m.specular > 0.0) {
                const Eigen::Vector3d refl = b - 2.0 * b.dot(sp.n) * sp.n;
                spec_sum += core * std::pow(std::max(0.0, refl.dot(view)), m.shininess);
              }
            }
          }
        }
        const double norm = power / (kSub * kSub);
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

  // Lens bloom over a window: spread the light above saturation with two Gaussians.
  void bloom(Window win, int margin) {
    win.x0 = std::max(0, win.x0 - margin);
    win.y0 = std::max(0, win.y0 - margin);
    win.x1 = std::min(width() - 1, win.x1 + margin);
    win.y1 = std::min(height() - 1, win.y1 + margin);
    bloomCropped(win, true);
  }

  void bloomCropped(Window win, bool may_crop = false) {
    if (win.empty()) return;
    const int ww = win.x1 - win.x0 + 1;
    const int wh = win.y1 - win.y0 + 1;
    bloom_src.assign(static_cast<std::size_t>(3 * ww * wh), 0.0f);
    bool any = false;
    for (int y = 0; y < wh; ++y) {
      for (int x = 0; x < ww; ++x) {
        const float* in = &radiance[3 * (static_cast<std::size_t>(y + win.y0) * width() + x + win.x0)];
        for (int c = 0; c < 3; ++c) {
          const float excess = std::max(0.0f, in[c] - 1.0f);
          bloom_src[3 * (static_cast<std::size_t>(y) * ww + x) + c] = excess;
          any = any || excess > 0.0f;
        }
      }
    }
    if (!any) return;
    // Only the neighbourhood of the bright pixels matters: crop to it plus the kernel reach.
    int bx0 = ww, by0 = wh, bx1 = -1, by1 = -1;
    for (int y = 0; y < wh; ++y) {
      for (int x = 0; x < ww; ++x) {
        const float* e = &bloom_src[3 * (static_cast<std::size_t>(y) * ww + x)];
        if (e[0] > 0.0f || e[1] > 0.0f || e[2] > 0.0f) {
          bx0 = std::min(bx0, x);
          by0 = std::min(by0, y);
          bx1 = std::max(bx1, x);
          by1 = std::max(by1, y);
        }
      }
    }
    const int reach = static_cast<int>(std::ceil(3.0 * kBloomFarSigma));
    Window crop{std::max(0, win.x0 + bx0 - reach), std::max(0, win.y0 + by0 - reach),
                std::min(width() - 1, win.x0 + bx1 + reach),
                std::min(height() - 1, win.y0 + by1 + reach)};
    if (may_crop && (crop.x0 != win.x0 || crop.y0 != win.y0 || crop.x1 != win.x1 ||
                     crop.y1 != win.y1)) {
      bloomCropped(crop);
      return;
    }
    for (const auto& [gain, sigma] : {std::pair{kBloomNear, kBloomNearSigma},
                                      std::pair{kBloomFar, kBloomFarSigma}}) {
      const int rad = static_cast<int>(std::ceil(3.0 * sigma));
      std::vector<float> kernel(static_cast<std::size_t>(2 * rad + 1));
      double sum = 0.0;
      for (int i = -rad; i <= rad; ++i) {
        kernel[static_cast<std::size_t>(i + rad)] =
            static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
        sum += kernel[static_cast<std::size_t>(i + rad)];
      }
      for (float& kv : kernel) kv = static_cast<float>(kv / sum);
      bloom_tmp.assign(bloom_src.size(), 0.0f);
      for (int y = 0; y < wh; ++y) {
        for (int x = 0; x < ww; ++x) {
          for (int c = 0; c < 3; ++c) {
            float acc = 0.0f;
            for (int i = -rad; i <= rad; ++i) {
              const int xx = x + i;
              if (xx < 0 || xx >= ww) continue;
              acc += kernel[static_cast<std::size_t>(i + rad)] *
                     bloom_src[3 * (static_cast<std::size_t>(y) * ww + xx) + c];
            }
            bloom_tmp[3 * (static_cast<std::size_t>(y) * ww + x) + c] = acc;
          }
        }
      }
      for (int y = 0; y < wh; ++y) {
        for (int x = 0; x < ww; ++x) {
          float* out = &radiance[3 * (static_cast<std::size_t>(y + win.y0) * width() + x + win.x0)];
          for (int c = 0; c < 3; ++c) {
            float acc = 0.0f;
            for (int i = -rad; i <= rad; ++i) {
              const int yy = y + i;
              if (yy < 0 || yy >= wh) continue;
              acc += kernel[static_cast<std::size_t>(i + rad)] *
                     bloom_tmp[3 * (static_cast<std::size_t>(yy) * ww + x) + c];
            }
            out[c] += static_cast<float>(gain) * acc;
          }
        }
      }
    }
  }

  // Pass 4: optics (a [1 2 1] blur of clipped radiance), gain, sRGB, noise, 8-bit BGR.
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
    for (std::size_t i = 0; i < n; ++i) {
      const float v = std::clamp(radiance[i] * gain, 0.0f, 1.0f);
      scratch[i] = encode[static_cast<std::size_t>(v * 4096.0f)];
    }
    for (int y = 0; y < H; ++y) {
      const float* row = &scratch[3 * static_cast<std::size_t>(y) * W];
      float* dst = &radiance[3 * static_cast<std::size_t>(y) * W];
      for (int x = 0; x < W; ++x) {
        const int xl = std::max(0, x - 1);
        const int xr = std::min(W - 1, x + 1);
        for (int c = 0; c < 3; ++c) {
          dst[3 * x + c] =
              0.25f * row[3 * xl + c] + 0.5f * row[3 * x + c] + 0.25f * row[3 * xr + c];
        }
      }
    }
    const bool noisy = noise.enabled && noise.color_noise_sigma > 0.0;
    const float sigma = static_cast<float>(noise.color_noise_sigma *
                                           std::sqrt(std::max(scene.lighting.exposure, 0.0)));
    for (int y = 0; y < H; ++y) {
      const float* up = &radiance[3 * static_cast<std::size_t>(std::max(0, y - 1)) * W];
      const float* mid = &radiance[3 * static_cast<std::size_t>(y) * W];
      const float* dn = &radiance[3 * static_cast<std::size_t>(std::min(H - 1, y + 1)) * W];
      std::uint8_t* dst = &out.bgr[3 * static_cast<std::size_t>(y) * W];
      for (int x = 0; x < W; ++x) {
        for (int c = 0; c < 3; ++c) {
          float level = 0.25f * up[3 * x + c] + 0.5f * mid[3 * x + c] + 0.25f * dn[3 * x + c];
          if (noisy) level += sigma * rng.gauss();
          dst[3 * x + (2 - c)] =
              static_cast<std::uint8_t>(std::clamp(level + 0.5f, 0.0f, 255.0f));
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
        const double r = noise.hole_radius_min +
                         uniform01(rng) * std::max(0.0, noise.hole_radius_max - noise.hole_radius_min);
        stampHole(cx, cy, r);
      }
      if (label.visible && uniform01(rng) < noise.spot_hole_probability) {
        const double r = noise.hole_radius_min +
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
  // Fixed draw order from the caller's generator: colour stream, depth stream, then holes.
  FastRng color_rng(rng());
  FastRng depth_rng(rng());
  auto T0 = std::chrono::steady_clock::now();
  im.prepare(scene);
  im.castPrimary();
  auto T1 = std::chrono::steady_clock::now();
  im.shade(scene);
  auto T2 = std::chrono::steady_clock::now();
  out.spot = SpotLabel{};
  if (spot) {
    const Window win = im.drawSpot(*spot);
    im.bloom(win, static_cast<int>(std::ceil(3.0 * kBloomFarSigma)));
    out.spot = im.labelFor(*spot);
  }
  for (const PreparedPrimitive& pp : im.prepared) {
    if (pp.emissive) {
      im.bloom(Window{pp.x0, pp.y0, pp.x1, pp.y1}, static_cast<int>(std::ceil(3.0 * kBloomFarSigma)));
    }
  }
  auto T3 = std::chrono::steady_clock::now();
  im.toColor(scene, color_rng, out.frame.color);
  auto T4 = std::chrono::steady_clock::now();
  im.toDepth(rng, depth_rng, out.spot, out.frame.depth);
  auto T5 = std::chrono::steady_clock::now();
  auto ms=[](auto a, auto b){return std::chrono::duration<double,std::milli>(b-a).count();};
  fprintf(stderr, "cast %.1f shade %.1f spot %.1f color %.1f depth %.1f\n", ms(T0,T1), ms(T1,T2), ms(T2,T3), ms(T3,T4), ms(T4,T5));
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
