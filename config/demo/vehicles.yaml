# imc_bridge team file of the demo (launch_scripts/demo.sh): one bridge node per
# simulated vehicle of config/demo/team.yaml, all in one process, DDS on loopback.
# Every option is documented in config/vehicles.yaml.
dds:
  domain_id: null        # $ROS_DOMAIN_ID (demo.sh picks a random one unless set)
  localhost_only: true

bridge:
  system_name: imc-bridge
  request_timeout_s: 15.0
  publish_raw: false
  # One shared odom origin so the whole team is in one frame: the demo
  # mission's first waypoint A (config/missions/demo.yaml), which is also the
  # origin of the coordinator's planned paths (frame `formation`), so `imc_bag
  # plot` draws the tracks over the planned paths without an offset.
  odom_origin:
    lat_deg: 41.18518
    lon_deg: -8.7062
    height_m: 0.0
  # The demo's operating area: 400 m around the track (config/missions/demo.yaml
  # spans about 70 m x 100 m); a plan's first maneuver within 1 km of the vehicle.
  fence:
    area:
      circle: { lat_deg: 41.1855, lon_deg: -8.7060, radius_m: 400.0 }
    max_first_waypoint_distance_m: 1000.0

vehicles:
  - name: lauv_1
    link: tcp://127.0.0.1:16006
    bridge_imc_id: 0x4001
    vehicle_imc_id: 0x00D1
  - name: lauv_2
    link: tcp://127.0.0.1:16007
    bridge_imc_id: 0x4002
    vehicle_imc_id: 0x00D2
  - name: lauv_3
    link: tcp://127.0.0.1:16008
    bridge_imc_id: 0x4003
    vehicle_imc_id: 0x00D3
