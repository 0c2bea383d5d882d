#include "perception/steady_light_filter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace laserbt::perception {

namespace {

// At most this many lights are followed, so filter() never allocates after construction. A
// turning spot leaves one per frame until they are forgotten (30 at 30 Hz), and a frame has at
// most a few dozen candidates.
constexpr std::size_t kMaxLights = 256;

int brightness(const drivers::ColorImage& image, int x, int y) {
  const std::uint8_t* p = image.bgr.data() + 3 * (static_cast<std::size_t>(y) * image.width + x);
  return p[0] + p[1] + p[2];
}

// The centroid in the window centred at (kx, ky), or nothing (see blobCentre).
std::optional<Eigen::Vector2d> windowCentroid(const drivers::ColorImage& image, int kx, int ky,
                                              int window_half_px, double min_contrast) {
  const int x0 = std::max(0, kx - window_half_px);
  const int x1 = std::min(image.width - 1, kx + window_half_px);
  const int y0 = std::max(0, ky - window_half_px);
  const int y1 = std::min(image.height - 1, ky + window_half_px);
  if (x1 - x0 < 2 || y1 - y0 < 2) return std::nullopt;

  // Background: the median of the window's border (at most 4 * 32 pixels).
  std::array<int, 4 * 33> border{};
  std::size_t n = 0;
  int peak = 0;
  for (int x = x0; x <= x1; ++x) {
    border[n++] = brightness(image, x, y0);
    border[n++] = brightness(image, x, y1);
  }
  for (int y = y0 + 1; y < y1; ++y) {
    border[n++] = brightness(image, x0, y);
    border[n++] = brightness(image, x1, y);
  }
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) peak = std::max(peak, brightness(image, x, y));
  }
  std::nth_element(border.begin(), border.begin() + n / 2, border.begin() + n);
  const double background = border[n / 2];
  if (peak - background < min_contrast) return std::nullopt;

  const double threshold = background + 0.5 * (peak - background);
  double sw = 0.0;
  double sx = 0.0;
  double sy = 0.0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double w = brightness(image, x, y) - threshold;
      if (w <= 0.0) continue;
      sw += w;
      sx += w * x;
      sy += w * y;
    }
  }
  if (!(sw > 0.0)) return std::nullopt;  // a flat peak exactly at the threshold
  return Eigen::Vector2d(sx / sw, sy / sw);
}

}  // namespace

std::optional<Eigen::Vector2d> blobCentre(const drivers::ColorImage& image,
                                          const Eigen::Vector2d& pixel, int window_half_px,
                                          double min_contrast) {
  if (!image.wellFormed() || !std::isfinite(pixel.x()) || !std::isfinite(pixel.y())) {
    return std::nullopt;
  }
  const int px = static_cast<int>(std::lround(pixel.x()));
  const int py = static_cast<int>(std::lround(pixel.y()));
  if (px < 0 || py < 0 || px >= image.width || py >= image.height) return std::nullopt;

  // The brightest pixel near the candidate anchors the window, so that the window does not
  // follow the detector's own jitter: a blob that fits in it gives the same centre wherever
  // the detector put the candidate.
  int peak = -1;
  int kx = px;
  int ky = py;
  for (int y = std::max(0, py - 2); y <= std::min(image.height - 1, py + 2); ++y) {
    for (int x = std::max(0, px - 2); x <= std::min(image.width - 1, px + 2); ++x) {
      const int v = brightness(image, x, y);
      if (v > peak) {
        peak = v;
        kx = x;
        ky = y;
      }
    }
  }
  // Re-centre the window on the centroid until it stays put, so that where the search
  // started (the brightest pixel of a plateau, a second bright pixel) does not matter.
  std::optional<Eigen::Vector2d> c;
  for (int i = 0; i < 4; ++i) {
    c = windowCentroid(image, kx, ky, window_half_px, min_contrast);
    if (!c) return std::nullopt;
    const int nx = static_cast<int>(std::lround(c->x()));
    const int ny = static_cast<int>(std::lround(c->y()));
    if (nx == kx && ny == ky) break;
    kx = nx;
    ky = ny;
  }
  return c;
}

SteadyLightFilter::SteadyLightFilter(const SteadyLightParams& params) : params_(params) {
  const SteadyLightParams& p = params;
  if (!(p.steady_for_s >= 0.0) || !(p.steady_px > 0.0) || !(p.match_px > 0.0) ||
      !(p.forget_s > 0.0) || p.window_half_px < 1 || p.window_half_px > 16 ||
      !(p.min_contrast >= 0.0)) {
    std::ostringstream s;
    s << "SteadyLightFilter: need steady_for_s >= 0, steady_px, match_px and forget_s > 0, "
         "window_half_px in 1..16 and min_contrast >= 0, got "
      << p.steady_for_s << ", " << p.steady_px << ", " << p.match_px << ", " << p.forget_s << ", "
      << p.window_half_px << " and " << p.min_contrast;
    throw std::invalid_argument(s.str());
  }
  lights_.reserve(kMaxLights);
}

SteadyLightFilter::Light* SteadyLightFilter::nearest(const Eigen::Vector2d& centre) {
  Light* best = nullptr;
  double best_d2 = params_.match_px * params_.match_px;
  for (Light& l : lights_) {
    const double d2 = (l.mean - centre).squaredNorm();
    if (d2 <= best_d2) {
      best_d2 = d2;
      best = &l;
    }
  }
  return best;
}

void SteadyLightFilter::filter(const drivers::ColorImage& image, Timestamp stamp,
                               std::vector<SpotCandidate>& candidates) {
  removed_ = 0;
  if (params_.steady_for_s <= 0.0) return;
  const Duration forget = fromSeconds(params_.forget_s);
  lights_.erase(std::remove_if(lights_.begin(), lights_.end(),
                               [&](const Light& l) { return stamp - l.last_seen > forget; }),
                lights_.end());
  for (Light& l : lights_) l.updated = false;

  const Duration steady_for = fromSeconds(params_.steady_for_s);
  auto keep = candidates.begin();
  for (auto it = candidates.begin(); it != candidates.end(); ++it) {
    const std::optional<Eigen::Vector2d> centre =
        blobCentre(image, it->pixel, params_.window_half_px, params_.min_contrast);
    bool steady = false;
    if (centre) {
      Light* l = nearest(*centre);
      if (l == nullptr) {
        const Light fresh{*centre, 1, stamp, stamp, true};
        if (lights_.size() < kMaxLights) {
          lights_.push_back(fresh);
        } else {  // full (never in practice): the light seen longest ago makes room
          *std::min_element(lights_.begin(), lights_.end(), [](const Light& a, const Light& b) {
            return a.last_seen < b.last_seen;
          }) = fresh;
        }
      } else if (!l->updated) {
        l->updated = true;
        l->last_seen = stamp;
        if ((*centre - l->mean).norm() <= params_.steady_px) {
          // A steady light's mean settles; capping the count keeps it able to follow a
          // slow drift of the camera (thermal, a bumped mount) without going live.
          l->samples = std::min(l->samples + 1, 64);
          l->mean += (*centre - l->mean) / l->samples;
        } else {
          *l = Light{*centre, 1, stamp, stamp, true};  // it moved: live again from here
        }
        steady = stamp - l->steady_since >= steady_for;
      } else {
        steady = stamp - l->steady_since >= steady_for;  // a second candidate on one light
      }
    }
    if (steady) {
      ++removed_;
      continue;
    }
    if (keep != it) *keep = *it;
    ++keep;
  }
  candidates.erase(keep, candidates.end());
}

}  // namespace laserbt::perception
