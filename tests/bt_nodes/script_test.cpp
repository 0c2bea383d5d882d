#include "bt_nodes/script/script.h"

#include <gtest/gtest.h>
#include <pthread.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <new>
#include <optional>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

// Counts heap allocations, so a test can prove that evaluating numeric expressions allocates
// nothing. Replacing the global operator new is allowed for the whole program; these keep the
// default behaviour apart from the count.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Out of line so that the compiler does not pair an inlined malloc/free against new/delete.
[[gnu::noinline]] void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) {
    return p;
  }
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace laserbt::bt::script {

void PrintTo(const Value& v, std::ostream* os) {
  *os << typeName(v.type()) << "(" << v.toString() << ")";
}

namespace {

// The blackboard stand-in: a hash map with lookups by string_view (no temporary strings).
struct StringHash {
  using is_transparent = void;
  size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
};

class MapEnvironment final : public Environment {
 public:
  std::optional<Value> read(std::string_view name) const override {
    const auto it = vars.find(name);
    if (it == vars.end()) {
      return std::nullopt;
    }
    return it->second;
  }
  std::optional<std::string> write(std::string_view name, const Value& value,
                                   bool create) override {
    const auto it = vars.find(name);
    if (it != vars.end()) {
      it->second = value;
      return std::nullopt;
    }
    if (!create) {
      return "variable '" + std::string(name) + "' does not exist; use ':=' to create it";
    }
    vars.emplace(std::string(name), value);
    return std::nullopt;
  }
  bool has(std::string_view name) const { return vars.find(name) != vars.end(); }
  const Value& at(std::string_view name) const { return vars.find(name)->second; }

  std::unordered_map<std::string, Value, StringHash, std::equal_to<>> vars;
};

Script parsed(std::string_view source) {
  auto result = Script::parse(source);
  if (const auto* error = std::get_if<ParseError>(&result)) {
    ADD_FAILURE() << "parse of \"" << source << "\" failed at column " << error->column << ": "
                  << error->message;
    return std::get<Script>(Script::parse(""));
  }
  return std::get<Script>(std::move(result));
}

Value run(std::string_view source, MapEnvironment& env) {
  auto result = parsed(source).evaluate(env);
  if (const auto* error = std::get_if<EvalError>(&result)) {
    ADD_FAILURE() << "evaluation of \"" << source << "\" failed: " << error->message;
    return Value();
  }
  return std::get<Value>(std::move(result));
}

Value run(std::string_view source) {
  MapEnvironment env;
  return run(source, env);
}

std::string evalError(std::string_view source, MapEnvironment& env) {
  auto result = parsed(source).evaluate(env);
  if (const auto* value = std::get_if<Value>(&result)) {
    ADD_FAILURE() << "evaluation of \"" << source << "\" gave " << value->toString()
                  << " instead of an error";
    return "";
  }
  return std::get<EvalError>(result).message;
}

std::string evalError(std::string_view source) {
  MapEnvironment env;
  return evalError(source, env);
}

ParseError parseError(std::string_view source) {
  auto result = Script::parse(source);
  if (!std::holds_alternative<ParseError>(result)) {
    ADD_FAILURE() << "\"" << source << "\" parsed but should not";
    return {};
  }
  return std::get<ParseError>(result);
}

// ---------------------------------------------------------------------------------- Value

TEST(ScriptValue, ConstructorsGiveTheirTypes) {
  EXPECT_EQ(Value().type(), Value::Type::Empty);
  EXPECT_EQ(Value(true).type(), Value::Type::Bool);
  EXPECT_EQ(Value(int64_t{3}).type(), Value::Type::Int);
  EXPECT_EQ(Value(3).type(), Value::Type::Int);
  EXPECT_EQ(Value(3u).type(), Value::Type::Int);
  EXPECT_EQ(Value(3LL).type(), Value::Type::Int);
  EXPECT_EQ(Value(2.5).type(), Value::Type::Double);
  EXPECT_EQ(Value(2.5f).type(), Value::Type::Double);
  EXPECT_EQ(Value(std::string("a")).type(), Value::Type::String);
  EXPECT_EQ(Value("a").type(), Value::Type::String);
  EXPECT_TRUE(Value(3).isNumber());
  EXPECT_TRUE(Value(3.0).isNumber());
  EXPECT_FALSE(Value("3").isNumber());
  EXPECT_FALSE(Value(true).isNumber());
}

TEST(ScriptValue, UnsignedTooLargeThrowsWithTheValue) {
  try {
    Value v(std::numeric_limits<uint64_t>::max());
    FAIL() << "no exception";
  } catch (const std::out_of_range& e) {
    EXPECT_STREQ(e.what(), "script::Value: integer 18446744073709551615 does not fit in int64");
  }
  EXPECT_EQ(Value(uint64_t{9223372036854775807u}).asInt(), 9223372036854775807);
}

TEST(ScriptValue, AccessorsThrowOnTheWrongType) {
  EXPECT_TRUE(Value(true).asBool());
  EXPECT_EQ(Value(7).asInt(), 7);
  EXPECT_EQ(Value(0.5).asDouble(), 0.5);
  EXPECT_EQ(Value("hi").asString(), "hi");
  try {
    (void)Value("abc").asInt();
    FAIL() << "no exception";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "script::Value::asInt called on a String value 'abc'");
  }
  EXPECT_THROW((void)Value(3).asDouble(), std::logic_error);
  EXPECT_THROW((void)Value(3).asBool(), std::logic_error);
  EXPECT_THROW((void)Value().asString(), std::logic_error);
}

TEST(ScriptValue, ToStringFormatsEachType) {
  EXPECT_EQ(Value(3).toString(), "3");
  EXPECT_EQ(Value(-42).toString(), "-42");
  EXPECT_EQ(Value(2.5).toString(), "2.5");
  EXPECT_EQ(Value(0.1).toString(), "0.1");
  EXPECT_EQ(Value(3.0).toString(), "3");
  EXPECT_EQ(Value(1e21).toString(), "1e+21");
  EXPECT_EQ(Value(true).toString(), "true");
  EXPECT_EQ(Value(false).toString(), "false");
  EXPECT_EQ(Value("x y").toString(), "x y");
  EXPECT_EQ(Value().toString(), "");
}

TEST(ScriptValue, EqualityIsStrict) {
  EXPECT_EQ(Value(3), Value(3));
  EXPECT_FALSE(Value(3) == Value(3.0));
  EXPECT_FALSE(Value(1) == Value(true));
  EXPECT_FALSE(Value("3") == Value(3));
  EXPECT_EQ(Value(), Value());
  EXPECT_EQ(Value("a"), Value("a"));
}

TEST(ScriptValue, Truthiness) {
  EXPECT_FALSE(isTruthy(Value()));
  EXPECT_TRUE(isTruthy(Value(true)));
  EXPECT_FALSE(isTruthy(Value(false)));
  EXPECT_TRUE(isTruthy(Value(-1)));
  EXPECT_FALSE(isTruthy(Value(0)));
  EXPECT_TRUE(isTruthy(Value(0.25)));
  EXPECT_FALSE(isTruthy(Value(0.0)));
  EXPECT_TRUE(isTruthy(Value("yes")));
  EXPECT_TRUE(isTruthy(Value("true")));
  EXPECT_FALSE(isTruthy(Value("")));
  EXPECT_FALSE(isTruthy(Value("false")));
  EXPECT_FALSE(isTruthy(Value("0")));
}

// ------------------------------------------------------------------------------- Literals

TEST(ScriptLiterals, Numbers) {
  EXPECT_EQ(run("42"), Value(42));
  EXPECT_EQ(run("0x1F"), Value(31));
  EXPECT_EQ(run("0XfF"), Value(255));
  EXPECT_EQ(run("-3"), Value(-3));
  EXPECT_EQ(run("007"), Value(7));
  EXPECT_EQ(run("3.5"), Value(3.5));
  EXPECT_EQ(run("1e-3"), Value(1e-3));
  EXPECT_EQ(run("2E2"), Value(200.0));
  EXPECT_EQ(run(".5"), Value(0.5));
  EXPECT_EQ(run("9223372036854775807"), Value(std::numeric_limits<int64_t>::max()));
  // A decimal integer beyond int64 is read as a Double.
  EXPECT_EQ(run("9223372036854775808"), Value(9223372036854775808.0));
}

TEST(ScriptLiterals, StringsAndBooleans) {
  EXPECT_EQ(run("'hello'"), Value("hello"));
  EXPECT_EQ(run("\"hello\""), Value("hello"));
  EXPECT_EQ(run("''"), Value(""));
  EXPECT_EQ(run(R"('it\'s')"), Value("it's"));
  EXPECT_EQ(run(R"("say \"hi\"")"), Value("say \"hi\""));
  EXPECT_EQ(run(R"('a\\b')"), Value("a\\b"));
  EXPECT_EQ(run(R"('a\nb')"), Value("a\nb"));
  EXPECT_EQ(run(R"('tab\there')"), Value("tab\there"));
  EXPECT_EQ(run("'a\"b'"), Value("a\"b"));
  EXPECT_EQ(run("\"a'b\""), Value("a'b"));
  EXPECT_EQ(run("true"), Value(true));
  EXPECT_EQ(run("false"), Value(false));
}

