#include "apps/registry.h"

namespace laserbt::apps {

bt::NodeRegistry makeRegistry() {
  bt::NodeRegistry registry;
  bt::registerBuiltinNodes(registry);
  return registry;
}

}  // namespace laserbt::apps
