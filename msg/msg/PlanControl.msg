# IMC PlanControl (id 559): plan requests (to the vehicle) and replies (from it).
#
# On /<vehicle>/imc/plan_control_request (requests): type must be TYPE_REQUEST; the
# bridge validates it, sends it to the vehicle under an IMC request id of its own
# (the bridge owns its vehicle's IMC request-id space) and retries it until the
# vehicle acknowledges. request_id is yours: use a fresh one per request; it is
# echoed in the replies to you.
# On /<vehicle>/imc/plan_control_reply: every reply of the vehicle, and a
# TYPE_FAILURE published by the bridge itself (info says why) when a request was
# rejected or never acknowledged. A reply to your request carries your request_id,
# your client name and your request publisher's DDS GUID in client_guid: a reply
# is yours only if client_guid (or, if you cannot read your GUID, a unique client
# name of yours) matches as well as request_id. Replies to other clients carry
# theirs; replies to requests that did not come through this bridge have an empty
# client_guid. See docs/ros-interface.md, "Request identity".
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

uint16 request_id  # requests: yours; replies: the id of the request they answer (yours)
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

# Identity of the request's sender (see above). Requests: client = a name of your
# choosing (<= 64 characters, may be empty), client_guid ignored (the bridge reads
# the writer GUID from DDS). Replies: both set by the bridge.
string client
string client_guid  # 32 lowercase hex digits (16-byte DDS GUID), empty = not a ROS client's
