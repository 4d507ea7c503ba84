# IMC PlanControlState (id 560): the plan engine's state.
# header.stamp = IMC header timestamp.
std_msgs/Header header

uint8 STATE_BLOCKED=0       # cannot execute plans (boot, error, calibration, external)
uint8 STATE_READY=1         # ready for a plan
uint8 STATE_INITIALIZING=2  # loading / calibrating a plan
uint8 STATE_EXECUTING=3     # executing a plan
uint8 state

string plan_id         # loaded or running plan
int32 plan_eta         # s, time to plan completion (-1 = unknown)
float32 plan_progress  # %, 0..100 (negative = unknown)
string man_id          # id of the current PlanManeuver
uint16 MAN_TYPE_NONE=65535
uint16 man_type        # IMC message id of the current maneuver (65535 = none)
int32 man_eta          # s, time to maneuver completion (DUNE: 65535 = unknown)

uint8 LPO_NONE=0
uint8 LPO_SUCCESS=1
uint8 LPO_FAILURE=2
uint8 last_outcome  # outcome of the last plan (LPO_*)
