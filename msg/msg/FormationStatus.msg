# Formation coordinator status (/formation/status, at loop rate).
# header.stamp = coordinator time.
std_msgs/Header header

uint8 PHASE_IDLE=0       # no mission
uint8 PHASE_LOADED=1     # mission loaded, plans sent
uint8 PHASE_PREPARING=2  # getting in formation
uint8 PHASE_PREPARED=3   # team at the start, ready to start
uint8 PHASE_RUNNING=4    # mission running, control loop active
uint8 PHASE_DONE=5       # every active member finished
uint8 PHASE_ABORTED=6    # aborted by the operator or a fault
uint8 phase

string mission_id
FormationMember[] members
float32 team_progress  # %, lowest progress of the members (negative = unknown)
float64 team_eta       # s, highest ETA of the members (negative = unknown)
