# Reference scenario "Slave B falls behind" (docs/formation-method.md), shortened
# for unattended runs: two straight 35 m legs heading north, a 10 m lead-in and a
# 15 s maximum master wait (thesis: 30 s) so the whole run takes about 2 minutes.
#
# A scenario file is a mission file (every key of config/missions/example.yaml)
# plus an optional `faults:` section for a SIMULATED team. The coordinator never
# injects faults itself; the simulated-team harness (formation_coordinator
# --simulate, and the end-to-end tests) applies each one through lauv_sim's fault
# interface at `at_s` seconds after the mission START.
#
# Expected: B (lauv_3) stopped 14 s in; TC1 violated ~10 s later; CS1 + CS5: the
# master and A wait 15 s, then go on; B is left behind (lagging), resumes when its
# propulsion comes back and finishes last.
name: slave_b_falls_behind
team:
  - { name: lauv_1, role: master }
  - { name: lauv_2, role: slave, east: 20.0, north: -20.0 }  # A
  - { name: lauv_3, role: slave, east: -20.0, north: -20.0 } # B
waypoints:
  - { lat: 41.185, lon: -8.7062 }
  - { lat: 41.18531476, lon: -8.7062 }
  - { lat: 41.18562953, lon: -8.7062 }
speed: 1.0
depth: 0.0
constraints:
  master_waits_per_slave: 1   # the thesis's reference scenario: the master waits once per slave
  epsilon: { percent: 20 }  # 5.66 m
  d_min: 5.0
  master_wait_max: 15.0
method:
  lead_in: 10.0
faults:
  # at_s: seconds after START; vehicle: team member; fault: as lauv_sim's team
  # file (kinds: stop, speed_degradation, link_drop, error, current, clear;
  # duration_s omitted = until cleared).
  - at_s: 14.0
    vehicle: lauv_3
    fault: { kind: stop, duration_s: 30.0 }
