# Reference scenario "Master catches up" (docs/formation-method.md), shortened:
# two straight 35 m legs heading north, 10 m lead-in, nothing induced.
# Expected: at most CS3/CS4 from path deviations early on; the formation then
# holds and the mission completes.
name: master_catches_up
team:
  - { name: lauv_1, role: master }
  - { name: lauv_2, role: slave, east: 20.0, north: 20.0 }
waypoints:
  - { lat: 41.185, lon: -8.7062 }
  - { lat: 41.18531476, lon: -8.7062 }
  - { lat: 41.18562953, lon: -8.7062 }
speed: 1.0
depth: 0.0
constraints:
  master_waits_per_slave: 1   # the thesis's reference scenario: the master waits once per slave
  epsilon: { percent: 15 }  # 4.24 m
  d_min: 5.0
method:
  lead_in: 10.0
