# IMC PlanManeuver (id 552): a named maneuver of a plan. Part of PlanSpecification
# (no header of its own). Start/end actions are not carried.

string maneuver_id  # unique within the plan
Maneuver data
