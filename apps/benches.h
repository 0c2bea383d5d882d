#pragma once
// `laserbt bench NAME`: each benchmark prints human-readable figures and, with json=true,
// one JSON object on the last line of standard output. Returns the process exit code.

#include <optional>
#include <string>
#include <vector>

namespace laserbt::apps {

struct BenchOptions {
  bool json = false;
  const char* tree_file = nullptr;  ///< bench tick: tree to time (nullptr: the shipped default)
  int cycles = 0;          ///< bench latency: jog cycles (0: 10)
  double sim_hours = 0.0;  ///< bench soak: simulated hours (0: 1)
  double speed = 50.0;     ///< bench soak: times real time (0: as fast as possible)
  /// bench detectors: detector names for perception::makeSpotDetector, in this order
  /// (empty: classical, learned, combined).
  std::vector<std::string> detectors;
  /// bench detectors: labelled folders (labels.csv "image,x,y,visible"), pooled in this order
  /// (empty: 120 rendered hard-set frames, seed 777, as bench perception).
  std::vector<std::string> datasets;
  std::optional<int> frames;  ///< bench detectors: keep the first N frames, N >= 1 (none: all)
  int rounds = 5;             ///< bench detectors: timed rounds over all frames, >= 1
};

int runTickBench(const BenchOptions& options);
int runPlanningBench(const BenchOptions& options);    ///< motion: plan-and-go over the table
int runTwistBench(const BenchOptions& options);       ///< motion: twist controller step cost
int runPerceptionBench(const BenchOptions& options);  ///< perception: per-stage frame cost
int runDetectorsBench(const BenchOptions& options);   ///< perception: detectors side by side
int runLatencyBench(const BenchOptions& options);     ///< daemon: frame -> command -> arm stop
int runSoakBench(const BenchOptions& options);        ///< daemon: hours of random use, memory

}  // namespace laserbt::apps
