#pragma once
// `laserbt bench NAME`: each benchmark prints human-readable figures and, with json=true,
// one JSON object on the last line of standard output. Returns the process exit code.

namespace laserbt::apps {

struct BenchOptions {
  bool json = false;
  const char* tree_file = nullptr;  ///< bench tick: tree to time (nullptr: the shipped default)
  int cycles = 0;          ///< bench latency: jog cycles (0: 10)
  double sim_hours = 0.0;  ///< bench soak: simulated hours (0: 1)
  double speed = 50.0;     ///< bench soak: times real time (0: as fast as possible)
};

int runTickBench(const BenchOptions& options);
int runPlanningBench(const BenchOptions& options);    ///< motion: plan-and-go over the table
int runTwistBench(const BenchOptions& options);       ///< motion: twist controller step cost
int runPerceptionBench(const BenchOptions& options);  ///< perception: per-stage frame cost
int runLatencyBench(const BenchOptions& options);     ///< daemon: frame -> command -> arm stop
int runSoakBench(const BenchOptions& options);        ///< daemon: hours of random use, memory

}  // namespace laserbt::apps
