#include "perception/steady_light_filter.h"

#include <Eigen/Eigenvalues>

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
// Faint candidates are few (a dim edge or glint that the detector reports now and then); a
// faint spot turning across the image leaves one per frame until they are forgotten.
constexpr std::size_t kMaxFaintLights = 64;
// Added to both mean squared changes (levels^2 of the channel sum, 3x3 means), a fraction of the
// rounding noise, so that a picture that did not change at all (a frozen stream, a noiseless
// image) gives a ratio of 1, still, rather than 0 / 0.
constexpr double kChangeFloor = 0.05;
// The level rule keeps at most this many windows per light (a second at 30 Hz), and
// compares those of the last steady_for_s when there are at least kMinWindows of them.
constexpr int kRing = 32;
constexpr int kMinWindows = 8;
using RingMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kRing, kRing>;
int brightness(const drivers::ColorImage& image, int x, int y) {
  const std::uint8_t* p = image.bgr.data() + 3 * (static_cast<std::size_t>(y) * image.width + x);
  return p[0] + p[1] + p[2];
}

// The image pixel nearest to `pixel`, or nothing when the image is malformed or `pixel` is not
// finite or lies outside it.
std::optional<Eigen::Vector2i> imagePixel(const drivers::ColorImage& image,
                                          const Eigen::Vector2d& pixel) {
  if (!image.wellFormed() || !std::isfinite(pixel.x()) || !std::isfinite(pixel.y())) {
    return std::nullopt;
  }
  const int px = static_cast<int>(std::lround(pixel.x()));
  const int py = static_cast<int>(std::lround(pixel.y()));
  if (px < 0 || py < 0 || px >= image.width || py >= image.height) return std::nullopt;
  return Eigen::Vector2i(px, py);
}

// The median of the border of a window `width` x `height` (each at least 3, at most 33), whose
// value at (x, y) from its top left is at(x, y).
template <typename At>
double borderMedian(int width, int height, At at) {
  std::array<double, 4 * 33> border{};
  std::size_t n = 0;
  for (int x = 0; x < width; ++x) {
    border[n++] = at(x, 0);
    border[n++] = at(x, height - 1);
  }
  for (int y = 1; y < height - 1; ++y) {
    border[n++] = at(0, y);
    border[n++] = at(width - 1, y);
  }
  std::nth_element(border.begin(), border.begin() + n / 2, border.begin() + n);
  return border[n / 2];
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
  const double background = borderMedian(
      x1 - x0 + 1, y1 - y0 + 1, [&](int x, int y) { return brightness(image, x0 + x, y0 + y); });
  int peak = 0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) peak = std::max(peak, brightness(image, x, y));
  }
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

// The centroid of the window that starts centred at (kx, ky) and is re-centred on its
// centroid until it stays put (at most 4 times), so that where the search started (the
// brightest pixel of a plateau, a second bright pixel) does not matter for a blob that fits in
// the window.
std::optional<Eigen::Vector2d> settledCentroid(const drivers::ColorImage& image, int kx, int ky,
                                               int window_half_px, double min_contrast) {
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

}  // namespace

std::optional<Eigen::Vector2d> blobCentre(const drivers::ColorImage& image,
                                          const Eigen::Vector2d& pixel, int window_half_px,
                                          double min_contrast) {
  const std::optional<Eigen::Vector2i> at = imagePixel(image, pixel);
  if (!at) return std::nullopt;
  const int px = at->x();
  const int py = at->y();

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
  return settledCentroid(image, kx, ky, window_half_px, min_contrast);
}

