# Field-like mission 2 (issue 12): two LAUVs on a straight 150 m leg north, the
# slave 20 m east (epsilon 30 % = 6 m), 1 m/s commanded. Early on (10 s after
# START) the master stops for 15 s: a propulsion fault of the simulated master,
# scripted by the report (the coordinator only talks to bridges, so faults are
# not part of a mission file). Team: both realistic.
# Every key is explained in config/missions/example.yaml.
name: field_straight_master_stops

team:
  - { name: lauv_1, role: master }
  - { name: lauv_2, role: slave, east: 20.0, north: 0.0 }

waypoints:
  - { lat: 41.18518, lon: -8.7062 }
  - { lat: 41.18653, lon: -8.7062 }

speed: 1.0
depth: 0.0
speed_limits: { min: 0.5, max: 2.0 }

constraints:
  epsilon: { percent: 30 }
  d_min: 5.0
  master_wait_max: 30.0
  master_waits_per_slave: 3   # the default (thesis: 1), see example.yaml
  resume_fraction: 0.5
  infeasible_violations: 5
  infeasible_duration: 60.0
  link_timeout: 10.0

method:
  kind: stop_and_wait
  progress_source: continuous
  wait_behaviour: station_keeping
  tc1_check: position_error
  lead_in: 20.0
