# imc_bridge defaults for a single vehicle given on the command line:
#   imc_bridge --name lauv_1 --link tcp://127.0.0.1:6006 --imc-id 0x4001 --config config/bridge.yaml
# Same keys as the `dds` and `bridge` sections of config/vehicles.yaml (see the
# comments there); unknown keys are errors.
dds:
  localhost_only: false
bridge:
  request_timeout_s: 15.0
  publish_raw: false
  limits:
    max_speed_mps: 3.0
    max_depth_m: 100.0
    z_units: [none, depth, altitude]
  # No operating area by default; see config/vehicles.yaml for every key.
  fence:
    area: null
    max_first_waypoint_distance_m: null
  watchdog:
    enabled: true
    timeout_s: 5.0
    action: station_keeping
