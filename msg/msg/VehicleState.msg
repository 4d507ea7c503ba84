# IMC VehicleState (id 500): the vehicle supervisor's operation mode.
# header.stamp = IMC header timestamp.
std_msgs/Header header

uint8 OP_MODE_SERVICE=0      # idle, ready for a plan
uint8 OP_MODE_CALIBRATION=1  # calibrating before a plan
uint8 OP_MODE_ERROR=2        # entities in error, or right after an Abort
uint8 OP_MODE_MANEUVER=3     # executing a maneuver
uint8 OP_MODE_EXTERNAL=4     # external control
uint8 OP_MODE_BOOT=5         # booting
uint8 op_mode

uint8 error_count   # number of entities in error
string error_ents   # comma-separated labels of the entities in error

uint16 MANEUVER_TYPE_NONE=65535
uint16 maneuver_type    # IMC message id of the running maneuver (65535 = none)
float64 maneuver_stime  # s, Unix epoch when the maneuver started (-1 = none)
uint16 MANEUVER_ETA_UNKNOWN=65535
uint16 maneuver_eta     # s, time to maneuver completion (65535 = unknown)

# Bitfield of the enabled control loops (IMC CLoopsMask).
uint32 CL_NONE=0
uint32 CL_PATH=1
uint32 CL_TELEOPERATION=2
uint32 CL_ALTITUDE=4
uint32 CL_DEPTH=8
uint32 CL_ROLL=16
uint32 CL_PITCH=32
uint32 CL_YAW=64
uint32 CL_SPEED=128
uint32 CL_YAW_RATE=256
uint32 CL_VERTICAL_RATE=512
uint32 CL_TORQUE=1024
uint32 CL_FORCE=2048
uint32 CL_VELOCITY=4096
uint32 CL_THROTTLE=8192
uint32 CL_EXTERNAL=1073741824
uint32 CL_NO_OVERRIDE=2147483648
uint32 CL_ALL=4294967295
uint32 control_loops

uint8 VFLG_MANEUVER_DONE=1
uint8 flags  # bitfield (VFLG_*)

string last_error        # text of the last error
float64 last_error_time  # s, Unix epoch of the last error
