// Script::parse: a recursive-descent parser with precedence climbing for the binary operators.
// Parsing stops at the first error; the nesting guard keeps the recursion (and so the stack
// used by parse and evaluate) bounded whatever the input.

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "bt_nodes/script/lexer.h"
#include "bt_nodes/script/program.h"
#include "bt_nodes/script/script.h"

namespace laserbt::bt::script {
namespace detail {
namespace {

// Thrown inside the parser only and caught in Script::parse, which returns it as a value.
struct ParseFailure {
  ParseError error;
};

struct BinaryInfo {
  int level = 0;  // 0: not a binary operator; higher binds tighter
  BinaryOp op = BinaryOp::Add;
};

constexpr int kOrLevel = 1;
constexpr int kAndLevel = 2;

BinaryInfo binaryInfo(TokenKind kind) {
  switch (kind) {
    case TokenKind::OrOr:
      return {kOrLevel, BinaryOp::Add};
    case TokenKind::AndAnd:
      return {kAndLevel, BinaryOp::Add};
    case TokenKind::Equal:
      return {3, BinaryOp::Eq};
    case TokenKind::NotEqual:
      return {3, BinaryOp::Ne};
    case TokenKind::Less:
      return {4, BinaryOp::Lt};
    case TokenKind::LessEqual:
      return {4, BinaryOp::Le};
    case TokenKind::Greater:
      return {4, BinaryOp::Gt};
    case TokenKind::GreaterEqual:
      return {4, BinaryOp::Ge};
    case TokenKind::Concat:
      return {5, BinaryOp::Concat};
    case TokenKind::Plus:
      return {6, BinaryOp::Add};
    case TokenKind::Minus:
      return {6, BinaryOp::Sub};
    case TokenKind::Star:
      return {7, BinaryOp::Mul};
    case TokenKind::Slash:
      return {7, BinaryOp::Div};
    case TokenKind::Percent:
      return {7, BinaryOp::Mod};
    default:
      return {};
  }
}

bool assignOp(TokenKind kind, AssignOp& op) {
  switch (kind) {
    case TokenKind::ColonAssign:
      op = AssignOp::Create;
      return true;
    case TokenKind::Assign:
      op = AssignOp::Set;
      return true;
    case TokenKind::PlusAssign:
      op = AssignOp::Add;
      return true;
    case TokenKind::MinusAssign:
      op = AssignOp::Sub;
      return true;
    case TokenKind::StarAssign:
      op = AssignOp::Mul;
      return true;
    case TokenKind::SlashAssign:
      op = AssignOp::Div;
      return true;
    default:
      return false;
  }
}

class Parser {
 public:
  explicit Parser(Program& program) : program_(program), lexer_(program.source) { advance(); }

  void parseScript() {
    for (;;) {
      while (token_.kind == TokenKind::Semicolon) {
        advance();
      }
      if (token_.kind == TokenKind::End) {
        return;
      }
      program_.statements.push_back(parseAssignment());
      if (token_.kind == TokenKind::Semicolon) {
        continue;
      }
      if (token_.kind == TokenKind::End) {
        return;
      }
      unexpected();
    }
  }

 private:
  // Where a token starts; kept instead of whole tokens so that parse frames stay small.
  struct Position {
    int line;
    int column;
  };
  static Position at(const Token& t) { return Position{t.line, t.column}; }

  // Counts one level of nesting for as long as it lives.
  class NestingGuard {
   public:
    NestingGuard(Parser& parser, Position at) : parser_(parser) {
      if (++parser_.depth_ > kMaxNestingDepth) {
        parser_.fail("expression nested too deeply", at);
      }
    }
    ~NestingGuard() { --parser_.depth_; }
    NestingGuard(const NestingGuard&) = delete;
    NestingGuard& operator=(const NestingGuard&) = delete;

   private:
    Parser& parser_;
  };

  [[noreturn]] void fail(std::string message, Position at) {
    throw ParseFailure{ParseError{std::move(message), at.column, at.line}};
  }
  [[noreturn]] void fail(std::string message, const Token& token) {
    fail(std::move(message), at(token));
  }

