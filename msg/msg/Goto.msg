# IMC Goto maneuver (id 450): go to a point. Part of Maneuver (no header of its own).

uint16 timeout  # s, maneuver timeout
float64 lat     # rad, WGS-84 latitude of the target
float64 lon     # rad, WGS-84 longitude of the target
float32 z       # m, target z, interpreted by z_units

uint8 Z_UNITS_NONE=0
uint8 Z_UNITS_DEPTH=1
uint8 Z_UNITS_ALTITUDE=2
uint8 Z_UNITS_HEIGHT=3
uint8 z_units

float32 speed  # interpreted by speed_units
uint8 SPEED_UNITS_METERS_PS=0
uint8 SPEED_UNITS_RPM=1
uint8 SPEED_UNITS_PERCENTAGE=2
uint8 speed_units

float64 roll   # rad, desired roll at the target (-1 = don't care)
float64 pitch  # rad, desired pitch at the target (-1 = don't care)
float64 yaw    # rad, desired yaw at the target (-1 = don't care)
string custom  # IMC TupleList "key=value;key=value"
