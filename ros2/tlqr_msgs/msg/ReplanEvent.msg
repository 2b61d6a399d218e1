# What the replanning monitor decided about a tracking report above the threshold.
std_msgs/Header header
string client_id
string plan_id
string kind                     # triggered, published, failed, skipped
int32 from_revision
int32 to_revision
int32 step
float64 trigger_error
float64 threshold
string reason
string status
string message
