#pragma once
/// @file validate.hpp
/// Validate(): every rule a request must satisfy (docs/request.md), in one place.
/// Each failure names the field and says what to change.

#include <string>
#include <vector>

#include "tlqr/types/plan.hpp"
#include "tlqr/types/request.hpp"
#include "tlqr/types/status.hpp"

namespace tlqr {

/// What Validate() needs to know about the requested model (the core's ModelInfo carries
/// these; the types layer does not depend on the models).
struct ModelShape {
  int nx = 0;
  int nu = 0;
  bool planar_position = true;  ///< obstacles allowed (px, py are states 0 and 1)
  /// The model's default control bounds (used when the request gives none).
  Numbers u_min, u_max;
  /// The model's default state bounds (nx each; empty: none).
  Numbers x_min, x_max;
  /// Indices of the states that are angles (the model's angle_states).
  std::vector<int> angle_states;
};

/// kOk, or kInvalidRequest with a message of the form "<field>: <what is wrong>; <fix>".
/// The model name itself is checked by the caller (it knows the registry). Every number
/// must lie in its range of limits.hpp; CheckNames() comes first.
StatusMessage Validate(const Request& request, const ModelShape& model);

/// The length limits of the request's strings (model, model_params names and their number,
/// solver, initial_guess, replan_metric, angle_error; limits.hpp): kOk or kInvalidRequest, e.g.
/// "model: is 100000 characters long; give at most 64". Needs no model.
StatusMessage CheckNames(const Request& request);

/// The first field of `plan` that holds a NaN or an infinity ("cost", "states", "gains",
/// ...), or "" when every number is finite. A reply never carries one (planner.hpp).
std::string NonFiniteField(const Plan& plan);

}  // namespace tlqr
