#pragma once
// `laserbt bench NAME`: each benchmark prints human-readable figures and, with json=true,
// one JSON object on the last line of standard output. Returns the process exit code.

namespace laserbt::apps {

struct BenchOptions {
  bool json = false;
  const char* tree_file = nullptr;  ///< bench tick: tree to time (nullptr: the shipped default)
};

int runTickBench(const BenchOptions& options);
int runPlanningBench(const BenchOptions& options);    ///< motion: plan-and-go over the table
int runTwistBench(const BenchOptions& options);       ///< motion: twist controller step cost
int runPerceptionBench(const BenchOptions& options);  ///< perception: per-stage frame cost

}  // namespace laserbt::apps
