# IMC PlanTransition (id 553): edge of the plan graph. Part of PlanSpecification
# (no header of its own). Actions are not carried.

string source_man  # maneuver_id the transition leaves
string dest_man    # maneuver_id it enters ("_done_" ends the plan, "_error_" fails it)
string conditions  # e.g. "ManeuverIsDone" (DUNE ignores the text)
