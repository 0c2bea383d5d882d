#pragma once
// Private to laserbt_sim: procedural surface patterns. Pure functions of (material, u, v):
// the same surface point always gets the same colour, whatever the seed.

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "drivers/sim/scene.h"

namespace laserbt::drivers::sim::detail {

/// floor() without a libm call (the library is built without SSE4.1 rounding instructions).
inline double fastFloor(double x) {
  const double t = static_cast<double>(static_cast<std::int64_t>(x));
  return t > x ? t - 1.0 : t;
}

inline std::uint32_t hash2(std::int64_t x, std::int64_t y) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ULL ^
                    (static_cast<std::uint64_t>(y) + 0x632BE59BD9B4E019ULL) * 0xC2B2AE3D27D4EB4FULL;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 32;
  return static_cast<std::uint32_t>(h);
}

inline double hash01(std::int64_t x, std::int64_t y) { return hash2(x, y) * (1.0 / 4294967296.0); }

/// Smooth value noise in [0, 1) with unit feature size.
inline double valueNoise(double x, double y) {
  const double fx = fastFloor(x);
  const double fy = fastFloor(y);
  const auto ix = static_cast<std::int64_t>(fx);
  const auto iy = static_cast<std::int64_t>(fy);
  double tx = x - fx;
  double ty = y - fy;
  tx = tx * tx * (3.0 - 2.0 * tx);
  ty = ty * ty * (3.0 - 2.0 * ty);
  const double a = hash01(ix, iy);
  const double b = hash01(ix + 1, iy);
  const double c = hash01(ix, iy + 1);
  const double d = hash01(ix + 1, iy + 1);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

/// sRGB 8-bit to linear, as a table.
inline const std::array<float, 256>& srgbToLinearTable() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      t[static_cast<std::size_t>(i)] =
          static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return table;
}

/// Bilinear lookup of an sRGB image at normalised (s, t) in [0, 1] (s to the right, t down),
/// returned in linear RGB; clamps at the border.
inline Eigen::Vector3d sampleImage(const TextureImage& img, double s, double t) {
  const auto& lut = srgbToLinearTable();
  const double x = std::clamp(s * img.width - 0.5, 0.0, img.width - 1.0);
  const double y = std::clamp(t * img.height - 0.5, 0.0, img.height - 1.0);
  const int x0 = static_cast<int>(x);
  const int y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, img.width - 1);
  const int y1 = std::min(y0 + 1, img.height - 1);
  const double ax = x - x0;
  const double ay = y - y0;
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) {
    const auto at = [&](int xx, int yy) {
      return static_cast<double>(
          lut[img.rgb[(static_cast<std::size_t>(yy) * img.width + xx) * 3 + c]]);
    };
    out[c] = (at(x0, y0) * (1 - ax) + at(x1, y0) * ax) * (1 - ay) +
             (at(x0, y1) * (1 - ax) + at(x1, y1) * ax) * ay;
  }
  return out;
}

/// Bilinear lookup like sampleImage, but of the sRGB levels themselves (0..1).
inline Eigen::Vector3d sampleImageSrgb(const TextureImage& img, double s, double t) {
  const double x = std::clamp(s * img.width - 0.5, 0.0, img.width - 1.0);
  const double y = std::clamp(t * img.height - 0.5, 0.0, img.height - 1.0);
  const int x0 = static_cast<int>(x);
  const int y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, img.width - 1);
  const int y1 = std::min(y0 + 1, img.height - 1);
  const double ax = x - x0;
  const double ay = y - y0;
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) {
    const auto at = [&](int xx, int yy) {
      return static_cast<double>(img.rgb[(static_cast<std::size_t>(yy) * img.width + xx) * 3 + c]);
    };
    out[c] = ((at(x0, y0) * (1 - ax) + at(x1, y0) * ax) * (1 - ay) +
              (at(x0, y1) * (1 - ax) + at(x1, y1) * ax) * ay) *
             (1.0 / 255.0);
  }
  return out;
}

