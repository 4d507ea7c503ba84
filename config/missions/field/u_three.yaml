# Field-like mission 3 (issue 12): three LAUVs on a U with two 90 degree corners
# (70 m north, 60 m east, 70 m south after the 20 m lead-in), slaves 30 m behind
# and 30 m to either side of the master (42.4 m: epsilon 30 % = 12.7 m), 1 m/s
# commanded. Flown on DUNE's simulators one slave spent 87.6 s of 165 s out of
# formation. Team for the report: lauv_1 and lauv_2 realistic, lauv_3 realistic
# and heavy.
# Every key is explained in config/missions/example.yaml.
name: field_u_three

team:
  - { name: lauv_1, role: master }
  - { name: lauv_2, role: slave, east: 30.0, north: -30.0 }
  - { name: lauv_3, role: slave, east: -30.0, north: -30.0 }

waypoints:
  - { lat: 41.18518, lon: -8.7062 }
  - { lat: 41.18581, lon: -8.7062 }
  - { lat: 41.18581, lon: -8.70548 }
  - { lat: 41.18518, lon: -8.70548 }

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