// ------------------------------------------------------------------------------ Operators

TEST(ScriptOperators, IntegerArithmetic) {
  EXPECT_EQ(run("2 + 3"), Value(5));
  EXPECT_EQ(run("2 - 3"), Value(-1));
  EXPECT_EQ(run("4 * 3"), Value(12));
  EXPECT_EQ(run("7 % 3"), Value(1));
  // % truncates toward zero: the result has the sign of the left operand.
  EXPECT_EQ(run("-7 % 3"), Value(-1));
  EXPECT_EQ(run("7 % -3"), Value(1));
  EXPECT_EQ(run("-9223372036854775807 - 1 % -1"), Value(-9223372036854775807));
}

TEST(ScriptOperators, DivisionAlwaysGivesDouble) {
  EXPECT_EQ(run("6 / 3"), Value(2.0));
  EXPECT_EQ(run("1 / 4"), Value(0.25));
  EXPECT_EQ(run("-1 / 8"), Value(-0.125));
}

TEST(ScriptOperators, MixingIntAndDoubleGivesDouble) {
  EXPECT_EQ(run("1 + 0.5"), Value(1.5));
  EXPECT_EQ(run("0.5 + 1"), Value(1.5));
  EXPECT_EQ(run("3 * 1.0"), Value(3.0));
  EXPECT_EQ(run("3 - 0.5"), Value(2.5));
  EXPECT_EQ(run("7.5 % 2"), Value(1.5));
  EXPECT_EQ(run("-7.5 % 2"), Value(-1.5));
}

TEST(ScriptOperators, Comparisons) {
  EXPECT_EQ(run("1 < 2"), Value(true));
  EXPECT_EQ(run("2 < 2"), Value(false));
  EXPECT_EQ(run("2 <= 2"), Value(true));
  EXPECT_EQ(run("3 <= 2"), Value(false));
  EXPECT_EQ(run("3 > 2"), Value(true));
  EXPECT_EQ(run("2 > 2"), Value(false));
  EXPECT_EQ(run("2 >= 2"), Value(true));
  EXPECT_EQ(run("1 >= 2"), Value(false));
  EXPECT_EQ(run("1 < 1.5"), Value(true));
  EXPECT_EQ(run("2.5 > 2"), Value(true));
  EXPECT_EQ(run("2 == 2"), Value(true));
  EXPECT_EQ(run("2 == 2.0"), Value(true));
  EXPECT_EQ(run("2 != 2.0"), Value(false));
  EXPECT_EQ(run("2 != 3"), Value(true));
}

TEST(ScriptOperators, IntDoubleComparisonIsExactBeyondTwoToThe53) {
  // 2^53 + 1 has no double; a comparison through double would call these equal.
  EXPECT_EQ(run("9007199254740993 == 9007199254740992.0"), Value(false));
  EXPECT_EQ(run("9007199254740993 > 9007199254740992.0"), Value(true));
  EXPECT_EQ(run("9223372036854775807 < 9223372036854775808.0"), Value(true));
  EXPECT_EQ(run("-3 < -2.5"), Value(true));
  EXPECT_EQ(run("-2 > -2.5"), Value(true));
}