SteadyLightFilter::SteadyLightFilter(const SteadyLightParams& params) : params_(params) {
  const SteadyLightParams& p = params;
  if (!(p.steady_for_s >= 0.0) || !(p.steady_px > 0.0) || !(p.match_px > 0.0) ||
      !(p.forget_s > 0.0) || p.window_half_px < 1 || p.window_half_px > 16 ||
      !(p.min_contrast >= 0.0) || !(p.faint_still_ratio >= 1.0) ||
      !(p.faint_moved_ratio > p.faint_still_ratio) || !std::isfinite(p.faint_moved_ratio) ||
      !(p.level_rule_ratio >= 0.0) || !std::isfinite(p.level_rule_ratio) ||
      !(p.level_rule_min_change >= 0.0 && p.level_rule_min_change <= 1.0)) {
    std::ostringstream s;
    s << "SteadyLightFilter: need steady_for_s >= 0, steady_px, match_px and forget_s > 0, "
         "window_half_px in 1..16, min_contrast >= 0, 1 <= faint_still_ratio < "
         "faint_moved_ratio (finite), level_rule_ratio >= 0 (finite) and level_rule_min_change "
         "in 0..1, got "
      << p.steady_for_s << ", " << p.steady_px << ", " << p.match_px << ", " << p.forget_s << ", "
      << p.window_half_px << ", " << p.min_contrast << ", " << p.faint_still_ratio << ", "
      << p.faint_moved_ratio << ", " << p.level_rule_ratio << " and " << p.level_rule_min_change;
    throw std::invalid_argument(s.str());
  }
  lights_.reserve(kMaxLights);
  removed_.reserve(kMaxLights);
  const std::size_t big = 4 * static_cast<std::size_t>(p.window_half_px) + 1;
  patch_size_ = 5 * big * big;
  faint_.resize(kMaxFaintLights);
  patches_.resize(kMaxFaintLights * patch_size_);
  change_.resize(big * big);
  const std::size_t side = 2 * static_cast<std::size_t>(p.window_half_px) + 1;
  window_size_ = side * side;
  windows_.resize(kMaxLights * kRing * window_size_);
  window_stamps_.resize(kMaxLights * kRing);
  free_slots_.reserve(kMaxLights);
  scratch_.resize(kRing * window_size_);
  reset();  // every window slot free
}

void SteadyLightFilter::reset() {
  lights_.clear();
  for (FaintLight& f : faint_) f.active = false;
  removed_.clear();
  free_slots_.clear();
  for (int i = static_cast<int>(kMaxLights) - 1; i >= 0; --i) free_slots_.push_back(i);
}

void SteadyLightFilter::startLight(Light& l, const Eigen::Vector2d& centre, Timestamp stamp) {
  const int slot = l.slot;
  l = Light{centre, 1, stamp, stamp, true};
  l.slot = slot;
  restartWindows(l, centre);
}

void SteadyLightFilter::restartWindows(Light& l, const Eigen::Vector2d& centre) {
  l.anchor = Eigen::Vector2i(static_cast<int>(std::lround(centre.x())),
                             static_cast<int>(std::lround(centre.y())));
  l.kept = 0;
  l.head = 0;
}

void SteadyLightFilter::keepWindow(const drivers::ColorImage& image, Light& l, Timestamp stamp) {
  const int h = params_.window_half_px;
  const int x0 = l.anchor.x() - h;
  const int y0 = l.anchor.y() - h;
  if (l.slot < 0 || x0 < 0 || y0 < 0 || x0 + 2 * h >= image.width || y0 + 2 * h >= image.height) {
    l.kept = 0;
    return;
  }
  l.head = (l.head + 1) % kRing;
  l.kept = std::min(l.kept + 1, kRing);
  const std::size_t at =
      static_cast<std::size_t>(l.slot) * kRing + static_cast<std::size_t>(l.head);
  window_stamps_[at] = stamp;
  std::int16_t* out = windows_.data() + at * window_size_;
  for (int y = y0; y <= y0 + 2 * h; ++y) {
    for (int x = x0; x <= x0 + 2 * h; ++x) {
      *out++ = static_cast<std::int16_t>(brightness(image, x, y));
    }
  }
}

