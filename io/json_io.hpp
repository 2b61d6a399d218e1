#pragma once
/// @file json_io.hpp
/// JSON reading and writing of requests and plans (docs/request.md, docs/plan.md), with
/// nlohmann-json.
/// Unknown fields are an error, not ignored.

#include <nlohmann/json_fwd.hpp>

#include <stdexcept>
#include <string>
#include <string_view>

#include "tlqr/types/plan.hpp"
#include "tlqr/types/request.hpp"

namespace tlqr {

/// A JSON text that is not a well-formed request; what() names the field.
class JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// @throws JsonError for malformed JSON, a wrong type, a missing required or an unknown field.
Request ParseRequest(std::string_view json);
/// The same from JSON already parsed (the Python package builds it from a dict; a key given
/// twice cannot happen there). @throws JsonError as ParseRequest.
Request RequestFromJson(const nlohmann::json& json);
std::string RequestToJson(const Request& request);

/// @throws JsonError for malformed JSON or a plan that does not have the plan's shape.
Plan ParsePlan(std::string_view json);
/// indent < 0: one line.
std::string PlanToJson(const Plan& plan, int indent = 2);

}  // namespace tlqr
