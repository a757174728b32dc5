# Progress of the running scenario, from the trajectory node (`scenario_status`,
# reliable, transient-local depth 1: a late joiner sees the latest value).
# `complete` becomes true once the scenario's duration has been reached; runners stop then.

std_msgs/Header header        # stamp: sim time of the latest state the trajectory node answered
uint64 step                   # that state's step index
string scenario               # scenario name
float64 duration              # s, scenario duration
bool complete                 # true once sim time >= duration
