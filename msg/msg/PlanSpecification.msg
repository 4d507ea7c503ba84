# IMC PlanSpecification (id 551): a plan as a graph of maneuvers. Part of
# PlanControl (no header of its own). Plan variables, namespaces and start/end
# actions are not carried (always empty on the IMC side).

string plan_id
string description
string start_man_id            # maneuver_id of the first maneuver
PlanManeuver[] maneuvers
PlanTransition[] transitions
