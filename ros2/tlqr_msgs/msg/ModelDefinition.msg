# A model written out in the request instead of named (docs/models.md, "Models defined in
# the request"): the fields of a JSON request's model_definition (docs/request.md). In a
# PlanRequest, a definition whose fields are all empty or zero is none; a definition with
# any field set is the request's model (then PlanRequest.model and model_param_names are
# left empty).

string[] states                 # nx names, in the order of start, goal and the plan's rows
string[] controls               # nu names
string[] parameter_names        # usable in the dynamics; as many names as values
float64[] parameter_values
string[] dynamics               # nx expressions, one per state (docs/models.md, Expressions)
string time                     # discrete (dynamics give the next state) or continuous (its rate)
builtin_interfaces/Duration dt  # the default period; zero: none (then PlanRequest.dt is required)
float64[] u_min                 # nu numbers each
float64[] u_max
float64[] x_min                 # nx numbers each; empty: unbounded
float64[] x_max
string[] angles                 # the states that are angles in radians
