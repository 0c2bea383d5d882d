// `laserbt bench perception [--json]`: per-frame cost at 640x480 of each perception stage on
// rendered hard-set frames (fixed seed), and the plain HSV-threshold + largest-contour baseline
// on the same frames, accuracy and speed side by side. Single-threaded (cv::setNumThreads(1)):
// the targets are for one core. Rendering is not timed.

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include "apps/benches.h"
#include "core/clock.h"
#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/dataset.h"
#include "perception/cloud_filters.h"
#include "perception/occupancy_map.h"
#include "perception/pixel_to_point.h"
#include "perception/spot_detector.h"
#include "perception/spot_smoother.h"
#include "perception/temporal_gate.h"

namespace laserbt::apps {

namespace {

constexpr int kFrames = 120;
constexpr std::uint64_t kSeed = 777;  // rendered bench frames; not a tuning seed
constexpr double kGate = 0.55;

struct Stage {
  std::vector<double> ms;
  void add(Duration d) { ms.push_back(toSeconds(d) * 1000.0); }
  double mean() const {
    double s = 0.0;
    for (double v : ms) s += v;
    return ms.empty() ? 0.0 : s / static_cast<double>(ms.size());
  }
  double p95() const {
    if (ms.empty()) return 0.0;
    std::vector<double> v = ms;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1,
                      static_cast<std::size_t>(0.95 * static_cast<double>(v.size())))];
  }
};

struct Accuracy {
  int with_spot = 0, correct = 0, without = 0, false_positives = 0;
  void add(const std::vector<perception::SpotCandidate>& c, const drivers::sim::SpotLabel& l) {
    const bool report = !c.empty() && c.front().confidence >= kGate;
    if (l.visible) {
      ++with_spot;
      if (report && std::hypot(c.front().pixel.x() - l.x, c.front().pixel.y() - l.y) <= 8.0) {
        ++correct;
      }
    } else {
      ++without;
      if (report) ++false_positives;
    }
  }
  double recall() const { return with_spot ? static_cast<double>(correct) / with_spot : 0.0; }
  double fpr() const { return without ? static_cast<double>(false_positives) / without : 0.0; }
};

// Link shapes standing in for the arm in its home pose (the bench has no robot model).
std::vector<perception::LinkShape> armShapes() {
  std::vector<perception::LinkShape> shapes;
  for (int i = 0; i < 6; ++i) {
    perception::LinkShape s;
    s.type = perception::LinkShape::Type::kCapsule;
    s.X_BaseShape.translation() = Eigen::Vector3d(0.05 * i, 0.0, 0.1 + 0.05 * i);
    s.dims = Eigen::Vector3d(0.05, 0.12, 0.0);
    shapes.push_back(s);
  }
  return shapes;
}

}  // namespace

int runPerceptionBench(const BenchOptions& options) {
  using namespace drivers::sim;
  cv::setNumThreads(1);
  const SteadyClock clock;  // benchmark timing: the one allowed use of wall time
  CameraRenderer renderer{CameraParams{}};
  std::mt19937_64 rng(kSeed);
  auto classical = perception::makeClassicalDetector();
  auto baseline = perception::makeHsvBaselineDetector();
  perception::TemporalGate gate;
  perception::SpotSmoother smoother;
  perception::CloudFilter filter;
  perception::OccupancyMap map;
  const std::vector<perception::LinkShape> arm = armShapes();
  std::vector<perception::SpotCandidate> candidates, baseline_candidates;
  perception::Points filtered;
  Stage detect, point, cloud, occupancy, total, baseline_detect;
  Accuracy classical_acc, baseline_acc;
  RenderedFrame f;
  for (int i = 0; i < kFrames + 1; ++i) {
    const SceneConditions conditions = sampleConditions(DatasetKind::kHard, 0.2, rng);
    f = renderConditions(conditions, renderer, rng);
    f.frame.stamp = std::chrono::milliseconds(33 * i);
    const Eigen::Isometry3d X_BaseCamera = renderer.params().X_BaseCamera;

    const Timestamp t0 = clock.now();
    classical->detect(f.frame.color, candidates);
    const Timestamp t1 = clock.now();
    // The gate, then pixel to point and smoothing at the best candidate (bench frames are
    // independent scenes, so the gate alone would rarely let a point through).
    gate.update(candidates);
    if (!candidates.empty()) {
      Eigen::Vector3d p;
      if (perception::pixelToBasePoint(f.frame.depth, f.frame.intrinsics, X_BaseCamera,
                                       candidates.front().pixel, p)) {
        smoother.update(p, f.frame.stamp);
      }
    }
    const Timestamp t2 = clock.now();
    filter.filterDepth(f.frame.depth, f.frame.intrinsics, X_BaseCamera, arm, filtered);
    const Timestamp t3 = clock.now();
    map.update(filtered, X_BaseCamera.translation());
    const Timestamp t4 = clock.now();
    baseline->detect(f.frame.color, baseline_candidates);
    const Timestamp t5 = clock.now();
    if (i == 0) continue;  // warm-up frame: buffers are allocated here
    detect.add(t1 - t0);
    point.add(t2 - t1);
    cloud.add(t3 - t2);
    occupancy.add(t4 - t3);
    total.add(t4 - t0);
    baseline_detect.add(t5 - t4);
    classical_acc.add(candidates, f.spot);
    baseline_acc.add(baseline_candidates, f.spot);
  }
  std::cout << "bench perception: " << kFrames << " rendered hard frames at 640x480 (seed " << kSeed
            << "), one thread; mean / p95 ms per frame\n"
            << "  detection (classical)      " << detect.mean() << " / " << detect.p95() << "\n"
            << "  gate + point + smoothing   " << point.mean() << " / " << point.p95() << "\n"
            << "  cloud filters              " << cloud.mean() << " / " << cloud.p95() << "\n"
            << "  occupancy update           " << occupancy.mean() << " / " << occupancy.p95()
            << "\n"
            << "  whole per-frame path       " << total.mean() << " / " << total.p95() << "\n"
            << "  classical: recall " << classical_acc.recall() << ", false positive rate "
            << classical_acc.fpr() << "\n"
            << "  HSV baseline: " << baseline_detect.mean() << " ms, recall "
            << baseline_acc.recall() << ", false positive rate " << baseline_acc.fpr() << "\n";
  if (options.json) {
    nlohmann::json j;
    j["frames"] = kFrames;
    j["seed"] = kSeed;
    auto stage = [](const Stage& s) {
      return nlohmann::json{{"mean_ms", s.mean()}, {"p95_ms", s.p95()}};
    };
    j["detection"] = stage(detect);
    j["point_and_smoothing"] = stage(point);
    j["spot_path_ms"] = detect.mean() + point.mean();
    j["cloud_filters"] = stage(cloud);
    j["occupancy_update"] = stage(occupancy);
    j["total"] = stage(total);
    j["classical"] = {{"ms_per_frame", detect.mean()},
                      {"recall", classical_acc.recall()},
                      {"false_positive_rate", classical_acc.fpr()}};
    j["hsv_baseline"] = {{"ms_per_frame", baseline_detect.mean()},
                         {"recall", baseline_acc.recall()},
                         {"false_positive_rate", baseline_acc.fpr()}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

}  // namespace laserbt::apps