TEST(ScriptOperators, NotANumberIsUnorderedAndUnequal) {
  MapEnvironment env;
  env.vars["nan"] = Value(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(run("nan == nan", env), Value(false));
  EXPECT_EQ(run("nan != nan", env), Value(true));
  EXPECT_EQ(run("nan < 1 || nan >= 1 || 1 <= nan || 1 > nan", env), Value(false));
}

TEST(ScriptOperators, Concatenation) {
  EXPECT_EQ(run("'a' .. 'b'"), Value("ab"));
  EXPECT_EQ(run("'n=' .. 3"), Value("n=3"));
  EXPECT_EQ(run("2.5 .. ''"), Value("2.5"));
  EXPECT_EQ(run("true .. '/' .. false"), Value("true/false"));
  EXPECT_EQ(run("1..2"), Value("12"));
  EXPECT_EQ(run("1 .. .5"), Value("10.5"));
}

TEST(ScriptOperators, LogicalOperatorsUseTruthinessAndGiveBool) {
  EXPECT_EQ(run("true && true"), Value(true));
  EXPECT_EQ(run("true && false"), Value(false));
  EXPECT_EQ(run("false || true"), Value(true));
  EXPECT_EQ(run("false || false"), Value(false));
  EXPECT_EQ(run("1 && 'yes'"), Value(true));
  EXPECT_EQ(run("0 || ''"), Value(false));
  EXPECT_EQ(run("'false' || 'x'"), Value(true));
  EXPECT_EQ(run("!0"), Value(true));
  EXPECT_EQ(run("!'abc'"), Value(false));
  EXPECT_EQ(run("!!3"), Value(true));
  EXPECT_EQ(run("!'0'"), Value(true));
}

TEST(ScriptOperators, UnaryMinus) {
  EXPECT_EQ(run("-(2 + 3)"), Value(-5));
  EXPECT_EQ(run("--4"), Value(4));
  EXPECT_EQ(run("-0.5"), Value(-0.5));
  EXPECT_EQ(run("-'3'"), Value(-3));
  EXPECT_EQ(evalError("-'x'"), "invalid operand for unary '-': 'x' is not a number");
  EXPECT_EQ(evalError("-true"), "invalid operand for unary '-': Bool true is not a number");
}

TEST(ScriptOperators, Ternary) {
  EXPECT_EQ(run("true ? 1 : 2"), Value(1));
  EXPECT_EQ(run("0 ? 1 : 2"), Value(2));
  EXPECT_EQ(run("'' ? 'a' : 'b'"), Value("b"));
}

// ---------------------------------------------------------------- Precedence, associativity

TEST(ScriptPrecedence, EachLevelBindsTighterThanTheOneBelow) {
  EXPECT_EQ(run("1 + 2 * 3"), Value(7));
  EXPECT_EQ(run("(1 + 2) * 3"), Value(9));
  EXPECT_EQ(run("2 * 3 + 1"), Value(7));
  EXPECT_EQ(run("1 + 6 / 3"), Value(3.0));
  EXPECT_EQ(run("1 + 7 % 4"), Value(4));
  // '+' over '..'
  EXPECT_EQ(run("1 .. 2 + 3"), Value("15"));
  EXPECT_EQ(run("1 + 2 .. 3"), Value("33"));
  // '..' over comparisons
  EXPECT_EQ(run("'a' .. 'b' == 'ab'"), Value(true));
  EXPECT_EQ(run("1 .. 0 > 9"), Value(true));
  // ordering over equality
  EXPECT_EQ(run("1 < 2 == 2 < 3"), Value(true));
  EXPECT_EQ(run("false == 1 > 2"), Value(true));
  // equality over &&
  EXPECT_EQ(run("1 == 1 && 2 == 2"), Value(true));
  EXPECT_EQ(run("0 == 1 && 0"), Value(false));
  // && over ||
  EXPECT_EQ(run("true || false && false"), Value(true));
  EXPECT_EQ(run("false && true || true"), Value(true));
  // || over the ternary
  EXPECT_EQ(run("false || true ? 'y' : 'n'"), Value("y"));
  EXPECT_EQ(run("1 < 2 ? 3 + 4 : 5"), Value(7));
  // the ternary over assignment
  MapEnvironment env;
  EXPECT_EQ(run("x := 1 < 2 ? 3 : 4", env), Value(3));
  EXPECT_EQ(env.at("x"), Value(3));
}

TEST(ScriptPrecedence, UnaryOperatorsBindTighterThanBinaryOnes) {
  // Unary minus first, then '..': "-2" .. "3".
  EXPECT_EQ(run("-'2' .. '3'"), Value("-23"));
  EXPECT_EQ(run("-2 * 3 + 1"), Value(-5));
  EXPECT_EQ(run("!0 == true"), Value(true));
  EXPECT_EQ(run("!1 || true"), Value(true));
  EXPECT_EQ(evalError("!1 + 1"), "invalid operand for '+': Bool false is not a number");
}

TEST(ScriptPrecedence, BinaryOperatorsAreLeftAssociative) {
  EXPECT_EQ(run("10 - 3 - 2"), Value(5));
  EXPECT_EQ(run("2 * 3 % 4"), Value(2));
  EXPECT_EQ(run("8 / 4 / 2"), Value(1.0));
  EXPECT_EQ(run("10 - 2 + 3"), Value(11));
  EXPECT_EQ(run("1 + 2 .. 3 + 4"), Value("37"));
  EXPECT_EQ(run("'a' .. 'b' .. 'c'"), Value("abc"));
  // (1 == 2) == false
  EXPECT_EQ(run("1 == 2 == false"), Value(true));
}

TEST(ScriptPrecedence, TernaryAndAssignmentAreRightAssociative) {
  EXPECT_EQ(run("true ? 1 : true ? 2 : 3"), Value(1));
  EXPECT_EQ(run("false ? 1 : false ? 2 : 3"), Value(3));
  EXPECT_EQ(run("false ? 1 : true ? 2 : 3"), Value(2));
  EXPECT_EQ(run("true ? false ? 1 : 2 : 3"), Value(2));
  MapEnvironment env;
  EXPECT_EQ(run("a := b := 5", env), Value(5));
  EXPECT_EQ(env.at("a"), Value(5));
  EXPECT_EQ(env.at("b"), Value(5));
  EXPECT_EQ(run("a += b *= 2", env), Value(15));
  EXPECT_EQ(env.at("a"), Value(15));
  EXPECT_EQ(env.at("b"), Value(10));
}

TEST(ScriptPrecedence, AssignmentInsideTernaryBranches) {
  MapEnvironment env;
  run("flag := true; flag ? x := 1 : y := 2", env);
  EXPECT_EQ(env.at("x"), Value(1));
  EXPECT_FALSE(env.has("y"));
}

// ---------------------------------------------------------------------------- Short-circuit

TEST(ScriptShortCircuit, RightSideIsNotEvaluatedWhenTheLeftDecides) {
  MapEnvironment env;
  EXPECT_EQ(run("false && (x := 1)", env), Value(false));
  EXPECT_FALSE(env.has("x"));
  EXPECT_EQ(run("true || (x := 1)", env), Value(true));
  EXPECT_FALSE(env.has("x"));
  EXPECT_EQ(run("false && missing", env), Value(false));
  EXPECT_EQ(run("1 || missing", env), Value(true));
  EXPECT_EQ(run("true && false && (x := 1)", env), Value(false));
  EXPECT_FALSE(env.has("x"));
  EXPECT_EQ(run("true && (x := 1)", env), Value(true));
  EXPECT_EQ(env.at("x"), Value(1));
  EXPECT_EQ(run("false || (y := 0)", env), Value(false));
  EXPECT_EQ(env.at("y"), Value(0));
}

TEST(ScriptShortCircuit, TernaryEvaluatesOnlyTheChosenBranch) {
  MapEnvironment env;
  EXPECT_EQ(run("true ? 1 : missing", env), Value(1));
  EXPECT_EQ(run("false ? (a := 1) : (b := 2)", env), Value(2));
  EXPECT_FALSE(env.has("a"));
  EXPECT_EQ(env.at("b"), Value(2));
}

// ------------------------------------------------------------------------------ Conversions

TEST(ScriptConversions, NumericStringsActAsNumbers) {
  MapEnvironment env;
  env.vars["x"] = Value("3");
  env.vars["r"] = Value("2.5");
  env.vars["h"] = Value("0x10");
  env.vars["n"] = Value("-4");
  env.vars["e"] = Value("1e3");
  EXPECT_EQ(run("x == 3", env), Value(true));
  EXPECT_EQ(run("3 == x", env), Value(true));
  EXPECT_EQ(run("x != 3", env), Value(false));
  EXPECT_EQ(run("x == 3.0", env), Value(true));
  EXPECT_EQ(run("x + 1", env), Value(4));
  EXPECT_EQ(run("r * 2", env), Value(5.0));
  EXPECT_EQ(run("h + 1", env), Value(17));
  EXPECT_EQ(run("n - 1", env), Value(-5));
  EXPECT_EQ(run("e * 1", env), Value(1000.0));
  EXPECT_EQ(run("x < 10", env), Value(true));
  EXPECT_EQ(run("'10' > '9'"), Value(true));
  EXPECT_EQ(run("'+5' % 3"), Value(2));
  EXPECT_EQ(run("x .. x", env), Value("33"));
}

TEST(ScriptConversions, NonNumericStringsAreErrorsForArithmeticAndOrdering) {
  EXPECT_EQ(evalError("'abc' + 1"), "invalid operand for '+': 'abc' is not a number");
  EXPECT_EQ(evalError("1 * 'abc'"), "invalid operand for '*': 'abc' is not a number");
  EXPECT_EQ(evalError("'' - 1"), "invalid operand for '-': '' is not a number");
  EXPECT_EQ(evalError("' 3' + 1"), "invalid operand for '+': ' 3' is not a number");
  EXPECT_EQ(evalError("'3x' / 1"), "invalid operand for '/': '3x' is not a number");
  EXPECT_EQ(evalError("'a' < 'b'"), "invalid operand for '<': 'a' is not a number");
  EXPECT_EQ(evalError("1 >= 'inf'"), "invalid operand for '>=': 'inf' is not a number");
  EXPECT_EQ(evalError("'nan' % 2"), "invalid operand for '%': 'nan' is not a number");
  const std::string long_text(60, 'z');
  EXPECT_EQ(evalError("'" + long_text + "' + 1"),
            "invalid operand for '+': '" + std::string(40, 'z') + "...' is not a number");
}

TEST(ScriptConversions, EqualityBetweenStringsAndNumbers) {
  EXPECT_EQ(run("'abc' == 3"), Value(false));
  EXPECT_EQ(run("'abc' != 3"), Value(true));
  EXPECT_EQ(run("'3' == '3.0'"), Value(false));  // two strings compare as text
  EXPECT_EQ(run("'abc' == 'abc'"), Value(true));
  EXPECT_EQ(run("'abc' != 'abd'"), Value(true));
}

TEST(ScriptConversions, BoolComparesWithBoolAndNumbersAsZeroOrOne) {
  EXPECT_EQ(run("true == true"), Value(true));
  EXPECT_EQ(run("true == false"), Value(false));
  EXPECT_EQ(run("true == 1"), Value(true));
  EXPECT_EQ(run("1 == true"), Value(true));
  EXPECT_EQ(run("false == 0"), Value(true));
  EXPECT_EQ(run("true == 2"), Value(false));
  EXPECT_EQ(run("true == 1.0"), Value(true));
  EXPECT_EQ(run("true == 'true'"), Value(true));
  EXPECT_EQ(run("'false' == false"), Value(true));
  EXPECT_EQ(run("true == '1'"), Value(true));
  EXPECT_EQ(run("true == 'yes'"), Value(false));
  EXPECT_EQ(evalError("true < 1"), "invalid operand for '<': Bool true is not a number");
  EXPECT_EQ(evalError("true + 1"), "invalid operand for '+': Bool true is not a number");
}

TEST(ScriptConversions, EmptyValues) {
  MapEnvironment env;
  env.vars["e"] = Value();
  EXPECT_EQ(run("e == e", env), Value(true));
  EXPECT_EQ(run("e == 0", env), Value(false));
  EXPECT_EQ(run("e != ''", env), Value(true));
  EXPECT_EQ(run("!e", env), Value(true));
  EXPECT_EQ(evalError("e + 1", env), "invalid operand for '+': empty value");
  EXPECT_EQ(evalError("1 > e", env), "invalid operand for '>': empty value");
  EXPECT_EQ(evalError("e .. 'x'", env), "invalid operand for '..': empty value");
  EXPECT_EQ(evalError("-e", env), "invalid operand for unary '-': empty value");
}

TEST(ScriptConversions, IntegerOverflowPromotesToDouble) {
  EXPECT_EQ(run("9223372036854775807 + 1"), Value(9223372036854775808.0));
  EXPECT_EQ(run("-9223372036854775807 - 2"), Value(-9223372036854775809.0));
  EXPECT_EQ(run("4294967296 * 4294967296"), Value(18446744073709551616.0));
  EXPECT_EQ(run("9223372036854775807 * -1"), Value(-9223372036854775807));
  MapEnvironment env;
  env.vars["m"] = Value(std::numeric_limits<int64_t>::min());
  EXPECT_EQ(run("-m", env), Value(9223372036854775808.0));
  EXPECT_EQ(run("m % -1", env), Value(0));
  EXPECT_EQ(run("m / -1", env), Value(9223372036854775808.0));
  EXPECT_EQ(run("m + 0", env), Value(std::numeric_limits<int64_t>::min()));
}

TEST(ScriptConversions, DivisionAndModuloByZeroAreErrors) {
  EXPECT_EQ(evalError("1 / 0"), "division by zero");
  EXPECT_EQ(evalError("1.5 / 0.0"), "division by zero");
  EXPECT_EQ(evalError("1 / -0.0"), "division by zero");
  EXPECT_EQ(evalError("1 % 0"), "modulo by zero");
  EXPECT_EQ(evalError("1.5 % 0.0"), "modulo by zero");
  EXPECT_EQ(evalError("1 / '0'"), "division by zero");
  MapEnvironment env;
  env.vars["x"] = Value(4);
  EXPECT_EQ(evalError("x /= 0", env), "division by zero");
  EXPECT_EQ(env.at("x"), Value(4));
}

// ------------------------------------------------------------------ Variables, assignment

TEST(ScriptVariables, ReadingAMissingVariableIsAnError) {
  EXPECT_EQ(evalError("y + 1"), "variable 'y' does not exist");
  EXPECT_EQ(evalError("y"), "variable 'y' does not exist");
  EXPECT_EQ(evalError("y += 1"), "variable 'y' does not exist");
}

TEST(ScriptVariables, ColonAssignCreatesAndAssignRequiresExistence) {
  MapEnvironment env;
  EXPECT_EQ(evalError("x = 1", env), "variable 'x' does not exist; use ':=' to create it");
  EXPECT_FALSE(env.has("x"));
  EXPECT_EQ(run("x := 1", env), Value(1));
  EXPECT_EQ(env.at("x"), Value(1));
  EXPECT_EQ(run("x := 'two'", env), Value("two"));  // ':=' also overwrites
  EXPECT_EQ(env.at("x"), Value("two"));
  EXPECT_EQ(run("x = 3.5", env), Value(3.5));
  EXPECT_EQ(env.at("x"), Value(3.5));
}

TEST(ScriptVariables, CompoundAssignments) {
  MapEnvironment env;
  env.vars["x"] = Value(10);
  EXPECT_EQ(run("x += 5", env), Value(15));
  EXPECT_EQ(run("x -= 3", env), Value(12));
  EXPECT_EQ(run("x *= 2", env), Value(24));
  EXPECT_EQ(run("x /= 8", env), Value(3.0));
  EXPECT_EQ(env.at("x"), Value(3.0));
  env.vars["s"] = Value("abc");
  EXPECT_EQ(evalError("s += 1", env), "invalid operand for '+=': 'abc' is not a number");
  EXPECT_EQ(env.at("s"), Value("abc"));
}

TEST(ScriptVariables, AssignmentIsAnExpressionWithTheAssignedValue) {
  MapEnvironment env;
  EXPECT_EQ(run("(x := 4) * 2", env), Value(8));
  EXPECT_EQ(run("y := (x += 1) .. '!'", env), Value("5!"));
  EXPECT_EQ(env.at("x"), Value(5));
  EXPECT_EQ(env.at("y"), Value("5!"));
}

TEST(ScriptVariables, RootBlackboardNamesArePassedUnchanged) {
  MapEnvironment env;
  run("@count := 1; @count += 1; local := @count * 10", env);
  EXPECT_EQ(env.at("@count"), Value(2));
  EXPECT_EQ(env.at("local"), Value(20));
  EXPECT_FALSE(env.has("count"));
}

TEST(ScriptVariables, IdentifiersMayContainDigitsAndUnderscores) {
  MapEnvironment env;
  run("_a1 := 1; B_2 := _a1 + 1; truex := 3; false_ := 4", env);
  EXPECT_EQ(env.at("B_2"), Value(2));
  EXPECT_EQ(env.at("truex"), Value(3));
  EXPECT_EQ(env.at("false_"), Value(4));
}

TEST(ScriptVariables, WriteErrorsFromTheEnvironmentStopTheScript) {
  class ReadOnly final : public Environment {
   public:
    std::optional<Value> read(std::string_view) const override { return Value(1); }
    std::optional<std::string> write(std::string_view name, const Value&, bool) override {
      return "blackboard entry '" + std::string(name) + "' is read-only";
    }
  } env;
  auto result = parsed("a := 2; b := 3").evaluate(env);
  ASSERT_TRUE(std::holds_alternative<EvalError>(result));
  EXPECT_EQ(std::get<EvalError>(result).message, "blackboard entry 'a' is read-only");
}

TEST(ScriptVariables, VariablesListsUsesInOrderOfFirstAppearance) {
  const Script s = parsed("a := b + 1; c = a; d += 2; @e; f := f + 1; g := 1; g");
  using U = Script::VariableUse;
  const std::vector<U> expected = {
      U{"a", true, true, true},  U{"b", true, false, false},  U{"c", false, true, false},
      U{"d", true, true, false}, U{"@e", true, false, false}, U{"f", true, true, true},
      U{"g", true, true, true},
  };
  EXPECT_EQ(s.variables(), expected);
}

TEST(ScriptVariables, VariablesCountsUsesAShortCircuitMaySkip) {
  const Script s = parsed("false && (x := y)");
  using U = Script::VariableUse;
  const std::vector<U> expected = {U{"x", false, true, true}, U{"y", true, false, false}};
  EXPECT_EQ(s.variables(), expected);
  EXPECT_TRUE(parsed("1 + 2").variables().empty());
  const std::vector<U> written = {U{"x", false, true, false}};
  EXPECT_EQ(parsed("x = 1; x = 2").variables(), written);
}

// ------------------------------------------------------------------------------ Statements

TEST(ScriptStatements, LastStatementGivesTheResult) {
  MapEnvironment env;
  EXPECT_EQ(run("a := 1; b := a + 1; b * 10", env), Value(20));
  EXPECT_EQ(run("a := 5;", env), Value(5));
  EXPECT_EQ(run(";;a;;", env), Value(5));
  EXPECT_EQ(run("a := 1\n;\n a + 1", env), Value(2));
}

TEST(ScriptStatements, EmptyScriptEvaluatesToEmpty) {
  EXPECT_EQ(run(""), Value());
  EXPECT_EQ(run("  \t\n "), Value());
  EXPECT_EQ(run(";"), Value());
}

TEST(ScriptStatements, AnErrorStopsTheScriptAndKeepsEarlierWrites) {
  MapEnvironment env;
  EXPECT_EQ(evalError("a := 1; b := missing; c := 3", env), "variable 'missing' does not exist");
  EXPECT_EQ(env.at("a"), Value(1));
  EXPECT_FALSE(env.has("b"));
  EXPECT_FALSE(env.has("c"));
}

TEST(ScriptStatements, ParsedScriptKeepsItsSourceAndCopiesShareIt) {
  const Script s = parsed("x := x + 1");
  const Script copy = s;  // NOLINT(performance-unnecessary-copy-initialization)
  EXPECT_EQ(copy.source(), "x := x + 1");
  MapEnvironment env;
  env.vars["x"] = Value(0);
  ASSERT_TRUE(std::holds_alternative<Value>(s.evaluate(env)));
  ASSERT_TRUE(std::holds_alternative<Value>(copy.evaluate(env)));
  EXPECT_EQ(env.at("x"), Value(2));
}

// ---------------------------------------------------------------------------- Parse errors

struct ParseErrorCase {
  const char* source;
  const char* message;
  int column;
  int line = 1;
};

TEST(ScriptParseErrors, MessagesAndColumns) {
  const ParseErrorCase cases[] = {
      {"a + b )", "unexpected token ')'", 7},
      {"a b", "unexpected token 'b'", 3},
      {"x := ;", "unexpected token ';'", 6},
      {"1 +", "unexpected end of script", 4},
      {"()", "unexpected token ')'", 2},
      {"'abc", "unterminated string", 1},
      {"x := \"abc", "unterminated string", 6},
      {"'abc\\", "unterminated string", 1},
      {"a ? b", "expected ':' in ternary expression", 6},
      {"a ? b ; c", "expected ':' in ternary expression", 7},
      {"a # b", "unknown character '#'", 3},
      {"a.b", "unknown character '.'", 2},
      {"a & b", "unknown character '&'; did you mean '&&'?", 3},
      {"a | b", "unknown character '|'; did you mean '||'?", 3},
      {"x := \x01", "unknown character 0x01", 6},
      {"3 = x", "left side of '=' must be a variable", 3},
      {"x + 1 := 2", "left side of ':=' must be a variable", 7},
      {"-x += 1", "left side of '+=' must be a variable", 4},
      {"'s' /= 2", "left side of '/=' must be a variable", 5},
      {"(1 + 2", "expected ')'", 7},
      {"(1 + 2 3", "expected ')'", 8},
      {"12abc", "malformed number '12abc'", 1},
      {"x := 1e", "malformed number '1e'", 6},
      {"0x", "malformed number '0x'", 1},
      {"0xG1", "malformed number '0xG1'", 1},
      {"0x10000000000000000", "number out of range '0x10000000000000000'", 1},
      {"1 + 1e999", "number out of range '1e999'", 5},
      {"'a\\qb'", "unknown escape sequence '\\q'", 3},
      {"@ + 1", "expected a name after '@'", 1},
      {"a := 1;\n  b +* 2", "unexpected token '*'", 6, 2},
      {"'multi\nline' +", "unexpected end of script", 8, 2},
  };
  for (const ParseErrorCase& c : cases) {
    SCOPED_TRACE(c.source);
    const ParseError e = parseError(c.source);
    EXPECT_EQ(e.message, c.message);
    EXPECT_EQ(e.column, c.column);
    EXPECT_EQ(e.line, c.line);
  }
}

TEST(ScriptParseErrors, LongTokensAreShortenedInMessages) {
  const std::string name(100, 'v');
  const ParseError e = parseError("1 " + name);
  EXPECT_EQ(e.message, "unexpected token '" + std::string(40, 'v') + "...'");
  EXPECT_EQ(e.column, 3);
}

// --------------------------------------------------------------------------- Hostile input

TEST(ScriptHostileInput, NestingUpToTheLimitParses) {
  const int n = kMaxNestingDepth;
  const std::string source = std::string(n, '(') + "1" + std::string(n, ')');
  EXPECT_EQ(run(source), Value(1));
  // Every precedence level at every depth, all of it evaluated: each level opens four nesting
  // levels ('(', ':=', '!', '!') and gives true.
  std::string mixed = "true";
  for (int i = 0; i < n / 4; ++i) {
    mixed = "(x := !!" + mixed + " && 1 == 1 > -2 .. 0 + 1 * 3 % 5 ? 'a' .. 'b' == 'ab' : 0 || 0)";
  }
  MapEnvironment env;
  EXPECT_EQ(run(mixed, env), Value(true));
  EXPECT_EQ(env.at("x"), Value(true));
  EXPECT_EQ(parseError("(x := !!" + mixed + ")").message, "expression nested too deeply");
}

TEST(ScriptHostileInput, DeeperNestingIsAParseErrorNotACrash) {
  const int n = kMaxNestingDepth + 1;
  ParseError e = parseError(std::string(n, '(') + "1" + std::string(n, ')'));
  EXPECT_EQ(e.message, "expression nested too deeply");
  EXPECT_EQ(e.column, n);
  for (const char* unit : {"(", "!", "-", "x := ", "x ? 1 : ", "1 ? "}) {
    SCOPED_TRACE(unit);
    std::string source;
    for (int i = 0; i < 100000; ++i) {
      source += unit;
    }
    e = parseError(source);
    EXPECT_EQ(e.message, "expression nested too deeply");
  }
}

// Runs parse + evaluate of `source` on a thread with a stack of `stack_bytes`; a stack overflow
// would crash the test program.
std::string parseAndEvaluateOnSmallStack(const std::string& source, size_t stack_bytes) {
  struct Job {
    const std::string* source;
    std::string outcome;
  } job{&source, {}};
  auto body = [](void* arg) -> void* {
    Job& j = *static_cast<Job*>(arg);
    auto script = Script::parse(*j.source);
    if (auto* error = std::get_if<ParseError>(&script)) {
      j.outcome = "parse error: " + error->message;
      return nullptr;
    }
    MapEnvironment env;
    const auto result = std::get<Script>(script).evaluate(env);
    j.outcome = std::holds_alternative<Value>(result)
                    ? std::get<Value>(result).toString()
                    : "eval error: " + std::get<EvalError>(result).message;
    return nullptr;
  };
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, stack_bytes);
  pthread_t thread;
  if (pthread_create(&thread, &attr, body, &job) != 0) {
    return "pthread_create failed";
  }
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attr);
  return job.outcome;
}

