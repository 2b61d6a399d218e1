// The reader of model expressions (core/expr/expression_build.hpp): it builds what GiNaC's
// own reader builds (GiNaC is the oracle, expression by expression), and it refuses, with
// the position, the values GiNaC cannot build: a division by zero, 0 to a power that is not
// positive, log(0), atan2(0, 0) and exact numbers past the digit limit (unguarded,
// (9^9)^(9^9) runs for minutes and takes gigabytes: the test's timeout catches that).
#include <gtest/gtest.h>

#include <ginac/ginac.h>
#include <string>

#include "tlqr/expr/expression_build.hpp"
#include "tlqr/expr/expression_check.hpp"

namespace tlqr::internal {
namespace {

struct Names {
  GiNaC::realsymbol x{"x"}, y{"y"}, dt{"dt"};
  Bindings bindings{{"x", x}, {"y", y}, {"dt", dt}};
  GiNaC::symtab table{{"x", x}, {"y", y}, {"dt", dt}};
  std::set<std::string> symbols{"x", "y", "dt"};
};

GiNaC::ex Build(const Names& n, const std::string& text) {
  int nodes = 0;
  const std::string error = CheckExpression(text, n.symbols, 400, nodes);
  EXPECT_EQ(error, "") << text;
  return BuildExpression(text, n.bindings);
}

TEST(ExpressionBuild, BuildsWhatGinacsOwnReaderBuilds) {
  Names n;
  GiNaC::parser reader(n.table, true);  // GiNaC's functions have the grammar's names
  const char* kTexts[] = {
      "x", "2", "0.5", ".5", "5.", "1e-3", "2.5E+2", "1e3*x", "-x^2", "+x - y", "x^-2",
      "x^+3", "-(x - y)^2", "2*x/3", "x/y/dt", "x*y*dt", "(x)", "((x + y))",
      "x^0.5", "x^(1/3)", "2^10", "2^-3", "(-8)^(1/3)", "sqrt(x^2 + y^2)",
      "sin(x)*cos(y) - tan(x/2)", "exp(-x)*log(1 + y^2)", "abs(x - y)", "atan2(y, x)",
      "x + x + x", "x*x*x", "x - x", "0*x", "3/6", "0.1 + 0.2", "x*(1/3)*3",
      "dt*(x + 2*y)^2 - dt^3", "exp(log(x))", "sqrt(4)", "sqrt(-4)", "1 \t+\n x",
  };
  for (const char* text : kTexts) {
    const GiNaC::ex mine = Build(n, text), theirs = reader(text);
    EXPECT_TRUE(mine.is_equal(theirs)) << text << ": " << mine << " vs GiNaC's " << theirs;
  }
  // min and max are the grammar's own: (a + b -/+ |a - b|) / 2.
  const GiNaC::ex m = Build(n, "min(x, y) + max(x, 2*y)");
  EXPECT_TRUE(m.is_equal(reader("(x + y - abs(x - y))/2 + (x + 2*y + abs(x - 2*y))/2"))) << m;
}

TEST(ExpressionBuild, NamesAreReplacedByTheirValues) {
  Names n;
  Bindings shifted = n.bindings;
  shifted["x"] = n.x + n.dt * n.y;
  const GiNaC::ex e = BuildExpression("x^2 + sin(x)", shifted);
  const GiNaC::ex expected = GiNaC::pow(n.x + n.dt * n.y, 2) + GiNaC::sin(n.x + n.dt * n.y);
  EXPECT_TRUE(e.is_equal(expected)) << e;
}

// The message of the value refused for `text`, "" when it builds.
std::string Refusal(const std::string& text) {
  Names n;
  try {
    Build(n, text);
    return "";
  } catch (const UndefinedValue& e) {
    return e.what();
  }
}

TEST(ExpressionBuild, RefusesADivisionByZeroWithThePositionOfTheSlash) {
  EXPECT_EQ(Refusal("x/0"), "a division by zero at position 2; write a denominator that is not 0");
  EXPECT_EQ(Refusal("1 + y/(x - x)"), "a division by zero at position 6; write a denominator that is not 0");
  EXPECT_EQ(Refusal("x/0.0"), "a division by zero at position 2; write a denominator that is not 0");
  EXPECT_EQ(Refusal("x/(0*y)"), "a division by zero at position 2; write a denominator that is not 0");
  EXPECT_EQ(Refusal("x/(x - y)"), "");
}

TEST(ExpressionBuild, RefusesZeroToAPowerThatIsNotPositive) {
  const std::string m = "0 raised to a power that is not a positive number at position ";
  EXPECT_EQ(Refusal("0^0"), m + "2; write a base that is not 0 or a positive exponent");
  EXPECT_EQ(Refusal("x + (x - x)^-1"), m + "12; write a base that is not 0 or a positive exponent");
  EXPECT_EQ(Refusal("0^x"), m + "2; write a base that is not 0 or a positive exponent");
  EXPECT_EQ(Refusal("0^2 + x"), "");
}

TEST(ExpressionBuild, RefusesLogOfZeroAndAtan2OfTwoZeros) {
  EXPECT_EQ(Refusal("x + log(0)"), "log(0) at position 5; write an argument that is not 0");
  EXPECT_EQ(Refusal("atan2(0, x - x)"), "atan2(0, 0) at position 1; write arguments that are not both 0");
  EXPECT_EQ(Refusal("atan2(0, x)"), "");
}

TEST(ExpressionBuild, RefusesPowersOfNumbersPastAThousandDigits) {
  const std::string m = "a power whose value has more than 1000 digits at position ";
  const std::string fix = "; write a smaller power";
  EXPECT_EQ(Refusal("(9^9)^(9^9)"), m + "6" + fix);
  EXPECT_EQ(Refusal("2^(9^9)"), m + "2" + fix);
  EXPECT_EQ(Refusal("((3*x)^999)^999"), m + "12" + fix);
  // Decimals too: GiNaC's own exponent of 0.001^(10^21) is out of its range (it throws).
  EXPECT_EQ(Refusal("0.001^(2200650095576030431002)*x"), m + "6" + fix);
  EXPECT_EQ(Refusal("2.0^(9^9)*x"), m + "4" + fix);
  // 2^3000 has 904 digits, 2^3400 has 1024; 0.5^3000 is about 1e-903.
  EXPECT_EQ(Refusal("2^3000*x"), "");
  EXPECT_EQ(Refusal("0.5^3000*x"), "");
  EXPECT_NE(Refusal("2^3400*x"), "");
  // A power of a name has no number to raise; 1 and 0 raised stay 1 and 0.
  EXPECT_EQ(Refusal("x^(9^9)"), "");
  EXPECT_EQ(Refusal("1^(9^9)*x + 0^(9^9)"), "");
}

}  // namespace
}  // namespace tlqr::internal
