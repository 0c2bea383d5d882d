// libFuzzer target for the tree loader: any bytes must give diagnostics or a tree, never a
// crash, a hang or a leak. Built as a real fuzzer with -DLASERBT_FUZZ=ON (clang); otherwise as
// a replay program that feeds every file of a corpus folder once (run by ctest).

#include <cstddef>
#include <cstdint>
#include <string>

#include "bt_nodes/xml_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const laserbt::bt::NodeRegistry registry = [] {
    laserbt::bt::NodeRegistry r;
    laserbt::bt::registerBuiltinNodes(r);
    return r;
  }();
  laserbt::bt::LoadOptions options;
  options.include_roots.clear();
  const laserbt::bt::XmlLoader loader(registry, options);
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto report = loader.validateText(text, "<fuzz>");
  if (report.ok()) {
    // A valid tree must also build and survive a few ticks.
    laserbt::ManualClock clock;
    try {
      auto tree = loader.buildFromText(text, clock);
      for (int i = 0; i < 20; ++i) {
        if (tree.tickOnce() != laserbt::bt::NodeStatus::Running) break;
        clock.advance(std::chrono::milliseconds(10));
      }
    } catch (const laserbt::bt::NodeError&) {
      // A node failing at run time (e.g. a script reading a missing key) is a normal outcome.
    }
  }
  return 0;
}
