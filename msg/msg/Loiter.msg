# IMC Loiter maneuver (id 453): circle (or other pattern) around a point.
# Part of Maneuver (no header of its own).

uint16 timeout  # s, maneuver timeout
float64 lat     # rad, WGS-84 latitude of the centre
float64 lon     # rad, WGS-84 longitude of the centre
float32 z       # m, interpreted by z_units

uint8 Z_UNITS_NONE=0
uint8 Z_UNITS_DEPTH=1
uint8 Z_UNITS_ALTITUDE=2
uint8 Z_UNITS_HEIGHT=3
uint8 z_units

uint16 duration  # s, loiter duration (0 = forever)

float32 speed  # interpreted by speed_units
uint8 SPEED_UNITS_METERS_PS=0
uint8 SPEED_UNITS_RPM=1
uint8 SPEED_UNITS_PERCENTAGE=2
uint8 speed_units

uint8 TYPE_DEFAULT=0
uint8 TYPE_CIRCULAR=1
uint8 TYPE_RACETRACK=2
uint8 TYPE_EIGHT=3
uint8 TYPE_HOVER=4
uint8 type

float32 radius   # m, 1..100000
float32 length   # m, racetrack / eight length, 1..100000
float64 bearing  # rad, racetrack / eight bearing, 0..2pi

uint8 DIRECTION_VDEP=0      # vehicle dependent
uint8 DIRECTION_CLOCKW=1    # clockwise
uint8 DIRECTION_CCLOCKW=2   # counter-clockwise
uint8 DIRECTION_IWINDCURR=3 # into the wind / current
uint8 direction

string custom  # IMC TupleList "key=value;key=value"
