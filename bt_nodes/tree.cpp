#include "bt_nodes/tree.h"

namespace laserbt::bt {

Tree::Tree(std::unique_ptr<TreeNode> root, std::vector<Blackboard::Ptr> blackboards,
           std::string main_tree_id)
    : root_(std::move(root)),
      blackboards_(std::move(blackboards)),
      main_tree_id_(std::move(main_tree_id)),
      observers_(std::make_shared<ObserverList>()) {
  if (!root_ || blackboards_.empty())
    throw std::invalid_argument("a tree needs a root node and a blackboard");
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
    observers_->items.clear();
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
  // Completed children of a halted control keep their status until reset; clear them too. A node
  // can still be RUNNING under a parent that threw before it became RUNNING: halt it here.
  for (TreeNode* n : nodes_) n->haltNode();
}

TreeNode* Tree::findNode(std::string_view path) const {
  for (TreeNode* n : nodes_) {
    if (n->path() == path) return n;
  }
  return nullptr;
}

Subscription Tree::addObserver(StatusObserver observer) {
  const std::uint64_t id = observers_->next_id++;
  observers_->items.emplace_back(id, std::move(observer));
  return Subscription(observers_, id);
}

Subscription& Subscription::operator=(Subscription&& other) noexcept {
  if (this != &other) {
    reset();
    list_ = std::move(other.list_);
    id_ = other.id_;
    other.id_ = 0;
  }
  return *this;
}

Subscription::~Subscription() { reset(); }

void Subscription::reset() {
  if (auto list = list_.lock()) {
    auto& items = list->items;
    for (auto it = items.begin(); it != items.end(); ++it) {
      if (it->first == id_) {
        items.erase(it);
        break;
      }
    }
  }
  list_.reset();
  id_ = 0;
}

}  // namespace laserbt::bt
