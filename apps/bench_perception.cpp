// `laserbt bench perception [--json]`: per-frame cost at 640x480 of each perception stage on
// rendered hard-set frames (fixed seed), with the classical detector and with the daemon's
// default detector ("combined"), and the plain HSV-threshold + largest-contour baseline on the
// same frames, accuracy and speed side by side; wall time and the thread CPU time (what a stage
// costs on one core, less disturbed by other load) per stage. Single-threaded
// (cv::setNumThreads(1)): the targets are for one core. Rendering is not timed.

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <iostream>
#include <random>
#include <sstream>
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
constexpr double kGate = 0.55;

// Thread CPU time of the calling thread (benchmarks may read system clocks): what a stage
// costs on one core, unlike wall time on a loaded machine.
Timestamp threadCpuNow() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return std::chrono::seconds(t.tv_sec) + std::chrono::nanoseconds(t.tv_nsec);
}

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
  const std::string default_name = daemon::DaemonConfig{}.detector;
  auto by_default = perception::makeSpotDetector(default_name);
  // The daemon's spot path after detection (steady lights, gate, point with the surface hint,
  // smoothing), on the classical candidates of each frame, and on the default detector's.
  auto given = std::make_unique<GivenCandidates>();
  GivenCandidates* given_candidates = given.get();
  perception::SpotPipeline pipeline(std::move(given), renderer.params().X_BaseCamera);
  auto given_default = std::make_unique<GivenCandidates>();
  GivenCandidates* given_default_candidates = given_default.get();
  perception::SpotPipeline default_pipeline(std::move(given_default),
                                            renderer.params().X_BaseCamera);
  int placed = 0, default_placed = 0;
  perception::CloudFilter filter;
  perception::OccupancyMap map;
  const std::vector<perception::LinkShape> arm = armShapes();
  std::vector<perception::SpotCandidate> candidates, baseline_candidates, default_candidates;
  perception::Points filtered;
  Stage detect, point, spot_path, cloud, occupancy, total, baseline_detect;
  Stage default_detect, default_point, default_spot_path, default_total;
  Accuracy classical_acc, baseline_acc, default_acc;
  RenderedFrame f;
  for (int i = 0; i < kFrames + 1; ++i) {
    const SceneConditions conditions = sampleConditions(DatasetKind::kHard, 0.2, rng);
    f = renderConditions(conditions, renderer, rng);
    const Eigen::Isometry3d X_BaseCamera = renderer.params().X_BaseCamera;

    const Timestamp t0 = clock.now(), c0 = threadCpuNow();
    classical->detect(f.frame.color, candidates);
    const Timestamp t1 = clock.now(), c1 = threadCpuNow();
    // Bench frames are independent scenes, so each is given to the pipeline twice, as two
    // frames 33 ms apart, and the second (in which the gate has confirmed the spot) is timed.
    given_candidates->given = &candidates;
    f.frame.stamp = std::chrono::milliseconds(66 * i);
    f.frame.sequence = 2 * i + 1;
    pipeline.process(f.frame);
    f.frame.stamp += std::chrono::milliseconds(33);
    f.frame.sequence += 1;
    const Timestamp t1b = clock.now(), c1b = threadCpuNow();
    const bool present = pipeline.process(f.frame).present;
    const Timestamp t2 = clock.now(), c2 = threadCpuNow();
    filter.filterDepth(f.frame.depth, f.frame.intrinsics, X_BaseCamera, arm, filtered);
    const Timestamp t3 = clock.now(), c3 = threadCpuNow();
    map.update(filtered, X_BaseCamera.translation());
    const Timestamp t4 = clock.now(), c4 = threadCpuNow();
    baseline->detect(f.frame.color, baseline_candidates);
    const Timestamp t5 = clock.now(), c5 = threadCpuNow();
    by_default->detect(f.frame.color, default_candidates);
    const Timestamp t6 = clock.now(), c6 = threadCpuNow();
    given_default_candidates->given = &default_candidates;
    f.frame.stamp = std::chrono::milliseconds(66 * i);
    f.frame.sequence = 2 * i + 1;
    default_pipeline.process(f.frame);
    f.frame.stamp += std::chrono::milliseconds(33);
    f.frame.sequence += 1;
    const Timestamp t6b = clock.now(), c6b = threadCpuNow();
    const bool default_present = default_pipeline.process(f.frame).present;
    const Timestamp t7 = clock.now(), c7 = threadCpuNow();
    if (i == 0) continue;  // warm-up frame: buffers are allocated here
    placed += present ? 1 : 0;
    detect.add(t1 - t0, c1 - c0);
    point.add(t2 - t1b, c2 - c1b);
    spot_path.add((t1 - t0) + (t2 - t1b), (c1 - c0) + (c2 - c1b));
    cloud.add(t3 - t2, c3 - c2);
    occupancy.add(t4 - t3, c4 - c3);
    total.add(t4 - t0, c4 - c0);
    baseline_detect.add(t5 - t4, c5 - c4);
    classical_acc.add(candidates, f.spot);
    baseline_acc.add(baseline_candidates, f.spot);
    default_placed += default_present ? 1 : 0;
    default_detect.add(t6 - t5, c6 - c5);
    default_point.add(t7 - t6b, c7 - c6b);
    default_spot_path.add((t6 - t5) + (t7 - t6b), (c6 - c5) + (c7 - c6b));
    default_total.add((t6 - t5) + (t7 - t6b) + (t4 - t2), (c6 - c5) + (c7 - c6b) + (c4 - c2));
    default_acc.add(default_candidates, f.spot);
  }
  auto line = [](const Stage& s) {
    std::ostringstream o;
    o << s.mean() << " / " << s.p95() << "   cpu " << s.cpuMean() << " / " << s.cpuP95();
    return o.str();
  };
  std::cout << "bench perception: " << kFrames << " rendered hard frames at 640x480 (seed " << kSeed
            << "), one thread; mean / p95 ms per frame, wall and thread CPU time\n"
            << "  detection (classical)      " << line(detect) << "\n"
            << "  gate + point + smoothing   " << line(point) << "   (steady lights, gate, "
            << "point, smoothing: SpotPipeline; a spot placed in " << placed << " frames)\n"
            << "  spot path (both above)     " << line(spot_path) << "\n"
            << "  cloud filters              " << line(cloud) << "\n"
            << "  occupancy update           " << line(occupancy) << "\n"
            << "  whole per-frame path       " << line(total) << "\n"
            << "  classical: recall " << classical_acc.recall() << ", false positive rate "
            << classical_acc.fpr() << "\n"
            << "  HSV baseline: " << line(baseline_detect) << ", recall " << baseline_acc.recall()
            << ", false positive rate " << baseline_acc.fpr() << "\n"
            << "  with the daemon's default detector (" << default_name << "):\n"
            << "  detection                  " << line(default_detect) << "\n"
            << "  gate + point + smoothing   " << line(default_point) << "   (a spot placed in "
            << default_placed << " frames)\n"
            << "  spot path (both above)     " << line(default_spot_path) << "\n"
            << "  whole per-frame path       " << line(default_total)
            << "   (with the cloud filters and occupancy update above)\n"
            << "  " << default_name << ": recall " << default_acc.recall()
            << ", false positive rate " << default_acc.fpr() << "\n";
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
    j["detection"] = stage(detect);
    j["point_and_smoothing"] = stage(point);
    j["frames_placed"] = placed;
    j["spot_path"] = stage(spot_path);
    j["spot_path_ms"] = spot_path.mean();
    j["spot_path_cpu_ms"] = spot_path.cpuMean();
    j["cloud_filters"] = stage(cloud);
    j["occupancy_update"] = stage(occupancy);
    j["total"] = stage(total);
    j["classical"] = {{"ms_per_frame", detect.mean()},
                      {"cpu_ms_per_frame", detect.cpuMean()},
                      {"recall", classical_acc.recall()},
                      {"false_positive_rate", classical_acc.fpr()}};
    j["hsv_baseline"] = {{"ms_per_frame", baseline_detect.mean()},
                         {"cpu_ms_per_frame", baseline_detect.cpuMean()},
                         {"recall", baseline_acc.recall()},
                         {"false_positive_rate", baseline_acc.fpr()}};
    j["default_detector"] = {{"name", default_name},
                             {"detection", stage(default_detect)},
                             {"point_and_smoothing", stage(default_point)},
                             {"frames_placed", default_placed},
                             {"spot_path", stage(default_spot_path)},
                             {"total", stage(default_total)},
                             {"recall", default_acc.recall()},
                             {"false_positive_rate", default_acc.fpr()}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

}  // namespace laserbt::apps
