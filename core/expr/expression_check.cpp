#include "tlqr/expr/expression_check.hpp"

#include <cctype>
#include <cstdlib>

namespace tlqr::internal {

int FunctionArity(const std::string& name) {
  static const struct {
    const char* name;
    int arity;
  } kFunctions[] = {{"sin", 1},  {"cos", 1},   {"tan", 1}, {"exp", 1}, {"log", 1}, {"sqrt", 1},
                    {"abs", 1},  {"atan2", 2}, {"min", 2}, {"max", 2}};
  for (const auto& f : kFunctions)
    if (name == f.name) return f.arity;
  return 0;
}

namespace {

// One character for a message: itself when printable, else its code.
std::string Shown(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x20 && u < 0x7f) return "'" + std::string(1, c) + "'";
  return "character code " + std::to_string(u);
}

// A recursive-descent recognizer of the grammar of the header; it builds nothing.
class Checker : ExpressionCursor {
 public:
  Checker(const std::string& text, const std::set<std::string>& symbols, int max_nodes)
      : ExpressionCursor(text), symbols_(symbols), max_nodes_(max_nodes) {}

  std::string Run(int& nodes) {
    Skip();
    if (pos_ == s_.size()) Error("the expression is empty", "write a math expression");
    if (error_.empty()) Expr(0);
    if (error_.empty() && pos_ != s_.size()) {
      if (s_[pos_] == ')')
        Error("unmatched ')'", "remove it or open a '(' before it");
      else
        Error("unexpected " + Shown(s_[pos_]),
              "put an operator (+ - * / ^) between two operands");
    }
    nodes = nodes_;
    return error_;
  }

 private:
  static constexpr int kMaxDepth = 64;  // nesting of parentheses and powers

  void Error(const std::string& what, const std::string& fix) {
    if (!error_.empty()) return;
    error_ = what + " at position " + std::to_string(pos_ + 1) + "; " + fix;
  }
  void Node() {
    if (++nodes_ > max_nodes_)
      Error("more than " + std::to_string(max_nodes_) + " numbers, names and operators",
            "write a shorter expression (docs/models.md \"Limits\")");
  }
  bool Depth(int depth) {
    if (depth > kMaxDepth) {
      Error("nested deeper than " + std::to_string(kMaxDepth) + " levels", "write a flatter expression");
      return false;
    }
    return true;
  }

  void Expr(int depth) {
    if (!Depth(depth)) return;
    if (Accept('+') || Accept('-')) Node();
    Term(depth);
    while (error_.empty() && (Accept('+') || Accept('-'))) {
      Node();
      Term(depth);
    }
  }
  void Term(int depth) {
    Power(depth);
    while (error_.empty() && (Accept('*') || Accept('/'))) {
      Node();
      Power(depth);
    }
  }
  void Power(int depth) {
    if (!Depth(depth)) return;
    Primary(depth);
    if (error_.empty() && Accept('^')) {
      Node();
      if (Accept('+') || Accept('-')) Node();
      Primary(depth + 1);
      Skip();
      if (error_.empty() && pos_ < s_.size() && s_[pos_] == '^')
        Error("a second '^' in a row", "use parentheses: a^(b^c) or (a^b)^c");
    }
  }
  void Primary(int depth) {
    Skip();
    if (!error_.empty()) return;
    if (pos_ == s_.size()) return Error("the expression ends early", "complete it with an operand");
    const char c = s_[pos_];
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') return Number();
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') return Name(depth);
    if (c == '(') {
      const std::size_t open = pos_;
      Accept('(');
      Expr(depth + 1);
      if (error_.empty() && !Accept(')')) {
        pos_ = open;
        Error("'(' is not closed", "add a ')'");
      }
      return;
    }
    Error("unexpected " + Shown(c), "expected a number, a name or '('");
  }
  void Number() {
    const std::size_t start = pos_;
    bool digits = false;
    while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) ++pos_, digits = true;
    if (pos_ < s_.size() && s_[pos_] == '.') {
      ++pos_;
      while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) ++pos_, digits = true;
    }
    if (!digits) {
      pos_ = start;
      return Error("a number without digits", "write e.g. 0.5");
    }
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      std::size_t p = pos_ + 1;
      if (p < s_.size() && (s_[p] == '+' || s_[p] == '-')) ++p;
      if (p == s_.size() || !std::isdigit(static_cast<unsigned char>(s_[p]))) {
        pos_ = start;
        return Error("a number with an incomplete exponent", "write e.g. 1e-3");
      }
      const std::size_t exponent = p;
      while (p < s_.size() && std::isdigit(static_cast<unsigned char>(s_[p]))) ++p;
      pos_ = p;
      // GiNaC reads 1e-30000000000000 exactly first, which never ends.
      if (p - exponent > 3) {
        pos_ = start;
        return Error("a number with an exponent of more than 3 digits",
                     "write a number between 1e-300 and 1e300 in magnitude, or 0");
      }
    }
    const double v = std::strtod(s_.substr(start, pos_ - start).c_str(), nullptr);
    if (!(v <= 1e300)) {
      pos_ = start;
      return Error("a number too large", "write a finite number");
    }
    if (v != 0 && v < 1e-300) {
      pos_ = start;
      return Error("a number too small", "write 0 or a number of at least 1e-300");
    }
    if (pos_ < s_.size() && (std::isalpha(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_')) {
      return Error("a name right after a number", "put '*' between them");
    }
    Node();
  }
  void Name(int depth) {
    const std::size_t start = pos_;
    while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_')) ++pos_;
    const std::string name = s_.substr(start, pos_ - start);
    Node();
    std::size_t after = pos_;
    Skip();
    const bool call = pos_ < s_.size() && s_[pos_] == '(';
    const int arity = FunctionArity(name);
    if (!call) {
      pos_ = after;
      if (symbols_.count(name)) return;
      pos_ = start;
      if (arity) return Error("function '" + name + "' without arguments", "write " + name + "(...)");
      return Error("unknown symbol '" + name + "'",
                   "use a state, a control, a parameter, dt or one of the functions sin cos tan "
                   "exp log sqrt abs atan2 min max");
    }
    if (!arity) {
      pos_ = start;
      if (symbols_.count(name))
        return Error("'" + name + "' is not a function", "put '*' between it and '('");
      return Error("unknown function '" + name + "'",
                   "use one of sin cos tan exp log sqrt abs atan2 min max");
    }
    const std::size_t open = pos_;
    Accept('(');
    int args = 0;
    if (pos_ < s_.size() && s_[pos_] == ')') {
      pos_ = start;
      return Error("'" + name + "' takes " + std::to_string(arity) + " argument" +
                       (arity > 1 ? "s" : "") + ", got 0",
                   "give " + std::to_string(arity));
    }
    do {
      Expr(depth + 1);
      ++args;
    } while (error_.empty() && Accept(','));
    if (!error_.empty()) return;
    if (!Accept(')')) {
      pos_ = open;
      return Error("'(' of '" + name + "' is not closed", "add a ')'");
    }
    if (args != arity) {
      pos_ = start;
      return Error("'" + name + "' takes " + std::to_string(arity) + " argument" +
                       (arity > 1 ? "s" : "") + ", got " + std::to_string(args),
                   "give " + std::to_string(arity));
    }
  }

  const std::set<std::string>& symbols_;
  const int max_nodes_;
  int nodes_ = 0;
  std::string error_;
};

}  // namespace

std::string CheckExpression(const std::string& text, const std::set<std::string>& symbols,
                            int max_nodes, int& nodes) {
  nodes = 0;
  return Checker(text, symbols, max_nodes).Run(nodes);
}

}  // namespace tlqr::internal
