# A plan request (the fields of the tlqr request, docs/request.md). A field left at its
# default (0, empty) means "the server's or the model's default", as a field left out of a
# JSON request does.

# Who asks, under which id. Empty client_id: the server names the client after the service
# client's identity ("ros2-" + 16 hex digits). Empty request_id: the service request's
# sequence number. A retry with the same (client_id, request_id) gets the same answer.
string client_id
string request_id

string model                    # car, unicycle, double_integrator_2d, ...; empty with model_definition
string[] model_param_names      # e.g. ["wheelbase"]; as many names as values
float64[] model_param_values
float64[] start                 # required: nx numbers
float64[] goal                  # required: nx numbers
uint32 horizon                  # required: K steps
builtin_interfaces/Duration dt  # step length; zero: the model's default

# Box bounds: nu (controls) or nx (states) numbers each; empty: the default.
float64[] u_min
float64[] u_max
float64[] x_min
float64[] x_max

# Weights: n numbers (a diagonal) or n*n numbers (row-major); empty: the default.
float64[] q
float64[] r
float64[] qf
float64[] wx
float64[] wu

Obstacle[] obstacles
float64 obstacle_margin
bool terminal_equality

float64 replan_threshold        # 0: the server's default
string replan_metric            # empty: euclidean; or mahalanobis
float64 deadline_ms             # 0: the server's default
string solver                   # empty: auto; or ipopt, riccati
string initial_guess            # empty: auto; or zero, interpolate, random
uint32 starts                   # 0: 1
float64 noise_eps               # > 0 asks for the predicted covariance (the tube)
uint32 max_iterations           # 0: the solver's default
string angle_error              # empty: circular; or plain
float64 search_ms                # 0: the default search budget (docs/request.md, The search)
string integrator               # empty: euler; or rk4
ModelDefinition model_definition  # a model written out instead of named; all empty: none
