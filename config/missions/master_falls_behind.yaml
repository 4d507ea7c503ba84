# Reference scenario of docs/formation-method.md: "Master falls behind".
# Expected: master stopped at 2 s, restarted at 20 s; CS2: the slave waits until the bound holds again.
name: master_falls_behind
team:
  - { name: lauv_1, role: master }
  - { name: lauv_2, role: slave, east: 50.0, north: 0.0 }
waypoints:
  - { lat: 41.185, lon: -8.7062 }
  - { lat: 41.185, lon: -8.7044075 }
  - { lat: 41.185, lon: -8.7026151 }
speed: 1.0
depth: 0.0
constraints:
  master_waits_per_slave: 1   # the thesis's reference scenario: the master waits once per slave
  epsilon: { percent: 15 }
  d_min: 5.0
