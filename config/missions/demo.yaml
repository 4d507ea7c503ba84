# The demo's formation mission (launch_scripts/demo.sh): three LAUVs in line
# abreast, 30 m apart, on a short L-shaped track (70 m north, then 40 m east,
# plus the 20 m lead-in) so the whole run takes about two minutes.
# Every key is explained in config/missions/example.yaml.
#
# The induced fault is not in this file: it is a timed fault of the simulated
# team (config/demo/team.yaml, lauv-2 stops for 15 s), because the coordinator
# only talks to bridges. Its effect shows here as a TC1 violation of lauv_2 and
# the master waiting (CS1) until the slave is back in place.
name: demo

team:
  - { name: lauv_1, role: master }
  - { name: lauv_2, role: slave, east: 30.0, north: 0.0 }
  - { name: lauv_3, role: slave, east: -30.0, north: 0.0 }

# A is 20 m north of lauv-1's start, so the lead-in point X is where the team
# already is and getting in formation is quick.
waypoints:
  - { lat: 41.18518, lon: -8.7062 }
  - { lat: 41.18581, lon: -8.7062 }
  - { lat: 41.18581, lon: -8.70572 }

speed: 1.5
depth: 0.0
speed_limits: { min: 0.5, max: 2.0 }

constraints:
  epsilon: { percent: 20 }   # 6 m for 30 m
  d_min: 5.0
  master_wait_max: 30.0
  master_waits_per_slave: 1
  resume_fraction: 0.5
  infeasible_violations: 5
  infeasible_duration: 60.0
  link_timeout: 10.0

method:
  kind: stop_and_wait
  progress_source: geometric
  wait_behaviour: station_keeping
  tc1_check: position_error
  lead_in: 20.0
