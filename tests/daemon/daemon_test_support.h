#pragma once
// Shared by the daemon tests: temporary files, configs for the example plugin, and two test
// nodes that use the daemon's RobotContext (a joint jog and a node that throws).

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "apps/daemon/config.h"
#include "apps/daemon/daemon.h"
#include "bt_nodes/node_registry.h"

namespace laserbt::daemon::test {

/// A fresh folder per test under the GoogleTest temp dir.
inline std::filesystem::path testDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "laserbt_daemon" /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Writes `text` and moves the modification time forward by `bump_s` seconds so that a poll
/// sees a change even on file systems with coarse timestamps.
inline void writeFile(const std::filesystem::path& file, const std::string& text, int bump_s = 0) {
  std::filesystem::file_time_type before{};
  if (std::filesystem::exists(file)) before = std::filesystem::last_write_time(file);
  {
    std::ofstream out(file, std::ios::trunc);
    out << text;
  }
  if (bump_s > 0) {
    std::filesystem::last_write_time(file, before + std::chrono::seconds(bump_s));
  }
}

inline std::string treeXml(const std::string& id, const std::string& body) {
  return "<root BTCPP_format=\"4\" main_tree_to_execute=\"" + id + "\">\n" +
         "  <BehaviorTree ID=\"" + id + "\">\n" + body + "\n  </BehaviorTree>\n</root>\n";
}

/// A config on the example plugin; extra <param> lines for the arm and camera may be given.
inline std::string configXml(const std::filesystem::path& tree, const std::string& arm_params = "",
                             const std::string& camera_params = "", const std::string& extra = "") {
  const std::string lib = LASERBT_EXAMPLE_PLUGIN;
  return "<laserbt_daemon version=\"1\">\n"
         "  <devices>\n"
         "    <camera source=\"plugin\" library=\"" +
         lib + "\">" + camera_params + "</camera>\n" + "    <arm source=\"plugin\" library=\"" +
         lib + "\">" + arm_params + "</arm>\n" + "    <gripper source=\"plugin\" library=\"" + lib +
         "\"/>\n" +
         "  </devices>\n"
         "  <tree file=\"" +
         tree.string() + "\"/>\n" + extra + "</laserbt_daemon>\n";
}

/// Holds `velocity` on joint `joint` through RobotContext while RUNNING; clears it when halted.
class JogJointNode final : public bt::StatefulActionNode {
 public:
  JogJointNode(bt::NodeConfig config, RobotContext& context)
      : StatefulActionNode(std::move(config)), context_(context) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<int>("joint", "joint index"),
            bt::InputPort<double>("velocity", "joint velocity [rad/s]")};
  }

 protected:
  bt::NodeStatus onStart() override { return onRunning(); }
  bt::NodeStatus onRunning() override {
    const auto joint = getInput<int>("joint");
    const auto velocity = getInput<double>("velocity");
    if (!joint || !velocity) throw bt::NodeError(path(), "bad ports");
    std::vector<double> v(context_.arm().info().joint_names.size(), 0.0);
    v.at(static_cast<std::size_t>(*joint)) = *velocity;
    context_.commandJointVelocity(v);
    return bt::NodeStatus::Running;
  }
  void onHalted() override { context_.clearCommand(); }

 private:
  RobotContext& context_;
};

/// SUCCESS on its first `after` - 1 ticks, then throws a bt::NodeError.
class ThrowAfterNode final : public bt::SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;
  static bt::PortsList providedPorts() { return {bt::InputPort<int>("after", "tick that throws")}; }

 protected:
  bt::NodeStatus onTick() override {
    if (++ticks_ >= getInput<int>("after").value_or(1)) {
      throw bt::NodeError(path(), "deliberate failure on tick " + std::to_string(ticks_));
    }
    return bt::NodeStatus::Success;
  }

 private:
  int ticks_ = 0;
};

inline bt::NodeRegistry makeTestRegistry(RobotContext& context) {
  bt::NodeRegistry registry;
  bt::registerBuiltinNodes(registry);
  bt::NodeManifest jog;
  jog.id = "JogJoint";
  jog.kind = bt::NodeKind::Action;
  jog.ports = JogJointNode::providedPorts();
  registry.registerBuilder(jog, [&context](bt::NodeConfig c) -> std::unique_ptr<bt::TreeNode> {
    return std::make_unique<JogJointNode>(std::move(c), context);
  });
  registry.registerNode<ThrowAfterNode>("ThrowAfter", "throws on a chosen tick");
  return registry;
}

}  // namespace laserbt::daemon::test