  [[noreturn]] void unexpected() {
    switch (token_.kind) {
      case TokenKind::End:
        fail("unexpected end of script", token_);
      case TokenKind::Error:
        fail(token_.text, token_);
      default:
        fail("unexpected token " + quoteForMessage(tokenText(token_)), token_);
    }
  }

  std::string_view tokenText(const Token& t) const {
    return std::string_view(program_.source).substr(t.begin, t.end - t.begin);
  }

  // Out of line: the Token temporary then lives in this frame, not in every recursive one.
  [[gnu::noinline]] void advance() { token_ = lexer_.next(); }

  void expect(TokenKind kind, const char* message) {
    if (token_.kind == TokenKind::Error) {
      unexpected();
    }
    if (token_.kind != kind) {
      fail(message, token_);
    }
    advance();
  }

  uint32_t add(Node node) {
    program_.nodes.push_back(node);
    return static_cast<uint32_t>(program_.nodes.size() - 1);
  }

  uint32_t constant(const Value& value) {
    program_.constants.push_back(value);
    return add(Node{NodeKind::Constant, AssignOp::Set,
                    static_cast<uint32_t>(program_.constants.size() - 1), 0, 0});
  }

  uint32_t nameIndex(std::string_view name) {
    const auto [it, inserted] =
        name_index_.try_emplace(std::string(name), static_cast<uint32_t>(program_.names.size()));
    if (inserted) {
      program_.names.emplace_back(name);
      reads_.push_back(0);
      program_.variables.push_back(Script::VariableUse{std::string(name), false, false, false});
    }
    return it->second;
  }

  // assignment := ternary [assign-op assignment]
  uint32_t parseAssignment() {
    const uint32_t target = parseTernary();
    AssignOp op;
    if (!assignOp(token_.kind, op)) {
      return target;
    }
    const Position op_at = at(token_);
    const Node& lhs = program_.nodes[target];
    if (lhs.kind != NodeKind::Variable) {
      fail(std::string("left side of '") + spelling(op) + "' must be a variable", op_at);
    }
    const uint32_t name = lhs.a;
    Script::VariableUse& use = program_.variables[name];
    use.assigned = true;
    use.created = use.created || op == AssignOp::Create;
    // The target was parsed as a read; only compound assignments really read it.
    if (op == AssignOp::Create || op == AssignOp::Set) {
      --reads_[name];
    }
    use.read = reads_[name] > 0;
    program_.nodes.pop_back();  // the Variable node just parsed for the target
    advance();
    NestingGuard guard(*this, op_at);
    const uint32_t value = parseAssignment();
    return add(Node{NodeKind::Assign, op, name, value, 0});
  }

  // ternary := binary ['?' assignment ':' assignment]
  uint32_t parseTernary() {
    const uint32_t condition = parseBinary(kOrLevel);
    if (token_.kind != TokenKind::Question) {
      return condition;
    }
    const Position question = at(token_);
    advance();
    NestingGuard guard(*this, question);
    const uint32_t if_true = parseAssignment();
    expect(TokenKind::Colon, "expected ':' in ternary expression");
    const uint32_t if_false = parseAssignment();
    return add(Node{NodeKind::Ternary, AssignOp::Set, condition, if_true, if_false});
  }

  // Precedence climbing: each loop turn gathers one run of operators of the same level.
  uint32_t parseBinary(int min_level) {
    uint32_t lhs = parseUnary();
    for (;;) {
      const BinaryInfo first = binaryInfo(token_.kind);
      if (first.level == 0 || first.level < min_level) {
        return lhs;
      }
      // Operands gather on pending_ (nested runs push above and remove their own), then move
      // to program_.items as one contiguous range.
      const size_t base = pending_.size();
      pending_.push_back(ChainItem{BinaryOp::Add, lhs});
      for (BinaryInfo info = first; info.level == first.level; info = binaryInfo(token_.kind)) {
        advance();
        const uint32_t operand = parseBinary(first.level + 1);
        pending_.push_back(ChainItem{info.op, operand});
      }
      const auto start = static_cast<uint32_t>(program_.items.size());
      const auto count = static_cast<uint32_t>(pending_.size() - base);
      program_.items.insert(program_.items.end(),
                            pending_.begin() + static_cast<std::ptrdiff_t>(base), pending_.end());
      pending_.resize(base);
      const NodeKind kind = first.level == kOrLevel    ? NodeKind::Or
                            : first.level == kAndLevel ? NodeKind::And
                                                       : NodeKind::Chain;
      lhs = add(Node{kind, AssignOp::Set, start, count, 0});
    }
  }

