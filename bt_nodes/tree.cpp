#include "bt_nodes/tree.h"

namespace laserbt::bt {

Tree::Tree(std::unique_ptr<TreeNode> root, std::vector<Blackboard::Ptr> blackboards, std::string main_tree_id)
    : root_(std::move(root)),
      blackboards_(std::move(blackboards)),
      main_tree_id_(std::move(main_tree_id)),
      observers_(std::make_unique<std::vector<StatusObserver>>()) {
  if (!root_ || blackboards_.empty()) throw std::invalid_argument("a tree needs a root node and a blackboard");
  root_->forEach([this](TreeNode& n) {
    nodes_.push_back(&n);
    n.setObservers(observers_.get());
  });
}

Tree::Tree(Tree&&) noexcept = default;
Tree& Tree::operator=(Tree&&) noexcept = default;

Tree::~Tree() {
  if (root_) {
    // Nothing may keep running once the tree is gone. Observers may already be gone too.
    observers_->clear();
    try {
      haltTree();
    } catch (...) {
    }
  }
}

NodeStatus Tree::tickOnce() {
  try {
    return root_->executeTick();
  } catch (...) {
    try {
      haltTree();
    } catch (...) {
    }
    throw;
  }
}

void Tree::haltTree() {
  root_->haltNode();
  // Completed children of a halted control keep their status until reset; clear them too.
  for (TreeNode* n : nodes_) {
    if (n->status() != NodeStatus::Running) n->resetStatus();
  }
}

TreeNode* Tree::findNode(std::string_view path) const {
  for (TreeNode* n : nodes_) {
    if (n->path() == path) return n;
  }
  return nullptr;
}

void Tree::addObserver(StatusObserver observer) { observers_->push_back(std::move(observer)); }

}  // namespace laserbt::bt
