#pragma once
// The scripting language of the behaviour-tree engine, in the spirit of BehaviorTree.CPP v4
// scripts (Script / ScriptCondition nodes and the _skipIf, _successIf, _failureIf, _while,
// _onSuccess, _onFailure, _onHalted, _post attributes).
//
// A script is parsed once, when the tree is loaded, and evaluated on every tick. Evaluating an
// expression over numbers and booleans allocates nothing (strings may allocate).
//
// Language summary:
//   literals    42  0x1F  3.5  1e-3  .5  'text'  "text" (escapes \' \" \\ \n \t)  true  false
//   variables   [A-Za-z_@][A-Za-z0-9_]*   (a leading '@' is kept and passed to the Environment)
//   statements  separated by ';' (empty statements allowed); the last one gives the result
//   operators, lowest to highest precedence:
//     := = += -= *= /=     assignment: right-associative, only a variable on the left; its
//                          value is the value assigned
//     c ? a : b            right-associative; only the chosen branch is evaluated
//     ||                   short-circuit, operands by isTruthy(), result Bool
//     &&                   short-circuit, operands by isTruthy(), result Bool
//     == !=
//     < <= > >=
//     ..                   string concatenation (numbers and bools through toString())
//     + -
//     * / %
//     ! -                  unary
//     ( )
//   Binary operators are left-associative.
//
// Semantics worth knowing:
//   - Int op Int stays Int for + - * %; '/' always gives Double; Int mixed with Double gives
//     Double. An Int + - * or unary '-' that would overflow int64 gives a Double instead.
//     '%' truncates like C++ (the result has the sign of the left operand).
//   - Division and modulo by zero (Int or Double) are evaluation errors.
//   - A String operand of an arithmetic or ordering operator is used as a number when its whole
//     text is a number ("3", "-2.5", "+4", "0x1F", "1e3"; no spaces, no "inf"/"nan"); otherwise
//     it is an error naming the operator and the value. Bool and Empty operands of arithmetic,
//     ordering and unary '-' are errors; so are Empty operands of '..'.
//   - '==' / '!=': String vs String compares text; String vs number converts a numeric string,
//     else unequal; Bool vs number compares true as 1 and false as 0; Bool vs String compares
//     with "true"/"false" (or numerically for numeric strings); Empty equals only Empty; Int vs
//     Double compares exactly (no rounding through double).
//   - A decimal integer literal beyond int64 is read as a Double; a hex literal beyond int64 is a
//     ParseError.
//   - Reading a missing variable is an error: "variable 'x' does not exist".
//   - Parsing and evaluating need at most about 200 KiB of stack, whatever the input.

#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace laserbt::bt::script {

/// Deepest nesting of parentheses, unary operators, ternary branches and assignment right-hand
/// sides that parse() accepts; deeper input is a ParseError "expression nested too deeply".
inline constexpr int kMaxNestingDepth = 256;

/// A value a script computes or a variable holds. Cheap to copy for non-strings.
class Value {
 public:
  enum class Type { Empty, Bool, Int, Double, String };

  Value() noexcept : i_(0) {}  ///< Empty.
  explicit Value(bool b) noexcept : type_(Type::Bool), b_(b) {}
  Value(int64_t i) noexcept : type_(Type::Int), i_(i) {}    // NOLINT(google-explicit-constructor)
  Value(double d) noexcept : type_(Type::Double), d_(d) {}  // NOLINT(google-explicit-constructor)
  Value(std::string s) : type_(Type::String), s_(std::move(s)) {}  // NOLINT
  Value(const char* s) : Value(std::string(s)) {}  // NOLINT(google-explicit-constructor)
  /// Any other integer type (int, unsigned, ...; not bool or characters). Throws
  /// std::out_of_range when an unsigned value does not fit in int64_t.
  template <typename T>
  requires(std::is_integral_v<T> && !std::is_same_v<T, bool> && !std::is_same_v<T, int64_t> &&
           !std::is_same_v<T, char> && !std::is_same_v<T, signed char> &&
           !std::is_same_v<T, unsigned char> && !std::is_same_v<T, char8_t> &&
           !std::is_same_v<T, char16_t> && !std::is_same_v<T, char32_t> &&
           !std::is_same_v<T, wchar_t>) Value(T i)
      : Value(checkedInt(i)) {}  // NOLINT(google-explicit-constructor)

  Value(const Value& other) : type_(other.type_) { copyFrom(other); }
  Value(Value&& other) noexcept : type_(other.type_) { moveFrom(std::move(other)); }
  Value& operator=(const Value& other) {
    if (type_ != Type::String && other.type_ != Type::String) {
      copyScalar(other);
      return *this;
    }
    return assignSlow(other);
  }
  Value& operator=(Value&& other) noexcept {
    if (type_ != Type::String && other.type_ != Type::String) {
      copyScalar(other);
      return *this;
    }
    return assignSlow(std::move(other));
  }
  ~Value() { destroy(); }

  Type type() const { return type_; }
  bool isNumber() const { return type_ == Type::Int || type_ == Type::Double; }  ///< Int or Double