TEST(ScriptHostileInput, WorstCaseNestingFitsInASmallStack) {
#if defined(__SANITIZE_ADDRESS__)
  const size_t stack = 8u << 20;  // sanitizer frames are several times larger
#else
  const size_t stack = 512u << 10;  // the header promises about 200 KiB
#endif
  // Each level nests four times ('(', ':=', '?', unary '-') and runs through every binary level.
  std::string deepest = "1";
  for (int i = 0; i < kMaxNestingDepth / 4; ++i) {
    deepest = "(x := 1 ? 1 || 1 && 1 == 1 < 1 .. 1 + 1 * -" + deepest + " : 0)";
  }
  EXPECT_EQ(parseAndEvaluateOnSmallStack(deepest, stack), "true");
  // Evaluated all the way down: -(-(...(1)...)).
  std::string evaluated = "1";
  for (int i = 0; i < kMaxNestingDepth / 4; ++i) {
    evaluated = "(x := 1 ? 0 + 1 * -" + evaluated + " : 0)";
  }
  EXPECT_EQ(parseAndEvaluateOnSmallStack(evaluated, stack), "1");
  EXPECT_EQ(parseAndEvaluateOnSmallStack(std::string(100000, '('), stack),
            "parse error: expression nested too deeply");
}

TEST(ScriptHostileInput, LongFlatExpressionsNeedNoDeepRecursion) {
  // 200000 operands of one level make one Chain node: parse and evaluate stay flat.
  std::string source = "0";
  for (int i = 0; i < 200000; ++i) {
    source += i % 2 ? "+1" : "-1+2";
  }
  EXPECT_EQ(run(source), Value(200000));
  std::string ands = "true";
  for (int i = 0; i < 100000; ++i) {
    ands += " && true";
  }
  EXPECT_EQ(run(ands), Value(true));
}

