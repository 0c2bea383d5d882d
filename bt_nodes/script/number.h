#pragma once
// Numeric text shared by the lexer (literals) and the evaluator (numeric strings), so that a
// string converts to a number exactly when the same text would be a number literal.

#include <string_view>

#include "bt_nodes/script/script.h"

namespace laserbt::bt::script::detail {

enum class NumberStatus { Ok, Malformed, OutOfRange };

/// Reads the whole of `text` as a number: an optional sign (only when allow_sign), then a hex
/// integer `0x1F`, a decimal integer `42` or a real `3.5`, `3.`, `.5`, `1e-3`. A decimal integer
/// too large for int64 becomes a Double; a hex integer too large, or a real outside the double
/// range, is OutOfRange. On Ok, `out` holds an Int or a Double.
NumberStatus parseNumber(std::string_view text, bool allow_sign, Value& out);

}  // namespace laserbt::bt::script::detail
