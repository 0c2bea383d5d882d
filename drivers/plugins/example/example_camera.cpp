#include "drivers/plugins/example/example_camera.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

namespace laserbt::drivers::example {

ExampleCameraParams ExampleCameraParams::fromParameters(plugin::Parameters& p) {
  ExampleCameraParams out;
  out.width = static_cast<int>(p.getInt("width", out.width));
  out.height = static_cast<int>(p.getInt("height", out.height));
  out.rate_hz = p.getDouble("rate_hz", out.rate_hz);
  out.depth_mm = static_cast<int>(p.getInt("depth_mm", out.depth_mm));
  out.freeze_after = p.getInt("freeze_after", out.freeze_after);
  out.repeat_after = p.getInt("repeat_after", out.repeat_after);
  out.stamp_lead_ms = p.getInt("stamp_lead_ms", out.stamp_lead_ms);
  out.max_level = static_cast<int>(p.getInt("max_level", out.max_level));
  return out;
}

void drawTestPattern(const ExampleCameraParams& params, std::uint64_t sequence, RgbdFrame& frame) {
  const int w = params.width;
  const int h = params.height;
  frame.color.width = frame.depth.width = w;
  frame.color.height = frame.depth.height = h;
  frame.color.bgr.resize(static_cast<std::size_t>(w) * h * 3);
  frame.depth.mm.resize(static_cast<std::size_t>(w) * h);
  const int side = std::max(1, std::min(w, h) / 8);
  const int sx = static_cast<int>((sequence * 4) % static_cast<std::uint64_t>(w));
  const int sy = h / 2 - side / 2;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const bool square = x >= sx && x < sx + side && y >= sy && y < sy + side;
      const int top = params.max_level;
      frame.color.bgr[3 * i + 0] = static_cast<std::uint8_t>(square ? 255 : x * top / w);
      frame.color.bgr[3 * i + 1] = static_cast<std::uint8_t>(square ? 255 : y * top / h);
      frame.color.bgr[3 * i + 2] =
          static_cast<std::uint8_t>(square ? 255 : (x + y) % 256 * top / 255);
      frame.depth.mm[i] = static_cast<std::uint16_t>(std::min(65535, params.depth_mm + y));
    }
  }
  // The first pixel carries the frame number, so no two frames in a row are the same picture
  // at any size (the square alone repeats at widths up to 4).
  for (int c = 0; c < 3; ++c) {
    frame.color.bgr[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(sequence >> (8 * c));
  }
}

ExampleCamera::ExampleCamera(const ExampleCameraParams& params, const Clock& clock)
    : clock_(clock), params_(params) {
  if (params.width < 1 || params.width > 4096) {
    throw std::invalid_argument("width must be 1..4096, got " + std::to_string(params.width));
  }
  if (params.height < 1 || params.height > 4096) {
    throw std::invalid_argument("height must be 1..4096, got " + std::to_string(params.height));
  }
  if (!(params.rate_hz > 0.0) || params.rate_hz > 1e6) {
    throw std::invalid_argument("rate_hz must be in (0, 1e6], got " +
                                std::to_string(params.rate_hz));
  }
  if (params.depth_mm < 1 || params.depth_mm > 65000) {
    throw std::invalid_argument("depth_mm must be 1..65000, got " +
                                std::to_string(params.depth_mm));
  }
  if (params.max_level < 1 || params.max_level > 255) {
    throw std::invalid_argument("max_level must be 1..255, got " +
                                std::to_string(params.max_level));
  }
  if (params.repeat_after < 0) {
    throw std::invalid_argument("repeat_after must be >= 0, got " +
                                std::to_string(params.repeat_after));
  }
  if (params.freeze_after < 0) {
    throw std::invalid_argument("freeze_after must be >= 0, got " +
                                std::to_string(params.freeze_after));
  }
  info_.name = "example:pattern";
  info_.intrinsics.width = params.width;
  info_.intrinsics.height = params.height;
  // The default intrinsics (a D435 colour stream at 640x480) scaled to the chosen size.
  info_.intrinsics.fx = 615.0 * params.width / 640.0;
  info_.intrinsics.fy = 615.0 * params.height / 480.0;
  info_.intrinsics.cx = params.width / 2.0;
  info_.intrinsics.cy = params.height / 2.0;
  info_.frame_rate_hz = params.rate_hz;
  info_.has_depth = true;
  period_ = fromSeconds(1.0 / params.rate_hz);
  start_ = clock_.now();
}

std::optional<RgbdFrame> ExampleCamera::grab(Duration /*timeout*/) {
  const Duration elapsed = clock_.now() - start_;
  if (elapsed < Duration{0}) return std::nullopt;
  std::uint64_t newest = static_cast<std::uint64_t>(elapsed / period_);
  if (params_.freeze_after > 0) {
    newest = std::min(newest, static_cast<std::uint64_t>(params_.freeze_after - 1));
  }
  if (any_sent_ && newest <= last_sent_) return std::nullopt;  // nothing new: never re-stamp
  RgbdFrame frame;
  // A broken driver (repeat_after): new numbers and stamps, the picture of one frame.
  const bool repeat =
      params_.repeat_after > 0 && newest >= static_cast<std::uint64_t>(params_.repeat_after);
  drawTestPattern(params_, repeat ? static_cast<std::uint64_t>(params_.repeat_after - 1) : newest,
                  frame);
  frame.intrinsics = info_.intrinsics;
  frame.sequence = newest;
  frame.stamp = start_ + period_ * static_cast<Duration::rep>(newest) +
                std::chrono::milliseconds(params_.stamp_lead_ms);
  any_sent_ = true;
  last_sent_ = newest;
  return frame;
}

}  // namespace laserbt::drivers::example