TEST(ScriptHostileInput, OneMegabyteScriptParses) {
  std::string source = "x := 0;";
  while (source.size() < (1u << 20)) {
    source += "x := x + 1; ";
  }
  const size_t statements = (source.size() - 7) / 12;
  MapEnvironment env;
  EXPECT_EQ(run(source, env), Value(static_cast<int64_t>(statements)));
}

TEST(ScriptHostileInput, RandomBytesNeverCrash) {
  std::mt19937 rng(1234);
  const std::string alphabet = "()!-+*/%.:=;?'\"\\&|<>ab_@019ex \n";
  std::uniform_int_distribution<size_t> pick(0, alphabet.size() - 1);
  std::uniform_int_distribution<int> length(0, 40);
  int parsed_ok = 0;
  for (int i = 0; i < 5000; ++i) {
    std::string source;
    for (int n = length(rng); n > 0; --n) {
      source += alphabet[pick(rng)];
    }
    auto result = Script::parse(source);
    if (const auto* error = std::get_if<ParseError>(&result)) {
      EXPECT_FALSE(error->message.empty());
      EXPECT_GE(error->column, 1);
      continue;
    }
    ++parsed_ok;
    MapEnvironment env;
    env.vars["a"] = Value(2);
    env.vars["b"] = Value("9");
    const auto value = std::get<Script>(result).evaluate(env);
    if (const auto* error = std::get_if<EvalError>(&value)) {
      EXPECT_FALSE(error->message.empty());
    }
  }
  EXPECT_GT(parsed_ok, 100);
}

