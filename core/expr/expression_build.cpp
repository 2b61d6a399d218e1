#include "tlqr/expr/expression_build.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <vector>

#include "tlqr/expr/expression_check.hpp"

namespace tlqr::internal {
namespace {

using GiNaC::ex;

// How many decimal digits raising `n` to a power p multiplies by p: the decimal logarithm
// of its numerator or denominator, the larger, for an exact number; |log10 |n|| for a
// decimal (which GiNaC keeps with an exponent of its own: 0.001^(10^21) does not fit it);
// 0 for 0, 1 and -1.
double Digits(const GiNaC::numeric& n) {
  if (!n.is_real()) return std::max(Digits(n.real()), Digits(n.imag()));
  if (n.is_zero()) return 0;
  constexpr double kHuge = 1e9;
  if (!n.is_rational()) {
    const double v = std::abs(n.to_double());
    return v > 0 && std::isfinite(v) ? std::abs(std::log10(v)) : kHuge;
  }
  const GiNaC::numeric a = GiNaC::abs(n.numer()), b = n.denom();
  auto digits = [](const GiNaC::numeric& i) {
    const double v = i.to_double();
    return std::isfinite(v) ? std::log10(v) : i.int_length() * std::log10(2.0);
  };
  return std::max(digits(a), digits(b));
}

// The most Digits of a number in `e`.
double MostDigits(const ex& e) {
  double most = 0;
  for (auto it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (GiNaC::is_a<GiNaC::numeric>(*it)) most = std::max(most, Digits(GiNaC::ex_to<GiNaC::numeric>(*it)));
  return most;
}

// A recursive-descent reader of the grammar of expression_check.hpp; the text has been
// checked, so it only builds and refuses values.
class Builder : ExpressionCursor {
 public:
  Builder(const std::string& text, const Bindings& names) : ExpressionCursor(text), names_(names) {}

  ex Run() { return Expr(); }

 private:

  ex Expr() {
    Skip();
    bool negative = false;
    if (!Accept('+') && Accept('-')) negative = true;
    ex v = Term();
    if (negative) v = -v;
    for (;;) {
      if (Accept('+'))
        v = v + Term();
      else if (Accept('-'))
        v = v - Term();
      else
        return v;
    }
  }
  ex Term() {
    ex v = Power();
    for (;;) {
      Skip();
      const std::size_t at = pos_ + 1;
      if (Accept('*')) {
        v = v * Power();
      } else if (Accept('/')) {
        const ex d = Power();
        if (d.is_zero())
          throw UndefinedValue("a division by zero", at, "write a denominator that is not 0");
        v = v / d;
      } else {
        return v;
      }
    }
  }
  ex Power() {
    const ex base = Primary();
    Skip();
    const std::size_t at = pos_ + 1;
    if (!Accept('^')) return base;
    bool negative = false;
    if (!Accept('+') && Accept('-')) negative = true;
    ex exponent = Primary();
    if (negative) exponent = -exponent;
    return Pow(base, exponent, at);
  }
  static ex Pow(const ex& base, const ex& exponent, std::size_t at) {
    const bool numeric = GiNaC::is_a<GiNaC::numeric>(exponent);
    if (base.is_zero() && !(numeric && GiNaC::ex_to<GiNaC::numeric>(exponent).is_positive()))
      throw UndefinedValue("0 raised to a power that is not a positive number", at,
                           "write a base that is not 0 or a positive exponent");
    if (numeric) {
      const double digits = MostDigits(base);
      const double times = GiNaC::abs(GiNaC::ex_to<GiNaC::numeric>(exponent)).to_double();
      if (digits > 0 && !(digits * times <= kMaxPowerDigits))
        throw UndefinedValue("a power whose value has more than " +
                                 std::to_string(static_cast<int>(kMaxPowerDigits)) + " digits",
                             at, "write a smaller power");
    }
    return GiNaC::pow(base, exponent);
  }
  ex Primary() {
    Skip();
    const char c = s_[pos_];
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') return Number();
    if (c == '(') {
      Accept('(');
      const ex v = Expr();
      Accept(')');
      return v;
    }
    return Name();
  }
  ex Number() {
    const std::size_t start = pos_;
    while (pos_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '.')) ++pos_;
    std::string token = s_.substr(start, pos_ - start);
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      // Written as GiNaC's own reader writes it: E and a sign.
      token += 'E';
      ++pos_;
      if (s_[pos_] == '+' || s_[pos_] == '-')
        token += s_[pos_++];
      else
        token += '+';
      const std::size_t digits = pos_;
      while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) ++pos_;
      token += s_.substr(digits, pos_ - digits);
    }
    // As GiNaC's own reader: integers exact, decimals floating.
    return GiNaC::numeric(token.c_str());
  }
  ex Name() {
    const std::size_t start = pos_;
    while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_')) ++pos_;
    const std::string name = s_.substr(start, pos_ - start);
    Skip();
    if (pos_ >= s_.size() || s_[pos_] != '(') return names_.at(name);
    Accept('(');
    std::vector<ex> a;
    do a.push_back(Expr());
    while (Accept(','));
    Accept(')');
    return Call(name, a, start + 1);
  }
  static ex Call(const std::string& f, const std::vector<ex>& a, std::size_t at) {
    if (f == "sin") return GiNaC::sin(a[0]);
    if (f == "cos") return GiNaC::cos(a[0]);
    if (f == "tan") return GiNaC::tan(a[0]);
    if (f == "exp") return GiNaC::exp(a[0]);
    if (f == "log") {
      if (a[0].is_zero()) throw UndefinedValue("log(0)", at, "write an argument that is not 0");
      return GiNaC::log(a[0]);
    }
    if (f == "sqrt") return GiNaC::sqrt(a[0]);
    if (f == "abs") return GiNaC::abs(a[0]);
    if (f == "atan2") {
      if (a[0].is_zero() && a[1].is_zero())
        throw UndefinedValue("atan2(0, 0)", at, "write arguments that are not both 0");
      return GiNaC::atan2(a[0], a[1]);
    }
    // min and max as (a + b -/+ |a - b|) / 2 (docs/models.md "Expressions").
    if (f == "min") return (a[0] + a[1] - GiNaC::abs(a[0] - a[1])) / 2;
    return (a[0] + a[1] + GiNaC::abs(a[0] - a[1])) / 2;  // max, the last of the grammar
  }

  const Bindings& names_;
};

}  // namespace

ex BuildExpression(const std::string& text, const Bindings& names) { return Builder(text, names).Run(); }

}  // namespace tlqr::internal
