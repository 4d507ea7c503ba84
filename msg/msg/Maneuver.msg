# One IMC maneuver: maneuver_type (the IMC message id) says which of the fields
# below holds it; the other two are ignored. Part of PlanManeuver / PlanControl
# (no header of its own).

uint16 GOTO=450
uint16 LOITER=453
uint16 STATION_KEEPING=461
uint16 maneuver_type

Goto goto_maneuver               # used when maneuver_type == GOTO
Loiter loiter                    # used when maneuver_type == LOITER
StationKeeping station_keeping   # used when maneuver_type == STATION_KEEPING