bool SteadyLightFilter::onlyLevelChanged(const Light& l, Timestamp stamp) {
  if (l.slot < 0 || params_.level_rule_ratio <= 0.0) return false;
  const Duration steady_for = fromSeconds(params_.steady_for_s);
  // The windows of the last steady_for_s, newest first, and the one before them: the oldest
  // compared is at least steady_for_s old, as a light must have been followed that long.
  const std::size_t base = static_cast<std::size_t>(l.slot) * kRing;
  const auto entry = [&](int back) {
    return base + static_cast<std::size_t>((l.head - back + kRing) % kRing);
  };
  int n = 0;
  while (n < l.kept && stamp - window_stamps_[entry(n)] < steady_for) ++n;
  if (n == l.kept) return false;  // not followed for steady_for_s yet (or the ring is short)
  ++n;
  if (n < kMinWindows) return false;
  const int side = 2 * params_.window_half_px + 1;
  const Eigen::Index pixels = static_cast<Eigen::Index>(window_size_);
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> x(
      scratch_.data(), n, pixels);
  for (int i = 0; i < n; ++i) {
    const std::int16_t* w = windows_.data() + entry(i) * window_size_;
    for (Eigen::Index j = 0; j < pixels; ++j) x(i, j) = w[j];
  }
  using Row = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, 33 * 33>;
  const Row mean = x.colwise().mean();
  // Did the level change? Each window's rise over the mean window's border (its median), the
  // largest against the smallest. A light whose level held still is the centre rule's alone.
  const double background =
      borderMedian(side, side, [&](int i, int j) { return mean(j * side + i); });
  const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kRing, 1> rises =
      x.rowwise().sum().array() - background * static_cast<double>(pixels);
  if (!(rises.maxCoeff() - rises.minCoeff() >=
        params_.level_rule_min_change * std::max(rises.maxCoeff(), 1.0))) {
    return false;
  }
  x.rowwise() -= mean;
  // The noise: the change's principal values beside the two largest (the level, and the shape
  // of a core that clips) and the smallest (0: the mean is taken out), per pixel and frame.
  RingMatrix gram(n, n);
  gram.noalias() = x * x.transpose();
  const Eigen::SelfAdjointEigenSolver<RingMatrix> eig(gram, Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) return false;
  std::array<double, kRing> rest{};
  int m = 0;
  for (int i = 1; i < n - 2; ++i) rest[static_cast<std::size_t>(m++)] = eig.eigenvalues()(i);
  std::nth_element(rest.begin(), rest.begin() + m / 2, rest.begin() + m);
  const double noise = rest[static_cast<std::size_t>(m / 2)] / static_cast<double>(pixels);
  // The mean window's gradients (central differences inside the window), made orthonormal.
  Row gx = Row::Zero(pixels);
  Row gy = Row::Zero(pixels);
  for (int j = 1; j < side - 1; ++j) {
    for (int i = 1; i < side - 1; ++i) {
      const int at = j * side + i;
      gx(at) = 0.5 * (mean(at + 1) - mean(at - 1));
      gy(at) = 0.5 * (mean(at + side) - mean(at - side));
    }
  }
  const double gx_norm = gx.norm();
  if (!(gx_norm > 0.0)) return false;  // a flat window: nothing to judge by
  gx /= gx_norm;
  gy -= gy.dot(gx) * gx;
  const double gy_norm = gy.norm();
  if (!(gy_norm > 0.0)) return false;
  gy /= gy_norm;
  // The change along them, against what noise alone gives there (its variance per direction
  // and frame), with a floor for a noiseless picture.
  const double along = (x * gx.transpose()).squaredNorm() + (x * gy.transpose()).squaredNorm();
  return along <= params_.level_rule_ratio * 2.0 * n * (noise + kChangeFloor);
}

// The patch of a faint light: the (4 h + 1)^2 window around it, where its own change is
// measured, and four windows of that size 6 h to its left, right, top and bottom, on the same
// surface but beyond a faint blob, where the same frames' change is image noise.
std::array<SteadyLightFilter::Window, 5> SteadyLightFilter::windows(int x, int y) const {
  const int h = params_.window_half_px;
  const int far = 6 * h;
  return {Window{x, y, 2 * h}, Window{x - far, y, 2 * h}, Window{x + far, y, 2 * h},
          Window{x, y - far, 2 * h}, Window{x, y + far, 2 * h}};
}

void SteadyLightFilter::keepPatch(const drivers::ColorImage& image, std::size_t slot) {
  const FaintLight& l = faint_[slot];
  std::int16_t* out = patches_.data() + slot * patch_size_;
  for (const Window& w : windows(l.x, l.y)) {
    for (int y = w.y - w.half; y <= w.y + w.half; ++y) {
      for (int x = w.x - w.half; x <= w.x + w.half; ++x, ++out) {
        const bool inside = x >= 0 && y >= 0 && x < image.width && y < image.height;
        *out = inside ? static_cast<std::int16_t>(brightness(image, x, y)) : std::int16_t{0};
      }
    }
  }
}

