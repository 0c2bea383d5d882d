// `laserbt bench detectors [--detector NAME]... [--dataset DIR]... [--frames N] [--rounds R]
// [--json]`: detection cost of named detectors side by side on the same preloaded frames, so
// that a speed claim ("under 3 ms per 640x480 frame on one core") holds up on a loaded machine:
// - one thread (cv::setNumThreads(1)) and thread CPU time per detect() call, so time the
//   process spends waiting for a core does not count;
// - frames decoded or rendered up front, so neither PNG decoding nor rendering is timed;
// - every detector warmed up on a few frames (buffers, the network's first run), then R rounds
//   in each of which every detector runs over all frames once, the detector order rotated by
//   one each round: a detector is not always the one running on a cold cache or first after a
//   burst of load, and the median over rounds drops a round that a burst slowed down.
// Accuracy (best candidate, gate 0.55, within 8 px: bench perception's rule) is counted in the
// first round, so that it is a figure of the frames, not of the number of rounds.

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "apps/bench_stats.h"
#include "apps/benches.h"
#include "apps/csv_file.h"
#include "core/clock.h"
#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/dataset.h"
#include "perception/spot_detector.h"

namespace laserbt::apps {

namespace {

constexpr int kRenderedFrames = 120;
constexpr std::uint64_t kSeed = 777;  // bench perception's frames; not a tuning seed
constexpr int kWarmupFrames = 5;
constexpr const char* kPrefix = "laserbt bench detectors: ";

// One preloaded frame: the colour image and its spot label.
struct Frame {
  drivers::ColorImage image;
  bool visible = false;
  double x = 0.0, y = 0.0;  // spot centre [px] when visible
};

// The first `limit` frames of the labelled folders `dirs`, pooled in order. Every labels.csv is
// read before any image, so a broken later folder costs no decoding. False with a message
// naming the file in `error`.
bool loadDatasets(const std::vector<std::string>& dirs, std::size_t limit,
                  std::vector<Frame>& frames, std::string& error) {
  std::vector<std::vector<ImageLabel>> labels(dirs.size());
  for (std::size_t d = 0; d < dirs.size(); ++d) {
    if (!readLabels(std::filesystem::path(dirs[d]) / "labels.csv", labels[d], error)) return false;
  }
  for (std::size_t d = 0; d < dirs.size(); ++d) {
    for (const ImageLabel& l : labels[d]) {
      if (frames.size() == limit) return true;
      const std::string path = (std::filesystem::path(dirs[d]) / l.image).string();
      const cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
      if (bgr.empty()) {
        error = std::string(kPrefix) + "error: cannot read image " + path;
        return false;
      }
      Frame f;
      f.image.width = bgr.cols;
      f.image.height = bgr.rows;
      f.image.bgr.assign(bgr.data, bgr.data + bgr.total() * 3);
      f.visible = l.visible;
      f.x = l.x;
      f.y = l.y;
      frames.push_back(std::move(f));
    }
  }
  return true;
}

// The first `limit` of bench perception's 120 rendered hard-set frames: same renderer, seed and
// sampling. Bench perception renders one more frame first, as its warm-up; it is rendered and
// dropped here too, so that both benches judge the same frames.
std::vector<Frame> renderFrames(std::size_t limit) {
  using namespace drivers::sim;
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(kSeed);
  std::vector<Frame> frames;
  const std::size_t n = std::min<std::size_t>(limit, kRenderedFrames);
  for (std::size_t i = 0; i < n + 1; ++i) {
    const SceneConditions conditions = sampleConditions(DatasetKind::kHard, 0.2, rng);
    RenderedFrame r = renderConditions(conditions, renderer, rng);
    if (i == 0) continue;
    Frame f;
    f.image = std::move(r.frame.color);
    f.visible = r.spot.visible;
    f.x = r.spot.x;
    f.y = r.spot.y;
    frames.push_back(std::move(f));
  }
  return frames;
}

// One detector's figures over all rounds.
struct Timed {
  std::unique_ptr<perception::SpotDetector> detector;
  std::vector<double> frame_ms;  // thread CPU time of every timed detect() [ms]
  std::vector<double> round_ms;  // mean per frame of each round [ms]
  SpotAccuracy accuracy;         // first round
};

// One pass of `t` over `frames` from a fresh stream; adds the round mean and, on the first
// round, the accuracy. Only detect() is inside the clock readings.
void timedPass(Timed& t, const std::vector<Frame>& frames, bool first_round,
               std::vector<perception::SpotCandidate>& candidates) {
  t.detector->reset();  // "+motion" detectors see the frames as one stream, every round the same
  double sum_ms = 0.0;
  for (const Frame& f : frames) {
    const Timestamp c0 = threadCpuNow();
    t.detector->detect(f.image, candidates);
    const Timestamp c1 = threadCpuNow();
    const double ms = toSeconds(c1 - c0) * 1000.0;
    sum_ms += ms;
    t.frame_ms.push_back(ms);
    if (first_round) t.accuracy.add(candidates, f.visible, f.x, f.y);
  }
  t.round_ms.push_back(sum_ms / static_cast<double>(frames.size()));
}

}  // namespace

int runDetectorsBench(const BenchOptions& options) {
  if (options.rounds < 1) {
    std::cerr << kPrefix << "error: --rounds must be at least 1, got " << options.rounds << "\n";
    return 2;
  }
  if (options.frames && *options.frames < 1) {
    std::cerr << kPrefix << "error: --frames must be at least 1, got " << *options.frames << "\n";
    return 2;
  }
  const std::vector<std::string> names =
      options.detectors.empty() ? std::vector<std::string>{"classical", "learned", "combined"}
                                : options.detectors;
  std::vector<Timed> timed;
  for (const std::string& name : names) {
    Timed t;
    try {
      t.detector = perception::makeSpotDetector(name);
    } catch (const std::invalid_argument& e) {
      std::cerr << kPrefix << e.what() << "\n";
      return 2;
    }
    timed.push_back(std::move(t));
  }

  const std::size_t limit =
      options.frames ? static_cast<std::size_t>(*options.frames) : static_cast<std::size_t>(-1);
  std::vector<Frame> frames;
  std::string source;
  if (options.datasets.empty()) {
    frames = renderFrames(limit);
    source = "rendered hard frames, seed " + std::to_string(kSeed);
  } else {
    std::string error;
    if (!loadDatasets(options.datasets, limit, frames, error)) {
      std::cerr << error << "\n";
      return 2;
    }
    for (const std::string& dir : options.datasets) source += (source.empty() ? "" : ", ") + dir;
    if (frames.empty()) {
      std::cerr << kPrefix << "error: no images in " << source << "\n";
      return 2;
    }
  }

  // The targets are for one core; OpenCV's own threads would also hide in thread CPU time.
  cv::setNumThreads(1);
  const int rounds = options.rounds;
  const std::size_t warmup = std::min<std::size_t>(kWarmupFrames, frames.size());
  std::vector<perception::SpotCandidate> candidates;
  for (Timed& t : timed) {
    for (std::size_t i = 0; i < warmup; ++i) t.detector->detect(frames[i].image, candidates);
    // Reserved up front: the timed loop does not grow these.
    t.frame_ms.reserve(frames.size() * static_cast<std::size_t>(rounds));
    t.round_ms.reserve(static_cast<std::size_t>(rounds));
  }
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t k = 0; k < timed.size(); ++k) {
      timedPass(timed[(static_cast<std::size_t>(r) + k) % timed.size()], frames, r == 0,
                candidates);
    }
  }

  std::cout << "bench detectors: " << frames.size() << " frames (" << source << "), " << rounds
            << " rounds, one thread, thread CPU time; per detector ms per frame: median and "
               "min of the round means, p95 of all frames\n";
  nlohmann::json detectors = nlohmann::json::array();
  for (const Timed& t : timed) {
    nlohmann::json d;
    d["name"] = t.detector->name();
    d["cpu_ms_per_frame"] = percentile(t.round_ms, 0.5);
    d["cpu_ms_per_frame_min"] = *std::min_element(t.round_ms.begin(), t.round_ms.end());
    d["cpu_p95_ms"] = percentile(t.frame_ms, 0.95);
    d["recall"] = t.accuracy.recall();
    d["false_positive_rate"] = t.accuracy.fpr();
    d["frames_with_spot"] = t.accuracy.with_spot;
    d["frames_without_spot"] = t.accuracy.without;
    std::cout << "  " << std::left << std::setw(24) << t.detector->name() << std::right
              << std::fixed << std::setprecision(3) << " median "
              << d["cpu_ms_per_frame"].get<double>() << "  min "
              << d["cpu_ms_per_frame_min"].get<double>() << "  p95 "
              << d["cpu_p95_ms"].get<double>() << "   recall " << t.accuracy.recall()
              << ", false positive rate " << t.accuracy.fpr() << "\n"
              << std::defaultfloat;
    detectors.push_back(d);
  }
  if (options.json) {
    nlohmann::json j;
    j["frames"] = frames.size();
    j["rounds"] = rounds;
    j["source"] = source;
    j["detectors"] = detectors;
    std::cout << j.dump() << "\n";
  }
  return 0;
}

}  // namespace laserbt::apps
