// `laserbt bench tick [--tree FILE] [--json]`: time per tick of a tree and time to load it.
// The default tree (trees/bench/tick_bench.xml) uses built-in nodes only, so BehaviorTree.CPP can
// run the same file for comparison.

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <vector>

#include "apps/benches.h"
#include "apps/registry.h"
#include "bt_nodes/xml_loader.h"

namespace laserbt::apps {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int runTickBench(const BenchOptions& options) {
  const std::string file =
      options.tree_file ? options.tree_file : LASERBT_TREES_DIR "/bench/tick_bench.xml";
  const bt::NodeRegistry registry = makeRegistry();
  const bt::XmlLoader loader(registry);
  const SteadyClock wall;
  ManualClock sim;

  // Load: parse, validate and build from the file, repeated.
  std::vector<double> load_ms;
  for (int i = 0; i < 50; ++i) {
    const Timestamp t0 = wall.now();
    bt::Tree tree = loader.buildFromFile(file, sim);
    load_ms.push_back(toSeconds(wall.now() - t0) * 1e3);
  }

  bt::Tree tree = loader.buildFromFile(file, sim);
  const std::size_t nodes = tree.nodes().size();
  // Count the nodes one tick visits (observers are off while timing).
  std::size_t visited = 0;
  {
    bt::Tree probe = loader.buildFromFile(file, sim);
    probe.tickOnce();
    const auto counting = probe.addObserver([&](const bt::StatusChange& c) {
      if (c.to != bt::NodeStatus::Idle) ++visited;
    });
    probe.tickOnce();
  }
  for (int i = 0; i < 1000; ++i) tree.tickOnce();  // warm-up
  std::vector<double> ns_per_tick;
  constexpr int kTicksPerBatch = 20000;
  for (int batch = 0; batch < 10; ++batch) {
    const Timestamp t0 = wall.now();
    for (int i = 0; i < kTicksPerBatch; ++i) {
      if (tree.tickOnce() != bt::NodeStatus::Running) {
        std::cerr << "laserbt bench tick: the tree ended; the benchmark needs a tree that keeps "
                     "running\n";
        return 2;
      }
    }
    ns_per_tick.push_back(static_cast<double>((wall.now() - t0).count()) / kTicksPerBatch);
  }
  const double tick_ns = median(ns_per_tick);
  const double per_node = tick_ns / static_cast<double>(nodes);
  const double load = median(load_ms);
  std::printf("tree              %s\n", file.c_str());
  std::printf("nodes             %zu (status changes in one tick: %zu)\n", nodes, visited);
  std::printf("ns per tick       %.0f (median of 10 batches of %d ticks)\n", tick_ns,
              kTicksPerBatch);
  std::printf("ns per node tick  %.1f\n", per_node);
  std::printf("load ms           %.3f (parse + validate + build, median of 50)\n", load);
  if (options.json) {
    const nlohmann::json out{{"tree", file},
                             {"nodes", nodes},
                             {"ns_per_tick", tick_ns},
                             {"ns_per_node_tick", per_node},
                             {"load_ms", load}};
    std::cout << out.dump() << std::endl;
  }
  return 0;
}

}  // namespace laserbt::apps
