#include "apps/demo/camera_strip.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "drivers/sim/world/sim_world.h"
#include "perception/spot_detector.h"

namespace laserbt::apps::demo {
namespace {

std::string format(const char* fmt, double a, double b = 0.0) {
  char buf[96];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

void checkParams(const StripParams& p) {
  if (p.columns <= 0) {
    throw std::invalid_argument("camera strip: columns must be > 0, got " +
                                std::to_string(p.columns));
  }
  if (p.tile_width <= 0) {
    throw std::invalid_argument("camera strip: tile_width must be > 0, got " +
                                std::to_string(p.tile_width));
  }
  if (p.caption_height < 0) {
    throw std::invalid_argument("camera strip: caption_height must be >= 0, got " +
                                std::to_string(p.caption_height));
  }
}

cv::Mat view(const drivers::ColorImage& image, std::size_t index) {
  if (!image.wellFormed()) {
    throw std::invalid_argument("camera strip: tile " + std::to_string(index) + " has a " +
                                std::to_string(image.width) + "x" + std::to_string(image.height) +
                                " image with " + std::to_string(image.bgr.size()) +
                                " bytes (expected 3 * width * height, both > 0)");
  }
  // cv::Mat header over the buffer; drawing happens on a resized copy, never on the tile.
  return cv::Mat(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.bgr.data()));
}

/// `text` cut to fit `width` pixels at `scale`, ending in ".." when cut.
std::string fitted(const std::string& text, int width, double scale) {
  auto fits = [&](const std::string& t) {
    int baseline = 0;
    return cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width <= width;
  };
  if (fits(text)) return text;
  std::string cut = text;
  while (!cut.empty() && !fits(cut + "..")) cut.pop_back();
  return cut + "..";
}

}  // namespace

std::string detectionSummary(const StripTile& tile, double match_radius) {
  if (!tile.detected) return tile.truth ? "no spot (missed)" : "no spot (none in view)";
  std::string text = format("spot %.2f", tile.confidence);
  if (!tile.truth) return text + " (none in view)";
  const double error = (*tile.detected - *tile.truth).norm();
  return text + format(", %.1f px off", error) + (error > match_radius ? " (wrong)" : "");
}

void writeCameraStrip(const std::vector<StripTile>& tiles, const std::filesystem::path& png,
                      const StripParams& params) {
  checkParams(params);
  if (tiles.empty()) throw std::invalid_argument("camera strip: no tiles to write");
  // Every tile gets the first frame's aspect ratio so the grid stays regular.
  const cv::Mat first = view(tiles.front().image, 0);
  const int frame_h = std::max(
      1,
      static_cast<int>(std::lround(params.tile_width * double(first.rows) / double(first.cols))));
  const int tile_h = frame_h + params.caption_height;
  const int columns = std::min<int>(params.columns, static_cast<int>(tiles.size()));
  const int rows = static_cast<int>((tiles.size() + columns - 1) / columns);
  const int gap = 4;
  cv::Mat strip(rows * tile_h + (rows + 1) * gap, columns * params.tile_width + (columns + 1) * gap,
                CV_8UC3, cv::Scalar(40, 40, 40));

  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const StripTile& tile = tiles[i];
    const cv::Mat source = view(tile.image, i);
    const double sx = double(params.tile_width) / source.cols;
    const double sy = double(frame_h) / source.rows;
    const int x0 = gap + static_cast<int>(i % columns) * (params.tile_width + gap);
    const int y0 = gap + static_cast<int>(i / columns) * (tile_h + gap);
    cv::Mat frame = strip(cv::Rect(x0, y0, params.tile_width, frame_h));
    cv::resize(source, frame, frame.size(), 0, 0, cv::INTER_AREA);
    auto at = [&](const Eigen::Vector2d& px) {
      return cv::Point(static_cast<int>(std::lround(px.x() * sx)),
                       static_cast<int>(std::lround(px.y() * sy)));
    };
    if (tile.truth) {
      cv::drawMarker(frame, at(*tile.truth), cv::Scalar(255, 255, 255), cv::MARKER_CROSS, 9, 1);
    }
    if (tile.detected) {
      const bool right =
          !tile.truth || (*tile.detected - *tile.truth).norm() <= params.match_radius;
      cv::circle(frame, at(*tile.detected), 10,
                 right ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
    }
    if (params.caption_height > 0) {
      cv::Mat band = strip(cv::Rect(x0, y0 + frame_h, params.tile_width, params.caption_height));
      band.setTo(cv::Scalar(20, 20, 20));
      const double scale = 0.38;
      cv::putText(band, fitted(tile.caption, params.tile_width - 8, scale), cv::Point(4, 14),
                  cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
      cv::putText(band, detectionSummary(tile, params.match_radius), cv::Point(4, 29),
                  cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(160, 230, 160), 1, cv::LINE_AA);
    }
  }

  bool written = false;
  try {
    written = cv::imwrite(png.string(), strip);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("camera strip: cannot write '" + png.string() + "': " + e.what());
  }
  if (!written) throw std::runtime_error("camera strip: cannot write '" + png.string() + "'");
}

CameraSnapshotter::CameraSnapshotter(const drivers::sim::CameraParams& camera, std::uint64_t seed,
                                     const std::string& detector,
                                     const drivers::sim::SensorNoise& noise)
    : renderer_(camera, noise), detector_(perception::makeSpotDetector(detector)), rng_(seed) {}

CameraSnapshotter::~CameraSnapshotter() = default;

StripTile CameraSnapshotter::snapshot(drivers::sim::world::SimWorld& world,
                                      const std::string& caption) {
  const drivers::sim::world::LaserHit hit = world.laserHit();
  std::optional<drivers::sim::LaserSpot> spot;
  if (hit.spot()) {
    drivers::sim::LaserSpot s;
    s.point = hit.point;
    s.normal = hit.normal;
    s.emitter = world.user().head();
    spot = s;
  }
  drivers::sim::RenderedFrame rendered = renderer_.render(world.scene(), spot, rng_);
  StripTile tile;
  tile.caption = caption;
  if (rendered.spot.visible) tile.truth = Eigen::Vector2d(rendered.spot.x, rendered.spot.y);
  std::vector<perception::SpotCandidate> candidates;
  if (detector_->detect(rendered.frame.color, candidates) == perception::DetectStatus::kOk &&
      !candidates.empty()) {
    tile.detected = candidates.front().pixel;
    tile.confidence = candidates.front().confidence;
  }
  tile.image = std::move(rendered.frame.color);
  return tile;
}

}  // namespace laserbt::apps::demo