  /// Accessors; each throws std::logic_error (naming the actual type) on the wrong type.
  bool asBool() const {
    if (type_ != Type::Bool) {
      wrongType("asBool");
    }
    return b_;
  }
  int64_t asInt() const {
    if (type_ != Type::Int) {
      wrongType("asInt");
    }
    return i_;
  }
  double asDouble() const {  ///< Double only; an Int is not widened.
    if (type_ != Type::Double) {
      wrongType("asDouble");
    }
    return d_;
  }
  const std::string& asString() const {
    if (type_ != Type::String) {
      wrongType("asString");
    }
    return s_;
  }

  /// 3 -> "3", 2.5 -> "2.5" (shortest text that reads back exactly), true -> "true",
  /// String -> its text, Empty -> "".
  std::string toString() const;

  /// Strict equality: same type and same value (Int 3 != Double 3.0; NaN != NaN). The script's
  /// '==' operator is looser, see the file comment.
  friend bool operator==(const Value& a, const Value& b);

 private:
  template <typename T>
  static int64_t checkedInt(T i) {
    if constexpr (std::is_unsigned_v<T> &&
                  std::numeric_limits<T>::max() > uint64_t{std::numeric_limits<int64_t>::max()}) {
      if (i > uint64_t{std::numeric_limits<int64_t>::max()}) {
        throw std::out_of_range("script::Value: integer " + std::to_string(i) +
                                " does not fit in int64");
      }
    }
    return static_cast<int64_t>(i);
  }
  [[noreturn]] void wrongType(const char* accessor) const;

  Value& assignSlow(const Value& other);
  Value& assignSlow(Value&& other) noexcept;
  // Neither this nor other holds a string: copy the tag and the 8 payload bytes as they are.
  void copyScalar(const Value& other) noexcept {
    type_ = other.type_;
    std::memcpy(static_cast<void*>(&i_), static_cast<const void*>(&other.i_), sizeof i_);
  }
  // The caller has set type_ to other.type_; the union holds nothing yet.
  void copyFrom(const Value& other) {
    if (type_ == Type::String) {
      new (&s_) std::string(other.s_);
    } else {
      std::memcpy(static_cast<void*>(&i_), static_cast<const void*>(&other.i_), sizeof i_);
    }
  }
  void moveFrom(Value&& other) noexcept {
    if (type_ == Type::String) {
      new (&s_) std::string(std::move(other.s_));
    } else {
      std::memcpy(static_cast<void*>(&i_), static_cast<const void*>(&other.i_), sizeof i_);
    }
  }
  void destroy() noexcept {
    if (type_ == Type::String) {
      s_.~basic_string();
    }
  }

  Type type_ = Type::Empty;
  union {
    bool b_;
    int64_t i_;  // also the (zero) payload of Empty
    double d_;
    std::string s_;
  };
};

/// Name of a type ("Empty", "Bool", "Int", "Double", "String").
const char* typeName(Value::Type type);

/// Variables live outside the script (the blackboard). The engine implements this.
class Environment {
 public:
  virtual ~Environment() = default;
  /// nullopt when the variable does not exist.
  virtual std::optional<Value> read(std::string_view name) const = 0;
  /// create == true for ':=' (creates the variable when missing); false for '=', '+=', '-=',
  /// '*=', '/=' (the variable must exist). Returns an error message (e.g. "variable 'x' does
  /// not exist; use ':=' to create it") or nullopt on success.
  virtual std::optional<std::string> write(std::string_view name, const Value& value,
                                           bool create) = 0;
};

struct ParseError {
  std::string message;  ///< e.g. "unexpected token ')'"; never names the position.
  int column = 1;       ///< 1-based byte column of the offending token within its line.
  int line = 1;         ///< 1-based line of the offending token (scripts are usually one line).
};

struct EvalError {
  std::string message;  ///< e.g. "variable 'x' does not exist", "division by zero".
};

namespace detail {
struct Program;
}

/// A parsed script. Immutable after parse; copies share the parsed program (cheap); safe to
/// evaluate from several threads at once as long as each uses its own Environment.
class Script {
 public:
  /// Parses the source (the text is copied). Never throws on bad input; an empty or
  /// whitespace-only source parses to a script that evaluates to Empty.
  static std::variant<Script, ParseError> parse(std::string_view source);

  /// Runs every statement in order; the value of the last one is the result (Empty when there
  /// are no statements). Stops at the first error; writes done before it stay done.
  std::variant<Value, EvalError> evaluate(Environment& env) const;

  const std::string& source() const;

  /// Variables the script reads and writes, in order of first appearance (for static checks of
  /// the tree). A use counts whether or not a short-circuit would skip it at run time.
  struct VariableUse {
    std::string name;
    bool read = false;      ///< Read by name, or by a compound assignment (+= -= *= /=).
    bool assigned = false;  ///< Target of any assignment.
    bool created = false;   ///< Target of ':='.
    friend bool operator==(const VariableUse&, const VariableUse&) = default;
  };
  const std::vector<VariableUse>& variables() const;

 private:
  explicit Script(std::shared_ptr<const detail::Program> program);
  std::shared_ptr<const detail::Program> program_;
};

/// Truthiness used by ScriptCondition, _skipIf, ...: Bool as is; numbers != 0; String non-empty
/// and not "false" / "0"; Empty -> false.
bool isTruthy(const Value& value);

}  // namespace laserbt::bt::script
