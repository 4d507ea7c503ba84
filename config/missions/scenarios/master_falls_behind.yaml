# Reference scenario "Master falls behind" (docs/formation-method.md), shortened:
# two straight 35 m legs heading east, 10 m lead-in. Faults: see
# slave_b_falls_behind.yaml. Expected: master stopped at 2 s, restarted at 20 s;
# TC1 violated at ~9 s, CS2: the slave waits until the bound holds again.
name: master_falls_behind
team:
  - { name: lauv_1, role: master }
  - { name: lauv_2, role: slave, east: 50.0, north: 0.0 }
waypoints:
  - { lat: 41.185, lon: -8.7062 }
  - { lat: 41.185, lon: -8.70578176 }
  - { lat: 41.185, lon: -8.70536352 }
speed: 1.0
depth: 0.0
constraints:
  master_waits_per_slave: 1   # the thesis's reference scenario: the master waits once per slave
  epsilon: { percent: 15 }  # 7.5 m
  d_min: 5.0
method:
  lead_in: 10.0
faults:
  - { at_s: 2.0, vehicle: lauv_1, fault: { kind: stop, duration_s: 18.0 } }
