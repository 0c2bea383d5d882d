// Script::evaluate: a tree walk over the parsed program. Every node evaluates into a caller's
// scratch Value, or hands back a pointer to a constant of the program, so that numeric and
// boolean expressions run without allocating.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

#include "bt_nodes/script/lexer.h"
#include "bt_nodes/script/number.h"
#include "bt_nodes/script/program.h"
#include "bt_nodes/script/script.h"

namespace laserbt::bt::script {
namespace detail {
namespace {

struct Number {
  bool is_int = true;
  int64_t i = 0;
  double d = 0.0;
  double real() const { return is_int ? static_cast<double>(i) : d; }
};

Number fromInt(int64_t i) { return Number{true, i, 0.0}; }
Number fromDouble(double d) { return Number{false, 0, d}; }

// Exact comparison, also between an Int and a Double beyond 2^53.
enum class Order { Less, Equal, Greater, Unordered };

Order compareIntDouble(int64_t i, double d) {
  if (std::isnan(d)) {
    return Order::Unordered;
  }
  constexpr double kTwo63 = 9223372036854775808.0;
  if (d >= kTwo63) {
    return Order::Less;
  }
  if (d < -kTwo63) {
    return Order::Greater;
  }
  const double whole = std::trunc(d);
  const auto w = static_cast<int64_t>(whole);
  if (i != w) {
    return i < w ? Order::Less : Order::Greater;
  }
  const double fraction = d - whole;
  if (fraction == 0.0) {
    return Order::Equal;
  }
  return fraction > 0.0 ? Order::Less : Order::Greater;
}

Order flip(Order o) {
  if (o == Order::Less) {
    return Order::Greater;
  }
  if (o == Order::Greater) {
    return Order::Less;
  }
  return o;
}

Order compare(const Number& a, const Number& b) {
  if (a.is_int && b.is_int) {
    return a.i < b.i ? Order::Less : (a.i > b.i ? Order::Greater : Order::Equal);
  }
  if (a.is_int) {
    return compareIntDouble(a.i, b.d);
  }
  if (b.is_int) {
    return flip(compareIntDouble(b.i, a.d));
  }
  if (a.d < b.d) {
    return Order::Less;
  }
  if (a.d > b.d) {
    return Order::Greater;
  }
  if (a.d == b.d) {
    return Order::Equal;
  }
  return Order::Unordered;
}

// A number held directly, or a string whose whole text is a number.
bool numberOfString(const std::string& text, Number& out) {
  Value parsed;
  if (parseNumber(text, /*allow_sign=*/true, parsed) != NumberStatus::Ok) {
    return false;
  }
  out = parsed.type() == Value::Type::Int ? fromInt(parsed.asInt()) : fromDouble(parsed.asDouble());
  return true;
}

inline bool numberOf(const Value& v, Number& out) {
  switch (v.type()) {
    case Value::Type::Int:
      out = fromInt(v.asInt());
      return true;
    case Value::Type::Double:
      out = fromDouble(v.asDouble());
      return true;
    case Value::Type::String:
      return numberOfString(v.asString(), out);
    default:
      return false;
  }
}

bool looseEqualsSlow(const Value& a, const Value& b) {
  using T = Value::Type;
  const T ta = a.type();
  const T tb = b.type();
  if (ta == T::Empty || tb == T::Empty) {
    return ta == tb;
  }
  if (ta == T::String && tb == T::String) {
    return a.asString() == b.asString();
  }
  if (ta == T::Bool && tb == T::Bool) {
    return a.asBool() == b.asBool();
  }
  if (ta == T::Bool || tb == T::Bool) {
    const bool flag = ta == T::Bool ? a.asBool() : b.asBool();
    const Value& other = ta == T::Bool ? b : a;
    if (other.type() == T::String) {
      const std::string& s = other.asString();
      if (s == "true") {
        return flag;
      }
      if (s == "false") {
        return !flag;
      }
    }
    Number n;
    return numberOf(other, n) && compare(n, fromInt(flag ? 1 : 0)) == Order::Equal;
  }
  Number x, y;
  return numberOf(a, x) && numberOf(b, y) && compare(x, y) == Order::Equal;
}

inline bool looseEquals(const Value& a, const Value& b) {
  if (a.type() == b.type()) {
    switch (a.type()) {
      case Value::Type::Int:
        return a.asInt() == b.asInt();
      case Value::Type::String:
        return a.asString() == b.asString();
      case Value::Type::Bool:
        return a.asBool() == b.asBool();
      default:
        break;
    }
  }
  return looseEqualsSlow(a, b);
}

// isTruthy with the common case inline.
inline bool truthy(const Value& v) {
  return v.type() == Value::Type::Bool ? v.asBool() : isTruthy(v);
}

// How an error names the operator: compound assignments say '+=' rather than '+'.
const char* operatorName(BinaryOp op, bool compound) {
  if (!compound) {
    return spelling(op);
  }
  switch (op) {
    case BinaryOp::Add:
      return spelling(AssignOp::Add);
    case BinaryOp::Sub:
      return spelling(AssignOp::Sub);
    case BinaryOp::Mul:
      return spelling(AssignOp::Mul);
    case BinaryOp::Div:
      return spelling(AssignOp::Div);
    default:
      return spelling(op);
  }
}

std::string operandError(const char* op, bool unary, const Value& v) {
  const std::string what = std::string("invalid operand for ") + (unary ? "unary '" : "'") + op;
  switch (v.type()) {
    case Value::Type::Empty:
      return what + "': empty value";
    case Value::Type::String:
      return what + "': " + quoteForMessage(v.asString()) + " is not a number";
    default:
      return what + "': " + typeName(v.type()) + " " + v.toString() + " is not a number";
  }
}

class Evaluator {
 public:
  Evaluator(const Program& program, Environment& env) : program_(program), env_(env) {}

