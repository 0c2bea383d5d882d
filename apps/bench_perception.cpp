// `laserbt bench perception [--json]`: per-frame cost at 640x480 of each perception stage on
// rendered hard-set frames (fixed seed), with the classical detector and with the daemon's
// default detector ("combined"), and the plain HSV-threshold + largest-contour baseline on the
// same frames, accuracy and speed side by side; wall time and the thread CPU time (what a stage
// costs on one core, less disturbed by other load) per stage. Single-threaded
// (cv::setNumThreads(1)): the targets are for one core. Rendering is not timed.

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "apps/bench_stats.h"
#include "apps/benches.h"
#include "apps/daemon/config.h"
#include "apps/given_candidates.h"
#include "core/clock.h"
#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/dataset.h"
#include "perception/cloud_filters.h"
#include "perception/occupancy_map.h"
#include "perception/spot_detector.h"
#include "perception/spot_pipeline.h"

namespace laserbt::apps {

namespace {

constexpr int kFrames = 120;
constexpr std::uint64_t kSeed = 777;  // rendered bench frames; not a tuning seed

// Per-frame times of one stage [ms]: wall (steady clock) and thread CPU.
struct Stage {
  std::vector<double> wall_ms, cpu_ms;
  void add(Duration wall, Duration cpu) {
    wall_ms.push_back(toSeconds(wall) * 1000.0);
    cpu_ms.push_back(toSeconds(cpu) * 1000.0);
  }
  double mean() const { return apps::mean(wall_ms); }
  double p95() const { return percentile(wall_ms, 0.95); }
  double cpuMean() const { return apps::mean(cpu_ms); }
  double cpuP95() const { return percentile(cpu_ms, 0.95); }
};

// One detector and the daemon's spot path after it (steady lights, gate, point with the surface
// hint, smoothing) on its candidates, timed per frame.
struct SpotPath {
  explicit SpotPath(std::unique_ptr<perception::SpotDetector> d)
      : detector(std::move(d)), pipeline(givenCandidates(), Eigen::Isometry3d::Identity()) {}

  // Detects on frame `i`, seen from X_BaseCamera, and runs the spot path on the candidates;
  // returns the wall and CPU time of both.
  std::pair<Duration, Duration> run(drivers::RgbdFrame& frame, int i,
                                    const Eigen::Isometry3d& X_BaseCamera, const Clock& clock) {
    pipeline.setCameraPose(X_BaseCamera);  // hard-set scenes move the camera
    const Timestamp t0 = clock.now(), c0 = threadCpuNow();
    detector->detect(frame.color, candidates);
    const Timestamp t1 = clock.now(), c1 = threadCpuNow();
    // Bench frames are independent scenes, so each is given to the pipeline twice, as two
    // frames 33 ms apart, and the second (in which the gate has confirmed the spot) is timed.
    given->given = &candidates;
    frame.stamp = std::chrono::milliseconds(66 * i);
    frame.sequence = 2 * static_cast<std::uint64_t>(i) + 1;
    pipeline.process(frame);
    frame.stamp += std::chrono::milliseconds(33);
    frame.sequence += 1;
    const Timestamp t2 = clock.now(), c2 = threadCpuNow();
    present = pipeline.process(frame).present;
    const Timestamp t3 = clock.now(), c3 = threadCpuNow();
    wall_detect = t1 - t0;
    cpu_detect = c1 - c0;
    wall_point = t3 - t2;
    cpu_point = c3 - c2;
    return {wall_detect + wall_point, cpu_detect + cpu_point};
  }
  // Adds the last run's figures; `label` is that frame's ground truth.
  void record(const drivers::sim::SpotLabel& label) {
    placed += present ? 1 : 0;
    detect.add(wall_detect, cpu_detect);
    point.add(wall_point, cpu_point);
    spot_path.add(wall_detect + wall_point, cpu_detect + cpu_point);
    accuracy.add(candidates, label.visible, label.x, label.y);
  }

  std::unique_ptr<perception::SpotDetector> detector;
  GivenCandidates* given = nullptr;  // owned by the pipeline
  perception::SpotPipeline pipeline;
  std::vector<perception::SpotCandidate> candidates;
  bool present = false;
  Duration wall_detect{0}, cpu_detect{0}, wall_point{0}, cpu_point{0};
  Stage detect, point, spot_path, total;
  SpotAccuracy accuracy;
  int placed = 0;

