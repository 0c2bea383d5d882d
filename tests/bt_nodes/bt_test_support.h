#pragma once
// Shared helpers of the behaviour-tree engine suites: a registry with the built-in nodes plus two
// instrumented test nodes, a manual clock, and a loader.
//
//   Probe  synchronous action; counts its ticks and returns its `result` port (text status).
//   Async  StatefulActionNode; returns RUNNING `running_ticks` times, then `result`; counts
//          starts, ticks and onHalted() calls.
//
// Counts are kept per node name (the XML `name` attribute), so give every instrumented node a
// distinct name.

#include <chrono>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "bt_nodes/node_registry.h"
#include "bt_nodes/xml_loader.h"
#include "core/clock.h"

namespace laserbt::bt::testing {

struct Calls {
  int ticks = 0;   ///< every tick of the node
  int starts = 0;  ///< Async: onStart() calls
  int halts = 0;   ///< Async: onHalted() calls
};

class Recorder {
 public:
  Calls& operator[](const std::string& name) { return calls_[name]; }
  int ticks(const std::string& name) const { return get(name).ticks; }
  int starts(const std::string& name) const { return get(name).starts; }
  int halts(const std::string& name) const { return get(name).halts; }
  /// Names of ticked nodes in tick order.
  std::vector<std::string> order;

 private:
  Calls get(const std::string& name) const {
    const auto it = calls_.find(name);
    return it == calls_.end() ? Calls{} : it->second;
  }
  std::map<std::string, Calls> calls_;
};

inline NodeStatus statusFromPort(const TreeNode& node) {
  const auto text = node.getInput<std::string>("result");
  if (!text) throw std::runtime_error(text.error());
  const auto status = parseNodeStatus(*text);
  if (!status) throw std::runtime_error("bad result '" + *text + "'");
  return *status;
}

class AsyncNode final : public StatefulActionNode {
 public:
  AsyncNode(NodeConfig config, Recorder* recorder)
      : StatefulActionNode(std::move(config)), recorder_(recorder) {}
  static PortsList providedPorts() {
    return {InputPort<int>("running_ticks", 1, "ticks that return RUNNING before the result"),
            InputPort<std::string>("result", "SUCCESS", "status returned at the end")};
  }

 protected:
  NodeStatus onStart() override {
    Calls& c = (*recorder_)[name()];
    ++c.starts;
    ++c.ticks;
    recorder_->order.push_back(name());
    remaining_ = getInput<int>("running_ticks").value();
    return remaining_ == 0 ? statusFromPort(*this) : NodeStatus::Running;
  }
  NodeStatus onRunning() override {
    ++(*recorder_)[name()].ticks;
    recorder_->order.push_back(name());
    return --remaining_ <= 0 ? statusFromPort(*this) : NodeStatus::Running;
  }
  void onHalted() override { ++(*recorder_)[name()].halts; }

 private:
  Recorder* recorder_;
  int remaining_ = 0;
};

inline void registerTestNodes(NodeRegistry& registry, Recorder& recorder) {
  registry.registerSimpleAction("Probe",
                                [&recorder](TreeNode& node) {
                                  ++recorder[node.name()].ticks;
                                  recorder.order.push_back(node.name());
                                  return statusFromPort(node);
                                },
                                {InputPort<std::string>("result", "SUCCESS", "status to return")});
  NodeManifest async;
  async.id = "Async";
  async.kind = NodeKind::Action;
  async.ports = AsyncNode::providedPorts();
  registry.registerBuilder(std::move(async), [&recorder](NodeConfig config) {
    return std::make_unique<AsyncNode>(std::move(config), &recorder);
  });
}

/// `<root BTCPP_format="4"><BehaviorTree ID="Main"> body </BehaviorTree></root>`.
inline std::string mainTree(std::string_view body) {
  return "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"Main\">\n" + std::string(body) +
         "\n</BehaviorTree>\n</root>\n";
}

/// Built-in and test nodes on a manual clock.
struct Harness {
  Harness() {
    registerBuiltinNodes(registry);
    registerTestNodes(registry, rec);
  }
  Tree build(std::string_view body, Blackboard::Ptr blackboard = nullptr) {
    return loader.buildFromText(mainTree(body), clock, std::move(blackboard));
  }
  Tree buildXml(std::string_view xml, Blackboard::Ptr blackboard = nullptr) {
    return loader.buildFromText(xml, clock, std::move(blackboard));
  }
  void advanceMs(int ms) { clock.advance(std::chrono::milliseconds(ms)); }
  void setMs(int ms) { clock.set(std::chrono::milliseconds(ms)); }

  NodeRegistry registry;
  Recorder rec;
  ManualClock clock;
  XmlLoader loader{registry};
};

}  // namespace laserbt::bt::testing