  // unary := ('!' | '-') unary | primary
  uint32_t parseUnary() {
    if (token_.kind != TokenKind::Not && token_.kind != TokenKind::Minus) {
      return parsePrimary();
    }
    const bool is_not = token_.kind == TokenKind::Not;
    const Position op = at(token_);
    advance();
    NestingGuard guard(*this, op);
    const uint32_t operand = parseUnary();
    if (is_not) {
      return add(Node{NodeKind::Not, AssignOp::Set, operand, 0, 0});
    }
    return add(Node{NodeKind::Negate, AssignOp::Set, operand, 0, 0});
  }

  uint32_t parsePrimary() {
    switch (token_.kind) {
      case TokenKind::Number:
      case TokenKind::String: {
        const uint32_t node = constant(token_.value);
        advance();
        return node;
      }
      case TokenKind::True:
      case TokenKind::False: {
        const bool b = token_.kind == TokenKind::True;
        advance();
        return constant(Value(b));
      }
      case TokenKind::Identifier: {
        const uint32_t name = nameIndex(tokenText(token_));
        program_.variables[name].read = true;
        ++reads_[name];
        advance();
        return add(Node{NodeKind::Variable, AssignOp::Set, name, 0, 0});
      }
      case TokenKind::LParen: {
        const Position open = at(token_);
        advance();
        NestingGuard guard(*this, open);
        const uint32_t inner = parseAssignment();
        expect(TokenKind::RParen, "expected ')'");
        return inner;
      }
      default:
        unexpected();
    }
  }

  Program& program_;
  Lexer lexer_;
  Token token_;
  int depth_ = 0;
  std::unordered_map<std::string, uint32_t> name_index_;
  std::vector<int> reads_;  // per name: how many times it was parsed as a read
  std::vector<ChainItem> pending_;
};

}  // namespace

const char* spelling(BinaryOp op) {
  switch (op) {
    case BinaryOp::Add:
      return "+";
    case BinaryOp::Sub:
      return "-";
    case BinaryOp::Mul:
      return "*";
    case BinaryOp::Div:
      return "/";
    case BinaryOp::Mod:
      return "%";
    case BinaryOp::Concat:
      return "..";
    case BinaryOp::Eq:
      return "==";
    case BinaryOp::Ne:
      return "!=";
    case BinaryOp::Lt:
      return "<";
    case BinaryOp::Le:
      return "<=";
    case BinaryOp::Gt:
      return ">";
    case BinaryOp::Ge:
      return ">=";
  }
  return "?";
}

const char* spelling(AssignOp op) {
  switch (op) {
    case AssignOp::Create:
      return ":=";
    case AssignOp::Set:
      return "=";
    case AssignOp::Add:
      return "+=";
    case AssignOp::Sub:
      return "-=";
    case AssignOp::Mul:
      return "*=";
    case AssignOp::Div:
      return "/=";
  }
  return "?";
}

}  // namespace detail

Script::Script(std::shared_ptr<const detail::Program> program) : program_(std::move(program)) {}

std::variant<Script, ParseError> Script::parse(std::string_view source) {
  auto program = std::make_shared<detail::Program>();
  program->source = std::string(source);
  try {
    detail::Parser parser(*program);
    parser.parseScript();
  } catch (detail::ParseFailure& failure) {
    return std::move(failure.error);
  }
  return Script(std::move(program));
}

const std::string& Script::source() const { return program_->source; }

const std::vector<Script::VariableUse>& Script::variables() const { return program_->variables; }

}  // namespace laserbt::bt::script
