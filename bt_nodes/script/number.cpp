#include "bt_nodes/script/number.h"

#include <charconv>
#include <cstdint>
#include <limits>
#include <system_error>

namespace laserbt::bt::script::detail {
namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }

int hexDigit(char c) {
  if (c >= '0' && c <= '9') {
    return c - '0';
  }
  if (c >= 'a' && c <= 'f') {
    return c - 'a' + 10;
  }
  if (c >= 'A' && c <= 'F') {
    return c - 'A' + 10;
  }
  return -1;
}

NumberStatus parseHex(std::string_view digits, bool negative, Value& out) {
  if (digits.empty()) {
    return NumberStatus::Malformed;
  }
  uint64_t magnitude = 0;
  bool too_big = false;
  for (char c : digits) {
    const int d = hexDigit(c);
    if (d < 0) {
      return NumberStatus::Malformed;
    }
    if (magnitude > (std::numeric_limits<uint64_t>::max() >> 4)) {
      too_big = true;
    }
    magnitude = (magnitude << 4) | static_cast<uint64_t>(d);
  }
  constexpr uint64_t kMaxPositive = std::numeric_limits<int64_t>::max();
  if (too_big || magnitude > kMaxPositive + (negative ? 1 : 0)) {
    return NumberStatus::OutOfRange;
  }
  if (!negative) {
    out = Value(static_cast<int64_t>(magnitude));
  } else if (magnitude == kMaxPositive + 1) {
    out = Value(std::numeric_limits<int64_t>::min());
  } else {
    out = Value(-static_cast<int64_t>(magnitude));
  }
  return NumberStatus::Ok;
}

// digits+ ['.' digits*] | '.' digits+, then optionally [eE] [+-]? digits+.
bool isDecimalReal(std::string_view s, bool& has_fraction_or_exponent) {
  size_t i = 0;
  size_t int_digits = 0, frac_digits = 0;
  while (i < s.size() && isDigit(s[i])) {
    ++i, ++int_digits;
  }
  has_fraction_or_exponent = false;
  if (i < s.size() && s[i] == '.') {
    has_fraction_or_exponent = true;
    ++i;
    while (i < s.size() && isDigit(s[i])) {
      ++i, ++frac_digits;
    }
  }
  if (int_digits + frac_digits == 0) {
    return false;
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    has_fraction_or_exponent = true;
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) {
      ++i;
    }
    size_t exp_digits = 0;
    while (i < s.size() && isDigit(s[i])) {
      ++i, ++exp_digits;
    }
    if (exp_digits == 0) {
      return false;
    }
  }
  return i == s.size();
}

}  // namespace

NumberStatus parseNumber(std::string_view text, bool allow_sign, Value& out) {
  bool negative = false;
  std::string_view body = text;
  if (allow_sign && !body.empty() && (body.front() == '+' || body.front() == '-')) {
    negative = body.front() == '-';
    body.remove_prefix(1);
  }
  if (body.size() >= 2 && body[0] == '0' && (body[1] == 'x' || body[1] == 'X')) {
    return parseHex(body.substr(2), negative, out);
  }
  bool real = false;
  if (!isDecimalReal(body, real)) {
    return NumberStatus::Malformed;
  }
  // from_chars takes a leading '-' but not '+': hand it the text from the '-' on, if any.
  const std::string_view number = negative ? text.substr(text.size() - body.size() - 1) : body;
  const char* first = number.data();
  const char* last = number.data() + number.size();
  if (!real) {
    int64_t i = 0;
    const auto [ptr, ec] = std::from_chars(first, last, i);
    if (ec == std::errc() && ptr == last) {
      out = Value(i);
      return NumberStatus::Ok;
    }
    // Too large for int64: fall through and read it as a Double.
  }
  double d = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, d);
  if (ec == std::errc::result_out_of_range) {
    return NumberStatus::OutOfRange;
  }
  if (ec != std::errc() || ptr != last) {
    return NumberStatus::Malformed;
  }
  out = Value(d);
  return NumberStatus::Ok;
}

}  // namespace laserbt::bt::script::detail
