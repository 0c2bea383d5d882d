#include "bt_nodes/script/lexer.h"

#include <utility>

#include "bt_nodes/script/number.h"

namespace laserbt::bt::script::detail {
namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }
bool isIdentStart(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == '@';
}
bool isIdentChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || isDigit(c);
}

}  // namespace

std::string quoteForMessage(std::string_view text) {
  constexpr size_t kMaxShown = 40;
  if (text.size() <= kMaxShown) {
    return "'" + std::string(text) + "'";
  }
  return "'" + std::string(text.substr(0, kMaxShown)) + "...'";
}

void Lexer::skipSpace() {
  while (pos_ < source_.size()) {
    const char c = source_[pos_];
    if (c == '\n') {
      ++line_;
      line_start_ = pos_ + 1;
    } else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') {
      return;
    }
    ++pos_;
  }
}

Token Lexer::make(TokenKind kind, size_t begin, size_t length) {
  Token t;
  t.kind = kind;
  t.begin = begin;
  t.end = begin + length;
  t.line = line_;
  t.column = columnOf(begin);
  pos_ = begin + length;
  return t;
}

Token Lexer::error(size_t at, std::string message) {
  Token t = make(TokenKind::Error, at, 0);
  t.text = std::move(message);
  return t;
}

Token Lexer::number(size_t begin) {
  size_t i = begin;
  const size_t n = source_.size();
  if (i + 1 < n && source_[i] == '0' && (source_[i + 1] == 'x' || source_[i + 1] == 'X')) {
    i += 2;
  } else {
    while (i < n && isDigit(source_[i])) {
      ++i;
    }
    // A '.' belongs to the number only when a digit follows: "1..2" is 1 .. 2.
    if (i + 1 < n && source_[i] == '.' && isDigit(source_[i + 1])) {
      ++i;
      while (i < n && isDigit(source_[i])) {
        ++i;
      }
    }
    if (i < n && (source_[i] == 'e' || source_[i] == 'E')) {
      size_t j = i + 1;
      if (j < n && (source_[j] == '+' || source_[j] == '-')) {
        ++j;
      }
      if (j < n && isDigit(source_[j])) {
        i = j;
        while (i < n && isDigit(source_[i])) {
          ++i;
        }
      }
    }
  }
  // Letters or digits glued to a number make it malformed ("12abc", "1e", "0xZ").
  while (i < n && isIdentChar(source_[i])) {
    ++i;
  }
  const std::string_view text = source_.substr(begin, i - begin);
  Token t = make(TokenKind::Number, begin, i - begin);
  switch (parseNumber(text, /*allow_sign=*/false, t.value)) {
    case NumberStatus::Ok:
      return t;
    case NumberStatus::Malformed:
      return error(begin, "malformed number " + quoteForMessage(text));
    case NumberStatus::OutOfRange:
      return error(begin, "number out of range " + quoteForMessage(text));
  }
  return t;
}

Token Lexer::string(size_t begin) {
  const char quote = source_[begin];
  const int line = line_;
  const int column = columnOf(begin);
  std::string text;
  size_t i = begin + 1;
  while (i < source_.size() && source_[i] != quote) {
    char c = source_[i];
    if (c == '\\') {
      if (i + 1 >= source_.size()) {
        break;  // unterminated
      }
      const char e = source_[i + 1];
      switch (e) {
        case '\'':
        case '"':
        case '\\':
          c = e;
          break;
        case 'n':
          c = '\n';
          break;
        case 't':
          c = '\t';
          break;
        default: {
          Token t = error(i, "unknown escape sequence '\\" + std::string(1, e) + "'");
          return t;
        }
      }
      ++i;
    } else if (c == '\n') {
      ++line_;
      line_start_ = i + 1;
    }
    text.push_back(c);
    ++i;
  }
  if (i >= source_.size() || source_[i] != quote) {  // ran out, maybe on a final backslash
    Token t;
    t.kind = TokenKind::Error;
    t.begin = t.end = begin;
    t.line = line;
    t.column = column;
    t.text = "unterminated string";
    pos_ = source_.size();
    return t;
  }
  Token t;
  t.kind = TokenKind::String;
  t.begin = begin;
  t.end = i + 1;
  t.line = line;
  t.column = column;
  t.value = Value(std::move(text));
  pos_ = i + 1;
  return t;
}

Token Lexer::next() {
  skipSpace();
  const size_t b = pos_;
  if (b >= source_.size()) {
    return make(TokenKind::End, b, 0);
  }
  const char c = source_[b];
  const char d = b + 1 < source_.size() ? source_[b + 1] : '\0';
  if (isDigit(c) || (c == '.' && isDigit(d))) {
    return number(b);
  }
  if (c == '\'' || c == '"') {
    return string(b);
  }
  if (isIdentStart(c)) {
    size_t i = b + 1;
    while (i < source_.size() && isIdentChar(source_[i])) {
      ++i;
    }
    const std::string_view word = source_.substr(b, i - b);
    if (word == "@") {
      return error(b, "expected a name after '@'");
    }
    if (word == "true") {
      return make(TokenKind::True, b, i - b);
    }
    if (word == "false") {
      return make(TokenKind::False, b, i - b);
    }
    return make(TokenKind::Identifier, b, i - b);
  }
  switch (c) {
    case '(':
      return make(TokenKind::LParen, b, 1);
    case ')':
      return make(TokenKind::RParen, b, 1);
    case ';':
      return make(TokenKind::Semicolon, b, 1);
    case '?':
      return make(TokenKind::Question, b, 1);
    case ':':
      return d == '=' ? make(TokenKind::ColonAssign, b, 2) : make(TokenKind::Colon, b, 1);
    case '!':
      return d == '=' ? make(TokenKind::NotEqual, b, 2) : make(TokenKind::Not, b, 1);
    case '=':
      return d == '=' ? make(TokenKind::Equal, b, 2) : make(TokenKind::Assign, b, 1);
    case '<':
      return d == '=' ? make(TokenKind::LessEqual, b, 2) : make(TokenKind::Less, b, 1);
    case '>':
      return d == '=' ? make(TokenKind::GreaterEqual, b, 2) : make(TokenKind::Greater, b, 1);
    case '+':
      return d == '=' ? make(TokenKind::PlusAssign, b, 2) : make(TokenKind::Plus, b, 1);
    case '-':
      return d == '=' ? make(TokenKind::MinusAssign, b, 2) : make(TokenKind::Minus, b, 1);
    case '*':
      return d == '=' ? make(TokenKind::StarAssign, b, 2) : make(TokenKind::Star, b, 1);
    case '/':
      return d == '=' ? make(TokenKind::SlashAssign, b, 2) : make(TokenKind::Slash, b, 1);
    case '%':
      return make(TokenKind::Percent, b, 1);
    case '&':
      if (d == '&') {
        return make(TokenKind::AndAnd, b, 2);
      }
      return error(b, "unknown character '&'; did you mean '&&'?");
    case '|':
      if (d == '|') {
        return make(TokenKind::OrOr, b, 2);
      }
      return error(b, "unknown character '|'; did you mean '||'?");
    case '.':
      if (d == '.') {
        return make(TokenKind::Concat, b, 2);
      }
      break;
    default:
      break;
  }
  const unsigned char u = static_cast<unsigned char>(c);
  if (u < 0x20 || u >= 0x7f) {
    static const char kHex[] = "0123456789ABCDEF";
    return error(b, std::string("unknown character 0x") + kHex[u >> 4] + kHex[u & 15]);
  }
  return error(b, "unknown character '" + std::string(1, c) + "'");
}

}  // namespace laserbt::bt::script::detail