// ------------------------------------------------------------------------------ Allocation

TEST(ScriptAllocation, NumericAndBooleanEvaluationDoesNotAllocate) {
  MapEnvironment env;
  env.vars["a"] = Value(2);
  env.vars["b"] = Value("x");
  env.vars["n"] = Value(0);
  env.vars["r"] = Value(0.5);
  const Script condition = parsed("a < 3 && b == 'x'");
  const Script update = parsed("n += 1; r := r * 2 - n % 3; !(n > 2) ? n * -1 : r / 4");
  const long before = g_allocations.load();
  for (int i = 0; i < 100; ++i) {
    const auto c = condition.evaluate(env);
    const auto u = update.evaluate(env);
    ASSERT_TRUE(std::holds_alternative<Value>(c));
    ASSERT_TRUE(std::holds_alternative<Value>(u));
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(env.at("n"), Value(100));
}

// ------------------------------------------------------------------- Randomized round trip

// A tiny reference for integer expressions over + - * % and unary minus, printed with only the
// parentheses precedence needs (plus some spare ones), so the parser's precedence and
// associativity are checked against an independent evaluation.
struct RefExpr {
  char op = 0;  // 0: literal or variable; 'n': unary minus; else the binary operator
  int64_t value = 0;
  std::string variable;
  std::unique_ptr<RefExpr> lhs, rhs;
};

int precedenceOf(const RefExpr& e) {
  if (e.op == 0) {
    return 4;
  }
  if (e.op == 'n') {
    return 3;
  }
  return e.op == '+' || e.op == '-' ? 1 : 2;
}

class RefGenerator {
 public:
  explicit RefGenerator(uint32_t seed) : rng_(seed) {}

  std::unique_ptr<RefExpr> expr(int depth) {
    auto e = std::make_unique<RefExpr>();
    const int kind = depth <= 0 ? 0 : std::uniform_int_distribution<int>(0, 9)(rng_);
    if (kind <= 1) {
      if (std::uniform_int_distribution<int>(0, 3)(rng_) == 0) {
        e->variable = std::uniform_int_distribution<int>(0, 1)(rng_) ? "v" : "s";
      } else {
        e->value = std::uniform_int_distribution<int64_t>(0, 99)(rng_);
      }
    } else if (kind == 2) {
      e->op = 'n';
      e->lhs = expr(depth - 1);
    } else {
      static constexpr char kOps[] = {'+', '-', '*', '%', '+', '-', '*'};
      e->op = kOps[std::uniform_int_distribution<int>(0, 6)(rng_)];
      e->lhs = expr(depth - 1);
      e->rhs = expr(depth - 1);
    }
    return e;
  }

  std::string print(const RefExpr& e) {
    if (e.op == 0) {
      return e.variable.empty() ? std::to_string(e.value) : e.variable;
    }
    if (e.op == 'n') {
      return "-" + child(*e.lhs, precedenceOf(e) > precedenceOf(*e.lhs));
    }
    const int p = precedenceOf(e);
    // Left-associative: a right operand of the same level needs parentheses.
    const std::string l = child(*e.lhs, precedenceOf(*e.lhs) < p);
    const std::string r = child(*e.rhs, precedenceOf(*e.rhs) <= p);
    return l + space() + e.op + space() + r;
  }

 private:
  std::string child(const RefExpr& e, bool needs_parens) {
    const bool spare = std::uniform_int_distribution<int>(0, 7)(rng_) == 0;
    return needs_parens || spare ? "(" + print(e) + ")" : print(e);
  }
  std::string space() { return std::uniform_int_distribution<int>(0, 1)(rng_) ? " " : ""; }

  std::mt19937 rng_;
};

// nullopt when a step overflows int64 (the sample is skipped); "error" text for modulo by 0.
struct RefResult {
  std::optional<int64_t> value;
  std::string error;
  bool overflow = false;
};

__extension__ using Wide = __int128;  // wide enough that no step of the reference overflows

RefResult reference(const RefExpr& e, int64_t v, int64_t s) {
  if (e.op == 0) {
    return {e.variable.empty() ? e.value : (e.variable == "v" ? v : s), "", false};
  }
  RefResult a = reference(*e.lhs, v, s);
  if (!a.value) {
    return a;
  }
  if (e.op == 'n') {
    if (*a.value == std::numeric_limits<int64_t>::min()) {
      return {std::nullopt, "", true};
    }
    return {-*a.value, "", false};
  }
  RefResult b = reference(*e.rhs, v, s);
  if (!b.value) {
    return b;
  }
  const Wide x = *a.value, y = *b.value;
  Wide r = 0;
  switch (e.op) {
    case '+':
      r = x + y;
      break;
    case '-':
      r = x - y;
      break;
    case '*':
      r = x * y;
      break;
    case '%':
      if (y == 0) {
        return {std::nullopt, "modulo by zero", false};
      }
      r = x % y;
      break;
  }
  if (r > std::numeric_limits<int64_t>::max() || r < std::numeric_limits<int64_t>::min()) {
    return {std::nullopt, "", true};
  }
  return {static_cast<int64_t>(r), "", false};
}

TEST(ScriptRandomized, IntegerExpressionsMatchAReferenceEvaluator) {
  RefGenerator generator(20240611);
  MapEnvironment env;
  env.vars["v"] = Value(-17);
  env.vars["s"] = Value("23");  // a numeric string from the command line acts as a number
  int compared = 0, errors = 0;
  for (int i = 0; i < 3000; ++i) {
    const auto e = generator.expr(6);
    const std::string source = generator.print(*e);
    const RefResult expected = reference(*e, -17, 23);
    if (expected.overflow) {
      continue;
    }
    SCOPED_TRACE(source);
    auto script = Script::parse(source);
    ASSERT_TRUE(std::holds_alternative<Script>(script));
    const auto result = std::get<Script>(script).evaluate(env);
    if (expected.value) {
      ASSERT_TRUE(std::holds_alternative<Value>(result)) << std::get<EvalError>(result).message;
      // A bare variable gives its value as it is; only arithmetic converts the string.
      const bool bare_string = e->op == 0 && e->variable == "s";
      EXPECT_EQ(std::get<Value>(result), bare_string ? Value("23") : Value(*expected.value));
    } else {
      ASSERT_TRUE(std::holds_alternative<EvalError>(result));
      EXPECT_EQ(std::get<EvalError>(result).message, expected.error);
      ++errors;
    }
    ++compared;
  }
  EXPECT_GT(compared, 2500);
  EXPECT_GT(errors, 10);
}

}  // namespace
}  // namespace laserbt::bt::script
