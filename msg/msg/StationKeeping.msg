# IMC StationKeeping maneuver (id 461): surface and stay within a radius of a point.
# Part of Maneuver (no header of its own).

float64 lat  # rad, WGS-84 latitude of the station
float64 lon  # rad, WGS-84 longitude of the station
float32 z    # m, interpreted by z_units

uint8 Z_UNITS_NONE=0
uint8 Z_UNITS_DEPTH=1
uint8 Z_UNITS_ALTITUDE=2
uint8 Z_UNITS_HEIGHT=3
uint8 z_units

float32 radius    # m
uint16 duration   # s (0 = forever)

float32 speed  # interpreted by speed_units
uint8 SPEED_UNITS_METERS_PS=0
uint8 SPEED_UNITS_RPM=1
uint8 SPEED_UNITS_PERCENTAGE=2
uint8 speed_units

string custom  # IMC TupleList "key=value;key=value"
