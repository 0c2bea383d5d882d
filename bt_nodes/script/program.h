#pragma once
// The parsed form of a script: a flat array of nodes that refer to each other by index.
// Runs of one left-associative operator level ("a + b - c + d", "a && b && c") are one Chain
// node with a list of operands, so that long flat expressions do not make a deep tree and the
// evaluator's recursion depth follows the real nesting of the source.

#include <cstdint>
#include <string>
#include <vector>

#include "bt_nodes/script/script.h"

namespace laserbt::bt::script::detail {

enum class NodeKind : uint8_t {
  Constant,  // a: index in constants
  Variable,  // a: index in names
  Negate,    // a: operand node
  Not,       // a: operand node
  Chain,     // items[a .. a+b): first operand, then (op, operand) pairs; left to right
  And,       // items[a .. a+b): operands; short-circuit
  Or,        // items[a .. a+b): operands; short-circuit
  Ternary,   // a: condition, b: value if truthy, c: value otherwise
  Assign,    // a: index in names, b: value node, assign: the operator
};

enum class BinaryOp : uint8_t { Add, Sub, Mul, Div, Mod, Concat, Eq, Ne, Lt, Le, Gt, Ge };

enum class AssignOp : uint8_t { Create, Set, Add, Sub, Mul, Div };

const char* spelling(BinaryOp op);
const char* spelling(AssignOp op);

struct Node {
  NodeKind kind = NodeKind::Constant;
  AssignOp assign = AssignOp::Set;
  uint32_t a = 0;
  uint32_t b = 0;
  uint32_t c = 0;
};

struct ChainItem {
  BinaryOp op = BinaryOp::Add;  // operator before this operand (unused for the first)
  uint32_t node = 0;
};

struct Program {
  std::string source;
  std::vector<Node> nodes;
  std::vector<ChainItem> items;
  std::vector<Value> constants;
  std::vector<std::string> names;  // names[i] is variables[i].name
  std::vector<Script::VariableUse> variables;
  std::vector<uint32_t> statements;  // root node of each statement, in order
};

}  // namespace laserbt::bt::script::detail