/// Reflectance of `m` at surface coordinates (u, v) [m]. `footprint` is the size of one
/// pixel on the surface [m]: patterns finer than a few pixels fade to their mean colour,
/// as a real lens would average them (and so the image does not alias).
/// `extent` = half sizes of the (u, v) range for Pattern::kImage on a rectangle.
inline Eigen::Vector3d patternColor(const Material& m, const TextureImage* image, double u,
                                    double v, double footprint, const Eigen::Vector2d& extent) {
  if (m.pattern == Pattern::kPlain) return m.color;
  if (m.pattern == Pattern::kImage) {
    if (image == nullptr || image->width <= 0) return m.color;
    double s;
    double t;
    if (extent.x() > 0.0 && extent.y() > 0.0) {
      s = (u + extent.x()) / (2.0 * extent.x());
      t = (extent.y() - v) / (2.0 * extent.y());
    } else {
      const double p = std::max(m.pattern_scale, 1e-6);
      s = u / p - fastFloor(u / p);
      t = 1.0 - (v / p - fastFloor(v / p));
    }
    return m.color.cwiseProduct(sampleImage(*image, s, t));
  }
  const double p = std::max(m.pattern_scale, 1e-6);
  const double U = u / p;
  const double V = v / p;
  Eigen::Vector3d c;
  Eigen::Vector3d mean = 0.5 * (m.color + m.color2);
  switch (m.pattern) {
    case Pattern::kWood: {
      const double rings = V + 1.6 * valueNoise(U * 0.08, V * 0.5);
      const double f = rings - fastFloor(rings);
      const double f2 = f * f;
      const double late = f2 * f2;
      const double grain = hash01(static_cast<std::int64_t>(fastFloor(U * 0.4)),
                                  static_cast<std::int64_t>(fastFloor(V * 9.0)));
      const double mix = std::clamp(0.75 * late + 0.35 * grain - 0.1, 0.0, 1.0);
      c = m.color + (m.color2 - m.color) * mix;
      mean = m.color + (m.color2 - m.color) * 0.25;
      break;
    }
    case Pattern::kCloth: {
      const double cu = 0.5 + 0.5 * std::cos(2.0 * M_PI * U);
      const double cv = 0.5 + 0.5 * std::cos(2.0 * M_PI * V);
      const bool warp_up =
          ((static_cast<std::int64_t>(fastFloor(U)) + static_cast<std::int64_t>(fastFloor(V))) &
           1) == 0;
      const double shade = 0.65 + 0.35 * (warp_up ? cv : cu);
      c = (warp_up ? m.color : m.color2) * shade;
      mean = 0.41 * (m.color + m.color2);
      break;
    }
    case Pattern::kTiles: {
      const double fu = U - fastFloor(U);
      const double fv = V - fastFloor(V);
      const double grout = 0.04;
      if (fu < grout || fv < grout) {
        c = m.color2;
      } else {
        const double var = hash01(static_cast<std::int64_t>(fastFloor(U)),
                                  static_cast<std::int64_t>(fastFloor(V)));
        c = m.color * (0.88 + 0.24 * var);
      }
      mean = 0.92 * m.color + 0.08 * m.color2;
      break;
    }
    case Pattern::kChecker: {
      const auto iu = static_cast<std::int64_t>(fastFloor(U));
      const auto iv = static_cast<std::int64_t>(fastFloor(V));
      c = ((iu + iv) & 1) == 0 ? m.color : m.color2;
      const double du = U - iu - 0.5;
      const double dv = V - iv - 0.5;
      if (du * du + dv * dv < 0.06) {
        static const std::array<Eigen::Vector3d, 5> palette = {
            Eigen::Vector3d(0.75, 0.15, 0.10), Eigen::Vector3d(0.15, 0.55, 0.20),
            Eigen::Vector3d(0.85, 0.65, 0.10), Eigen::Vector3d(0.10, 0.25, 0.75),
            Eigen::Vector3d(0.80, 0.35, 0.55)};
        c = palette[hash2(iu, iv) % palette.size()];
      }
      mean = 0.45 * (m.color + m.color2) + 0.1 * Eigen::Vector3d(0.5, 0.4, 0.35);
      break;
    }
    default:
      c = m.color;
      break;
  }
  const double fade = std::clamp((p / std::max(footprint, 1e-9) - 2.0) / 3.0, 0.0, 1.0);
  return mean + (c - mean) * fade;
}

}  // namespace laserbt::drivers::sim::detail
