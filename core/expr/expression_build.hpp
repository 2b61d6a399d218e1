#pragma once
/// @file expression_build.hpp
/// Builds the GiNaC expression of a model expression that CheckExpression accepted (the
/// grammar of expression_check.hpp), each name bound to a value. GiNaC simplifies as it
/// builds; a few values it cannot build are refused here before GiNaC tries (docs/models.md
/// "Values an expression cannot have"):
///   - a division by zero and 0 raised to a power that is not a positive number (GiNaC throws
///     and loses the half-built term);
///   - log(0);
///   - a power of a number whose value has more than kMaxPowerDigits digits: integers and
///     fractions are exact ((9^9)^(9^9) would take minutes and gigabytes), and a decimal
///     raised that far leaves GiNaC's range (0.001^(10^21) throws and loses the term).
/// Zero means zero as GiNaC sees it after its own simplification: 1/(v - v) is refused too.

#include <ginac/ginac.h>

#include <map>
#include <stdexcept>
#include <string>

namespace tlqr::internal {

/// The most decimal digits a power of a number may have (its value past 1e1000 or below
/// 1e-1000).
inline constexpr double kMaxPowerDigits = 1000;

/// A value the expression cannot have. `what` and `fix` are the message's two halves;
/// `position` is the 1-based character of the operator or function that would make it.
struct UndefinedValue : std::domain_error {
  UndefinedValue(std::string what_text, std::size_t at, std::string fix_text)
      : std::domain_error(what_text + " at position " + std::to_string(at) + "; " + fix_text),
        what_part(std::move(what_text)),
        fix(std::move(fix_text)),
        position(at) {}
  std::string what_part, fix;
  std::size_t position;
};

/// Each name of the expression and its value (a symbol, or an expression of symbols).
using Bindings = std::map<std::string, GiNaC::ex>;

/// The expression `text` with every name replaced by its value in `names`. `text` must
/// have passed CheckExpression with the names of `names`; throws UndefinedValue.
GiNaC::ex BuildExpression(const std::string& text, const Bindings& names);

}  // namespace tlqr::internal