 private:
  std::unique_ptr<perception::SpotDetector> givenCandidates() {
    auto g = std::make_unique<GivenCandidates>();
    given = g.get();
    return g;
  }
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
  SpotPath classical(perception::makeClassicalDetector());
  const std::string default_name = daemon::DaemonConfig{}.detector;
  SpotPath by_default(perception::makeSpotDetector(default_name));
  auto baseline = perception::makeHsvBaselineDetector();
  perception::CloudFilter filter;
  perception::OccupancyMap map;
  const std::vector<perception::LinkShape> arm = armShapes();
  std::vector<perception::SpotCandidate> baseline_candidates;
  perception::Points filtered;
  Stage cloud, occupancy, baseline_detect;
  SpotAccuracy baseline_acc;
  RenderedFrame f;
  for (int i = 0; i < kFrames + 1; ++i) {
    const SceneConditions conditions = sampleConditions(DatasetKind::kHard, 0.2, rng);
    f = renderConditions(conditions, renderer, rng);
    const Eigen::Isometry3d X_BaseCamera = renderer.params().X_BaseCamera;
    const auto [classical_wall, classical_cpu] = classical.run(f.frame, i, X_BaseCamera, clock);
    const Timestamp t0 = clock.now(), c0 = threadCpuNow();
    filter.filterDepth(f.frame.depth, f.frame.intrinsics, X_BaseCamera, arm, filtered);
    const Timestamp t1 = clock.now(), c1 = threadCpuNow();
    map.update(filtered, X_BaseCamera.translation());
    const Timestamp t2 = clock.now(), c2 = threadCpuNow();
    baseline->detect(f.frame.color, baseline_candidates);
    const Timestamp t3 = clock.now(), c3 = threadCpuNow();
    const auto [default_wall, default_cpu] = by_default.run(f.frame, i, X_BaseCamera, clock);
    if (i == 0) continue;  // warm-up frame: buffers are allocated here
    cloud.add(t1 - t0, c1 - c0);
    occupancy.add(t2 - t1, c2 - c1);
    baseline_detect.add(t3 - t2, c3 - c2);
    baseline_acc.add(baseline_candidates, f.spot.visible, f.spot.x, f.spot.y);
    for (SpotPath* path : {&classical, &by_default}) path->record(f.spot);
    classical.total.add(classical_wall + (t2 - t0), classical_cpu + (c2 - c0));
    by_default.total.add(default_wall + (t2 - t0), default_cpu + (c2 - c0));
  }
  auto line = [](const Stage& s) {
    std::ostringstream o;
    o << s.mean() << " / " << s.p95() << "   cpu " << s.cpuMean() << " / " << s.cpuP95();
    return o.str();
  };
  std::cout << "bench perception: " << kFrames << " rendered hard frames at 640x480 (seed " << kSeed
            << "), one thread; mean / p95 ms per frame, wall and thread CPU time\n"
            << "  detection (classical)      " << line(classical.detect) << "\n"
            << "  gate + point + smoothing   " << line(classical.point)
            << "   (steady lights, gate, "
            << "point, smoothing: SpotPipeline; a spot placed in " << classical.placed
            << " frames)\n"
            << "  spot path (both above)     " << line(classical.spot_path) << "\n"
            << "  cloud filters              " << line(cloud) << "\n"
            << "  occupancy update           " << line(occupancy) << "\n"
            << "  whole per-frame path       " << line(classical.total) << "\n"
            << "  classical: recall " << classical.accuracy.recall() << ", false positive rate "
            << classical.accuracy.fpr() << "\n"
            << "  HSV baseline: " << line(baseline_detect) << ", recall " << baseline_acc.recall()
            << ", false positive rate " << baseline_acc.fpr() << "\n"
            << "  with the daemon's default detector (" << default_name << "):\n"
            << "  detection                  " << line(by_default.detect) << "\n"
            << "  gate + point + smoothing   " << line(by_default.point) << "   (a spot placed in "
            << by_default.placed << " frames)\n"
            << "  spot path (both above)     " << line(by_default.spot_path) << "\n"
            << "  whole per-frame path       " << line(by_default.total)
            << "   (with the cloud filters and occupancy update above)\n"
            << "  " << default_name << ": recall " << by_default.accuracy.recall()
            << ", false positive rate " << by_default.accuracy.fpr() << "\n";
  if (options.json) {
    nlohmann::json j;
    j["frames"] = kFrames;
    j["seed"] = kSeed;
    auto stage = [](const Stage& s) {
      return nlohmann::json{{"mean_ms", s.mean()},
                            {"p95_ms", s.p95()},
                            {"cpu_mean_ms", s.cpuMean()},
                            {"cpu_p95_ms", s.cpuP95()}};
    };
    j["detection"] = stage(classical.detect);
    j["point_and_smoothing"] = stage(classical.point);
    j["frames_placed"] = classical.placed;
    j["spot_path"] = stage(classical.spot_path);
    j["spot_path_ms"] = classical.spot_path.mean();
    j["spot_path_cpu_ms"] = classical.spot_path.cpuMean();
    j["cloud_filters"] = stage(cloud);
    j["occupancy_update"] = stage(occupancy);
    j["total"] = stage(classical.total);
    j["classical"] = {{"ms_per_frame", classical.detect.mean()},
                      {"cpu_ms_per_frame", classical.detect.cpuMean()},
                      {"recall", classical.accuracy.recall()},
                      {"false_positive_rate", classical.accuracy.fpr()}};
    j["hsv_baseline"] = {{"ms_per_frame", baseline_detect.mean()},
                         {"cpu_ms_per_frame", baseline_detect.cpuMean()},
                         {"recall", baseline_acc.recall()},
                         {"false_positive_rate", baseline_acc.fpr()}};
    j["default_detector"] = {{"name", default_name},
                             {"detection", stage(by_default.detect)},
                             {"point_and_smoothing", stage(by_default.point)},
                             {"frames_placed", by_default.placed},
                             {"spot_path", stage(by_default.spot_path)},
                             {"total", stage(by_default.total)},
                             {"recall", by_default.accuracy.recall()},
                             {"false_positive_rate", by_default.accuracy.fpr()}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

}  // namespace laserbt::apps
