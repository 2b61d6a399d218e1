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

/// A reader's place in an expression's text and its two moves (spaces, tabs and newlines
/// between tokens are skipped); the checker and the builder (expression_build.hpp) read
/// the same way.
class ExpressionCursor {
 protected:
  explicit ExpressionCursor(const std::string& text) : s_(text) {}
  void Skip() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n')) ++pos_;
  }
  /// Skips to the next token; when it is `c`, takes it and what follows it up to the next.
  bool Accept(char c) {
    Skip();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      Skip();
      return true;
    }
    return false;
  }
  const std::string& s_;
  std::size_t pos_ = 0;
};

/// The number of arguments of a function of the grammar; 0 when `name` is none.
int FunctionArity(const std::string& name);

/// "" when `text` follows the grammar and names only `symbols`; otherwise what is wrong,
/// "at position N" (1-based character), and what to change. `nodes` gets the number of
/// numbers, names and operators; more than `max_nodes` is an error too.
std::string CheckExpression(const std::string& text, const std::set<std::string>& symbols,
                            int max_nodes, int& nodes);

}  // namespace tlqr::internal
