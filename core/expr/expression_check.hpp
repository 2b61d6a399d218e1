#pragma once
/// @file expression_check.hpp
/// The grammar of a model expression (docs/models.md "Expressions"), checked before GiNaC
/// parses it, so that every mistake is reported with its position:
///   expr    := ['+'|'-'] term { ('+'|'-') term }
///   term    := power { ('*'|'/') power }
///   power   := primary [ '^' ['+'|'-'] primary ]   (a^b^c needs parentheses)
///   primary := number | name | function '(' expr { ',' expr } ')' | '(' expr ')'
/// with the functions sin cos tan exp log sqrt abs (one argument), atan2 min max (two).

#include <set>
#include <string>

namespace tlqr::internal {

/// The number of arguments of a function of the grammar; 0 when `name` is none.
int FunctionArity(const std::string& name);

/// "" when `text` follows the grammar and names only `symbols`; otherwise what is wrong,
/// "at position N" (1-based character), and what to change. `nodes` gets the number of
/// numbers, names and operators; more than `max_nodes` is an error too.
std::string CheckExpression(const std::string& text, const std::set<std::string>& symbols,
                            int max_nodes, int& nodes);

}  // namespace tlqr::internal
