# A plan (docs/plan.md): the nominal trajectory, the time-varying LQR gains and, when the
# request gave noise_eps, the predicted covariance. Matrices are flattened step-major:
# states[t * nx + i] is state i at step t (t = 0..horizon), controls[t * nu + j],
# gains[(t * nu + j) * nx + i] is L_t(j, i) (u_t = u_nominal_t - L_t (x_t - x_nominal_t)),
# covariance[(t * nx + i) * nx + k] is Sigma_t(i, k) (t = 0..horizon; empty when unknown).

std_msgs/Header header          # stamp: when the server published it; frame_id: [ros2] frame_id

string client_id
string request_id
string status                   # ok, infeasible, max_iterations, timeout, invalid_request, busy, internal_error
string message                  # why, and what to change, when status is not ok

string plan_id
int32 revision                  # 0 for the answer, +1 per replan
int32 start_step                # the step of revision 0 this revision starts from

string model
uint32 nx
uint32 nu
uint32 horizon
builtin_interfaces/Duration dt
float64 cost

float64[] states
float64[] controls
float64[] gains
float64[] covariance
float64 noise_sigma
float64 predicted_cost

string solver
int32 iterations
float64 solve_time_ms
string replan_reason
float64 trigger_error
string server_id
float64 search_ms                # wall time of the search, ms
string stop_reason              # why the search stopped: converged, starts, budget, deadline