std::optional<double> SteadyLightFilter::changeRatio(const drivers::ColorImage& image,
                                                     std::size_t slot) {
  const FaintLight& l = faint_[slot];
  const std::int16_t* ref = patches_.data() + slot * patch_size_;
  double sum[2] = {0.0, 0.0};  // the light's window; the four noise windows
  int count[2] = {0, 0};
  bool first = true;
  for (const Window& w : windows(l.x, l.y)) {
    const int side = 2 * w.half + 1;
    const int left = w.x - w.half;
    const int top = w.y - w.half;
    const std::int16_t* kept = ref;
    ref += side * side;
    // The part of the window inside the image (window coordinates); nothing of it, or too
    // thin for a 3x3 mean, adds nothing.
    const int i0 = std::max(0, -left);
    const int i1 = std::min(side - 1, image.width - 1 - left);
    const int j0 = std::max(0, -top);
    const int j1 = std::min(side - 1, image.height - 1 - top);
    const int idx = first ? 0 : 1;
    first = false;
    if (i1 - i0 < 2 || j1 - j0 < 2) continue;
    // The change against the kept patch (channel sums), then its 3x3 mean wherever that lies
    // in that part: the change of a blob that moved is smooth over a few pixels, image noise
    // is not, so the mean keeps the one and divides the other's power by 9.
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const std::size_t at = static_cast<std::size_t>(j * side + i);
        change_[at] = static_cast<float>(brightness(image, left + i, top + j) - kept[at]);
      }
    }
    for (int j = j0 + 1; j < j1; ++j) {
      for (int i = i0 + 1; i < i1; ++i) {
        float box = 0.0F;
        for (int dj = -1; dj <= 1; ++dj) {
          const float* row = change_.data() + (j + dj) * side + i;
          box += row[-1] + row[0] + row[1];
        }
        box /= 9.0F;
        sum[idx] += static_cast<double>(box) * box;
        ++count[idx];
      }
    }
  }
  // Too little of either in the image (a window at a corner of a tiny image) to judge.
  if (count[0] < 9 || count[1] < 9) return std::nullopt;
  return (sum[0] / count[0] + kChangeFloor) / (sum[1] / count[1] + kChangeFloor);
}

bool SteadyLightFilter::faintSteady(const drivers::ColorImage& image, const Eigen::Vector2d& pixel,
                                    Timestamp stamp) {
  const std::optional<Eigen::Vector2i> at = imagePixel(image, pixel);
  if (!at) return false;
  const int px = at->x();
  const int py = at->y();

  FaintLight* best = nullptr;
  double best_d2 = params_.match_px * params_.match_px;
  for (FaintLight& f : faint_) {
    if (!f.active) continue;
    const double dx = f.x - pixel.x();
    const double dy = f.y - pixel.y();
    if (dx * dx + dy * dy <= best_d2) {
      best_d2 = dx * dx + dy * dy;
      best = &f;
    }
  }
  auto start = [&](FaintLight& f) {
    f = FaintLight{true, px, py, 0.0, 0, stamp, stamp, true, false};
    keepPatch(image, static_cast<std::size_t>(&f - faint_.data()));
  };
  if (best == nullptr) {
    auto slot =
        std::find_if(faint_.begin(), faint_.end(), [](const FaintLight& f) { return !f.active; });
    if (slot == faint_.end()) {  // full: the one seen longest ago makes room
      slot = std::min_element(
          faint_.begin(), faint_.end(),
          [](const FaintLight& a, const FaintLight& b) { return a.last_seen < b.last_seen; });
    }
    start(*slot);
    return false;
  }
  if (best->updated) return best->steady;  // a second candidate on one faint light
  best->updated = true;
  best->last_seen = stamp;
  const std::optional<double> ratio =
      changeRatio(image, static_cast<std::size_t>(best - faint_.data()));
  if (!ratio) {
    best->steady = false;
  } else if (*ratio > params_.faint_moved_ratio) {
    start(*best);  // it changed: live again, judged against this frame from now on
  } else {
    best->ratio_sum += *ratio;
    ++best->ratios;
    best->steady = stamp - best->steady_since >= fromSeconds(params_.steady_for_s) &&
                   best->ratio_sum <= params_.faint_still_ratio * best->ratios;
  }
  return best->steady;
}

