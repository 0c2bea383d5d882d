#pragma once
// Splits script source into tokens, one at a time, with their line and column.

#include <cstddef>
#include <string>
#include <string_view>

#include "bt_nodes/script/script.h"

namespace laserbt::bt::script::detail {

enum class TokenKind {
  End,
  Error,  // a lexical error; Token::text holds the message
  Number,
  String,
  Identifier,
  True,
  False,
  LParen,
  RParen,
  Semicolon,
  Question,
  Colon,
  Not,
  AndAnd,
  OrOr,
  Equal,
  NotEqual,
  Less,
  LessEqual,
  Greater,
  GreaterEqual,
  Concat,
  Plus,
  Minus,
  Star,
  Slash,
  Percent,
  ColonAssign,
  Assign,
  PlusAssign,
  MinusAssign,
  StarAssign,
  SlashAssign,
};

struct Token {
  TokenKind kind = TokenKind::End;
  size_t begin = 0;  // byte offsets in the source
  size_t end = 0;
  int line = 1;      // 1-based
  int column = 1;    // 1-based byte column within the line
  Value value;       // Number and String literals
  std::string text;  // Error: the message
};

class Lexer {
 public:
  explicit Lexer(std::string_view source) : source_(source) {}
  Token next();

 private:
  Token make(TokenKind kind, size_t begin, size_t length);
  Token error(size_t at, std::string message);
  Token number(size_t begin);
  Token string(size_t begin);
  void skipSpace();
  int columnOf(size_t offset) const { return static_cast<int>(offset - line_start_) + 1; }

  std::string_view source_;
  size_t pos_ = 0;
  size_t line_start_ = 0;
  int line_ = 1;
};

/// Source text quoted for a message, shortened when long: 'abc', 'abcdef...'.
std::string quoteForMessage(std::string_view text);

}  // namespace laserbt::bt::script::detail
