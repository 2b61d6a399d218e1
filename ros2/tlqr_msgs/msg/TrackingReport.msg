# One executed step, robot -> server: the server's replanning monitor compares it with the
# plan and replans when the error passes the plan's threshold (docs/ros2.md).
std_msgs/Header header
string client_id                # as in the plan
string plan_id
int32 revision                  # of the plan followed
int32 step                      # in the time base of revision 0
float64[] state                 # the measured state (nx numbers)
float64 error                   # the robot's tracking error at this step