SteadyLightFilter::Light* SteadyLightFilter::nearest(const Eigen::Vector2d& centre,
                                                     double within_px) {
  Light* best = nullptr;
  double best_d2 = within_px * within_px;
  for (Light& l : lights_) {
    const double d2 = (l.mean - centre).squaredNorm();
    if (d2 <= best_d2) {
      best_d2 = d2;
      best = &l;
    }
  }
  return best;
}

Eigen::Vector2d SteadyLightFilter::measuredAsFollowed(const drivers::ColorImage& image,
                                                      const Eigen::Vector2d& centre) {
  const Light* l = nearest(centre, 2.0 * params_.match_px);
  if (l == nullptr) return centre;
  const std::optional<Eigen::Vector2d> again = settledCentroid(
      image, static_cast<int>(std::lround(l->mean.x())), static_cast<int>(std::lround(l->mean.y())),
      params_.window_half_px, params_.min_contrast);
  if (!again || (*again - l->mean).norm() > params_.match_px ||
      (*again - centre).norm() > params_.match_px) {
    return centre;
  }
  return *again;
}

void SteadyLightFilter::filter(const drivers::ColorImage& image, Timestamp stamp,
                               std::vector<SpotCandidate>& candidates) {
  removed_.clear();
  if (params_.steady_for_s <= 0.0) return;
  const Duration forget = fromSeconds(params_.forget_s);
  lights_.erase(std::remove_if(lights_.begin(), lights_.end(),
                               [&](const Light& l) {
                                 if (stamp - l.last_seen <= forget) return false;
                                 if (l.slot >= 0) free_slots_.push_back(l.slot);
                                 return true;
                               }),
                lights_.end());
  for (Light& l : lights_) l.updated = false;
  for (FaintLight& f : faint_) {
    if (f.active && stamp - f.last_seen > forget) f.active = false;
    f.updated = false;
  }

  const Duration steady_for = fromSeconds(params_.steady_for_s);
  auto keep = candidates.begin();
  for (auto it = candidates.begin(); it != candidates.end(); ++it) {
    std::optional<Eigen::Vector2d> centre =
        blobCentre(image, it->pixel, params_.window_half_px, params_.min_contrast);
    if (centre) centre = measuredAsFollowed(image, *centre);
    bool steady = false;
    if (centre) {
      Light* l = nearest(*centre, params_.match_px);
      if (l == nullptr) {
        Light* fresh = nullptr;
        if (lights_.size() < kMaxLights) {
          lights_.emplace_back();
          fresh = &lights_.back();
          fresh->slot = free_slots_.empty() ? -1 : free_slots_.back();
          if (!free_slots_.empty()) free_slots_.pop_back();
        } else {  // full (never in practice): the light seen longest ago makes room
          fresh = &*std::min_element(
              lights_.begin(), lights_.end(),
              [](const Light& a, const Light& b) { return a.last_seen < b.last_seen; });
        }
        startLight(*fresh, *centre, stamp);
        keepWindow(image, *fresh, stamp);
      } else if (!l->updated) {
        l->updated = true;
        l->last_seen = stamp;
        if ((*centre - l->mean).norm() <= params_.steady_px) {
          // A steady light's mean settles; capping the count keeps it able to follow a
          // slow drift of the camera (thermal, a bumped mount) without going live.
          l->samples = std::min(l->samples + 1, 64);
          l->mean += (*centre - l->mean) / l->samples;
        } else {
          // It moved: live again from here. Its windows stay while it is within a pixel of
          // where they are centred (the level rule judges them), else start afresh there.
          l->mean = *centre;
          l->samples = 1;
          l->steady_since = stamp;
          if ((*centre - l->anchor.cast<double>()).norm() > 1.0) restartWindows(*l, *centre);
        }
        keepWindow(image, *l, stamp);
        l->steady = stamp - l->steady_since >= steady_for || onlyLevelChanged(*l, stamp);
        steady = l->steady;
      } else {
        steady = l->steady;  // a second candidate on one light: the light's decision
      }
    } else {
      steady = faintSteady(image, it->pixel, stamp);
    }
    if (steady) {
      removed_.push_back(it->pixel);
      continue;
    }
    if (keep != it) *keep = *it;
    ++keep;
  }
  candidates.erase(keep, candidates.end());
}

}  // namespace laserbt::perception