  // The value of node `index`: either &scratch (filled in) or a constant of the program.
  // nullptr on error, with the message in error(). Leaves are handled here, without a call.
  const Value* eval(uint32_t index, Value& scratch) {
    const Node& n = program_.nodes[index];
    if (n.kind == NodeKind::Constant) {
      return &program_.constants[n.a];
    }
    if (n.kind == NodeKind::Variable) {
      return read(n.a, scratch);
    }
    return evalInner(n, scratch);
  }

  std::string& error() { return error_; }

 private:
  const Value* read(uint32_t name, Value& scratch) {
    std::optional<Value> v = env_.read(program_.names[name]);
    if (!v) {
      return missing(name);
    }
    scratch = std::move(*v);
    return &scratch;
  }

  const Value* evalInner(const Node& n, Value& scratch) {
    switch (n.kind) {
      case NodeKind::Constant:
        return &program_.constants[n.a];
      case NodeKind::Variable:
        return read(n.a, scratch);
      case NodeKind::Not: {
        const Value* v = eval(n.a, scratch);
        if (!v) {
          return nullptr;
        }
        const bool result = !truthy(*v);
        scratch = Value(result);
        return &scratch;
      }
      case NodeKind::Negate:
        return negate(n.a, scratch);
      case NodeKind::Chain:
        return chain(n, scratch);
      case NodeKind::And:
      case NodeKind::Or:
        return logical(n, scratch);
      case NodeKind::Ternary: {
        const Value* c = eval(n.a, scratch);
        if (!c) {
          return nullptr;
        }
        return eval(truthy(*c) ? n.b : n.c, scratch);
      }
      case NodeKind::Assign:
        return assign(n, scratch);
    }
    return nullptr;
  }

  [[gnu::cold]] const Value* fail(std::string message) {
    error_ = std::move(message);
    return nullptr;
  }

  [[gnu::cold]] const Value* missing(uint32_t name) {
    return fail("variable '" + program_.names[name] + "' does not exist");
  }

  [[gnu::noinline]] const Value* negate(uint32_t operand_node, Value& scratch) {
    const Value* v = eval(operand_node, scratch);
    if (!v) {
      return nullptr;
    }
    Number x;
    if (!numberOf(*v, x)) {
      return fail(operandError("-", /*unary=*/true, *v));
    }
    if (x.is_int && x.i != std::numeric_limits<int64_t>::min()) {
      scratch = Value(-x.i);
    } else {
      scratch = Value(-x.real());
    }
    return &scratch;
  }

  const Value* chain(const Node& n, Value& scratch) {
    const ChainItem* item = &program_.items[n.a];
    const ChainItem* const end = item + n.b;
    const Value* lhs = eval(item->node, scratch);
    if (!lhs) {
      return nullptr;
    }
    Value rhs_scratch;
    for (++item; item != end; ++item) {
      const Value* rhs = eval(item->node, rhs_scratch);
      if (!rhs) {
        return nullptr;
      }
      if (!binary(item->op, /*compound=*/false, *lhs, *rhs, scratch)) {
        return nullptr;
      }
      lhs = &scratch;
    }
    return lhs;
  }

  const Value* logical(const Node& n, Value& scratch) {
    // And: the first falsy operand decides; Or: the first truthy one.
    const bool deciding = n.kind == NodeKind::Or;
    const ChainItem* item = &program_.items[n.a];
    for (const ChainItem* const end = item + n.b; item != end; ++item) {
      const Value* v = eval(item->node, scratch);
      if (!v) {
        return nullptr;
      }
      if (truthy(*v) == deciding) {
        scratch = Value(deciding);
        return &scratch;
      }
    }
    scratch = Value(!deciding);
    return &scratch;
  }

