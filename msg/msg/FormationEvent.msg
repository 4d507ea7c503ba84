# Formation event (/formation/events): something the operator should know.
# header.stamp = time of the event.
std_msgs/Header header

uint8 CONSTRAINT_VIOLATION=0  # TC1 violated
uint8 STRATEGY_CS1=1          # a slave fell behind: the master waits
uint8 STRATEGY_CS2=2          # the master fell behind: the slave waits
uint8 STRATEGY_CS3=3          # a slave caught up: the slave waits
uint8 STRATEGY_CS4=4          # the master caught up: the master waits
uint8 STRATEGY_CS5=5          # the master waits: other slaves wait too
uint8 STRATEGY_TC2=6          # collision avoidance (TC2)
uint8 RESUME=7                # a waiting vehicle resumed
uint8 PHASE_CHANGE=8          # mission phase changed
uint8 FAULT=9                 # a vehicle or link fault
uint8 INFEASIBLE=10           # the mission is infeasible
uint8 LAGGING=11              # a slave is left behind
uint8 COORDINATOR_LOST=12     # a bridge parked its vehicle: coordinator status stopped
uint8 INFO=13                 # anything else
uint8 GEOFENCE_BREACH=14      # a bridge parked its vehicle: seen outside its operating area
uint8 kind

string[] vehicles  # vehicles concerned (ROS names)
string text        # human-readable description
