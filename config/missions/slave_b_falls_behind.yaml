# Reference scenario of docs/formation-method.md: "Slave B falls behind".
# Expected: B stopped 14 s in; CS1 + CS5: master and A wait 30 s, then go on; B is left behind.
name: slave_b_falls_behind
team:
  - { name: lauv_1, role: master }
  - { name: lauv_2, role: slave, east: 20.0, north: -20.0 }
  - { name: lauv_3, role: slave, east: -20.0, north: -20.0 }
waypoints:
  - { lat: 41.185, lon: -8.7062 }
  - { lat: 41.186349, lon: -8.7062 }
  - { lat: 41.187698, lon: -8.7062 }
speed: 1.0
depth: 0.0
constraints:
  master_waits_per_slave: 1   # the thesis's reference scenario: the master waits once per slave
  epsilon: { percent: 20 }
  d_min: 5.0
