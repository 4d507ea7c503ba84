# Reference scenario of docs/formation-method.md: "Master catches up".
# Expected: nothing induced; CS3 then CS4 fire from path deviations early on; formation then holds.
name: master_catches_up
team:
  - { name: lauv_1, role: master }
  - { name: lauv_2, role: slave, east: 20.0, north: 20.0 }
waypoints:
  - { lat: 41.185, lon: -8.7062 }
  - { lat: 41.186349, lon: -8.7062 }
  - { lat: 41.187698, lon: -8.7062 }
speed: 1.0
depth: 0.0
constraints:
  master_waits_per_slave: 1   # the thesis's reference scenario: the master waits once per slave
  epsilon: { percent: 15 }
  d_min: 5.0
