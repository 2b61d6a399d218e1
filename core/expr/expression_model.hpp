#pragma once
/// @file expression_model.hpp
/// Models defined in the request (docs/models.md "Models defined in the request"): the
/// dynamics are math expressions, checked by a math-only grammar, parsed and differentiated
/// exactly by GiNaC, and compiled into a small evaluation tape (no code is executed or
/// compiled at run time). A compiled model is cached by the definition's content, so a
/// repeated request does not parse again.

#include <memory>
#include <string>

#include "tlqr/models/model.hpp"
#include "tlqr/types/request.hpp"

namespace tlqr {

/// The model of `definition`, stepped with `integrator` (continuous time only; a discrete
/// definition takes its expressions as the step). From the cache when the same definition
/// was compiled before. Thread safe.
/// @throws std::invalid_argument naming the field, the expression and the 1-based
///         character position of the problem, and what to change.
std::shared_ptr<const Model> MakeExpressionModel(const ModelDefinition& definition,
                                                 Integrator integrator);

/// The first non-finite number of the step or its derivatives at (x, u) with the period
/// dt, as "model_definition.dynamics[i] ('...') is not finite at ..."; "" when all are finite.
std::string NonFiniteAt(const Model& model, const ModelDefinition& definition, double dt,
                        const double* x, const double* u);

/// How many definitions were compiled (not found in the cache) since the start: for tests.
long ExpressionModelCompilations();

}  // namespace tlqr
