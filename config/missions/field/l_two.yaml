# Field-like mission 1 (issue 12): two LAUVs on an L, the slave 20 m east and 20 m
# south of the master (28.3 m: epsilon 30 % = 8.5 m), 90 m north then 60 m east
# after the 20 m lead-in, 1 m/s commanded. Flown on DUNE's simulators this mission
# kept the slave at the band for 54 s of 128 s.
# The report (`cargo run --example formation_report`) flies it with a mixed
# realistic team: lauv_1 realistic, lauv_2 realistic and heavy (12 m turns).
# Every key is explained in config/missions/example.yaml.
name: field_l_two

team:
  - { name: lauv_1, role: master }
  - { name: lauv_2, role: slave, east: 20.0, north: -20.0 }

waypoints:
  - { lat: 41.18518, lon: -8.7062 }
  - { lat: 41.18599, lon: -8.7062 }
  - { lat: 41.18599, lon: -8.70548 }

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
