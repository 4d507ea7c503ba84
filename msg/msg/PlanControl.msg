# IMC PlanControl (id 559): plan requests (to the vehicle) and replies (from it).
#
# On /<vehicle>/imc/plan_control (requests): type must be TYPE_REQUEST; the bridge
# validates it, assigns nothing (request_id is yours: use a fresh one per request)
# and retries it until the vehicle acknowledges.
# On /<vehicle>/imc/plan_control_reply: every reply of the vehicle, and a
# TYPE_FAILURE published by the bridge itself (info says why) when a request was
# rejected by validation or never acknowledged.
# header.stamp = IMC timestamp (replies) / send time (requests).
std_msgs/Header header

uint8 TYPE_REQUEST=0
uint8 TYPE_SUCCESS=1
uint8 TYPE_FAILURE=2
uint8 TYPE_IN_PROGRESS=3
uint8 type

uint8 OP_START=0
uint8 OP_STOP=1
uint8 OP_LOAD=2
uint8 OP_GET=3
uint8 op

uint16 request_id  # echoed by the vehicle in its replies
string plan_id

uint16 FLG_CALIBRATE=1
uint16 FLG_IGNORE_ERRORS=2
uint16 flags  # bitfield (FLG_*)

# The IMC `arg` inline message: at most one of these two holds an element.
# Neither = no argument (START/LOAD a plan stored on the vehicle by plan_id).
PlanSpecification[<=1] plan_specification  # arg is a PlanSpecification
Maneuver[<=1] maneuver                     # arg is a single maneuver
# Abbreviation of the IMC message in arg as received (e.g. "PlanStatistics" in
# replies), empty when there is none. Ignored in requests.
string arg_name

string info  # human-readable text (replies)