  [[gnu::noinline]] const Value* assign(const Node& n, Value& scratch) {
    const Value* v = eval(n.b, scratch);
    if (!v) {
      return nullptr;
    }
    const std::string& name = program_.names[n.a];
    BinaryOp op = BinaryOp::Add;
    switch (n.assign) {
      case AssignOp::Create:
      case AssignOp::Set:
        if (v != &scratch) {
          scratch = *v;
        }
        if (auto message = env_.write(name, scratch, n.assign == AssignOp::Create)) {
          return fail(std::move(*message));
        }
        return &scratch;
      case AssignOp::Add:
        op = BinaryOp::Add;
        break;
      case AssignOp::Sub:
        op = BinaryOp::Sub;
        break;
      case AssignOp::Mul:
        op = BinaryOp::Mul;
        break;
      case AssignOp::Div:
        op = BinaryOp::Div;
        break;
    }
    std::optional<Value> current = env_.read(name);
    if (!current) {
      return missing(n.a);
    }
    if (!binary(op, /*compound=*/true, *current, *v, scratch)) {
      return nullptr;
    }
    if (auto message = env_.write(name, scratch, /*create=*/false)) {
      return fail(std::move(*message));
    }
    return &scratch;
  }

  // out = a op b. `out` may be the very object `a` or `b` refers to: the result is complete
  // before out is written.
  bool binary(BinaryOp op, bool compound, const Value& a, const Value& b, Value& out) {
    switch (op) {
      case BinaryOp::Eq:
      case BinaryOp::Ne: {
        const bool equal = looseEquals(a, b);
        out = Value(equal == (op == BinaryOp::Eq));
        return true;
      }
      case BinaryOp::Concat:
        return concat(a, b, out);
      default:
        break;
    }
    Number x, y;
    if (!numberOf(a, x)) {
      return bad(op, compound, a);
    }
    if (!numberOf(b, y)) {
      return bad(op, compound, b);
    }
    switch (op) {
      case BinaryOp::Lt:
        out = Value(compare(x, y) == Order::Less);
        return true;
      case BinaryOp::Le: {
        const Order o = compare(x, y);
        out = Value(o == Order::Less || o == Order::Equal);
        return true;
      }
      case BinaryOp::Gt:
        out = Value(compare(x, y) == Order::Greater);
        return true;
      case BinaryOp::Ge: {
        const Order o = compare(x, y);
        out = Value(o == Order::Greater || o == Order::Equal);
        return true;
      }
      default:
        return arithmetic(op, x, y, out);
    }
  }

  [[gnu::cold]] bool bad(BinaryOp op, bool compound, const Value& v) {
    error_ = operandError(operatorName(op, compound), /*unary=*/false, v);
    return false;
  }

  [[gnu::noinline]] bool concat(const Value& a, const Value& b, Value& out) {
    if (a.type() == Value::Type::Empty || b.type() == Value::Type::Empty) {
      error_ = "invalid operand for '..': empty value";
      return false;
    }
    out = Value(a.toString() + b.toString());
    return true;
  }

  bool arithmetic(BinaryOp op, const Number& x, const Number& y, Value& out) {
    const bool ints = x.is_int && y.is_int;
    int64_t r = 0;
    switch (op) {
      case BinaryOp::Add:
        if (ints && !__builtin_add_overflow(x.i, y.i, &r)) {
          out = Value(r);
        } else {
          out = Value(x.real() + y.real());
        }
        return true;
      case BinaryOp::Sub:
        if (ints && !__builtin_sub_overflow(x.i, y.i, &r)) {
          out = Value(r);
        } else {
          out = Value(x.real() - y.real());
        }
        return true;
      case BinaryOp::Mul:
        if (ints && !__builtin_mul_overflow(x.i, y.i, &r)) {
          out = Value(r);
        } else {
          out = Value(x.real() * y.real());
        }
        return true;
      case BinaryOp::Div:
        if (y.real() == 0.0) {
          error_ = "division by zero";
          return false;
        }
        out = Value(x.real() / y.real());
        return true;
      case BinaryOp::Mod:
        if (ints) {
          if (y.i == 0) {
            error_ = "modulo by zero";
            return false;
          }
          // INT64_MIN % -1 overflows in C++; its value is 0.
          out = Value(y.i == -1 ? int64_t{0} : x.i % y.i);
          return true;
        }
        if (y.real() == 0.0) {
          error_ = "modulo by zero";
          return false;
        }
        out = Value(std::fmod(x.real(), y.real()));
        return true;
      default:
        error_ = "internal error: operator is not arithmetic";
        return false;
    }
  }

  const Program& program_;
  Environment& env_;
  std::string error_;
};

}  // namespace
}  // namespace detail

std::variant<Value, EvalError> Script::evaluate(Environment& env) const {
  detail::Evaluator evaluator(*program_, env);
  Value scratch;
  const Value* last = nullptr;
  for (const uint32_t root : program_->statements) {
    last = evaluator.eval(root, scratch);
    if (!last) {
      return EvalError{std::move(evaluator.error())};
    }
  }
  if (!last) {
    return Value();
  }
  if (last == &scratch) {
    return scratch;  // moved: a local in a return statement
  }
  return *last;
}

}  // namespace laserbt::bt::script
