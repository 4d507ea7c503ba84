# One team member in FormationStatus (no header of its own).

string name  # ROS vehicle name (bridge namespace)

uint8 ROLE_MASTER=0
uint8 ROLE_SLAVE=1
uint8 role

uint8 BEHAVIOUR_IDLE=0
uint8 BEHAVIOUR_PATH_FOLLOWING=1
uint8 BEHAVIOUR_FORMATION_PRESERVATION=2  # waiting for the formation
uint8 BEHAVIOUR_COLLISION_AVOIDANCE=3
uint8 BEHAVIOUR_DONE=4
uint8 behaviour

float32 progress            # %, 0..100 (negative = unknown)
float64 distance_to_master  # m (0 for the master)
float64 desired_distance    # m, desired distance to the master
float64 error               # m, TC1 error (deviation from the desired place)
float64 epsilon             # m, allowed TC1 deviation
bool link_ok                # the member's bridge link is up
