# imc_bridge team file: every option, commented. Start it with
#   imc_bridge --vehicles config/vehicles.yaml
# All bridge nodes of the file run in one process and share one DDS participant.
# Unknown keys are errors. Durations in seconds, distances in metres.

dds:
  # ROS domain id. Default: $ROS_DOMAIN_ID, else 0. The --domain-id flag wins.
  domain_id: null
  # Keep DDS on loopback (127.0.0.1 only). Also switched on by
  # ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (or ROS_LOCALHOST_ONLY=1).
  localhost_only: true

bridge:
  # IMC system name prefix; each link announces itself as "<prefix>-<vehicle>".
  system_name: imc-bridge
  # How long the plan_control / stop_plan services wait for the vehicle's final
  # reply when the request does not say (request field `timeout` = 0).
  request_timeout_s: 15.0
  # Publish every IMC frame on /<vehicle>/imc/raw (imc_ros_msgs/ImcRaw).
  publish_raw: false
  # Origin (ENU) of the team-wide TF frame `map` and of every vehicle's odom
  # frame. null = the first EstimatedState reference point any vehicle of this
  # process sends (one origin per process, so map -> <v>/odom is the identity).
  # Several bridge processes of one team: give each the same origin here (and
  # the coordinator learns it from /map_origin).
  odom_origin: null
  #   lat_deg: 41.185
  #   lon_deg: -8.706
  #   height_m: 0.0
  # TF (REP 105): map -> <v>/odom on /tf_static (Reliable + TransientLocal),
  # <v>/odom -> <v>/base_link on /tf with every odom message, and the origin as
  # a latched sensor_msgs/NavSatFix on /<frame_prefix>map_origin.
  tf:
    enabled: true
    # Prepended to every frame id (map, <v>/odom, <v>/base_link, <v>/ned):
    # empty, or letters/digits/'_'/'/' ending in '/', e.g. "team_a/".
    frame_prefix: ""
  # Requests outside these limits are rejected before they reach a vehicle.
  limits:
    max_speed_mps: 3.0        # SPEED_UNITS_METERS_PS
    max_speed_rpm: 2000.0     # SPEED_UNITS_RPM
    max_speed_percent: 100.0  # SPEED_UNITS_PERCENTAGE
    max_depth_m: 100.0        # Z_UNITS_DEPTH (DUNE's LAUV absolute maximum: 100 m)
    max_altitude_m: 100.0     # Z_UNITS_ALTITUDE
    max_radius_m: 10000.0     # Loiter / StationKeeping radius (and Loiter length)
    max_maneuvers: 500        # maneuvers in one PlanSpecification
    max_text_len: 1024        # bytes in any id or text field
    # z references a maneuver may use: none | depth | altitude | height.
    # height (above the ellipsoid) is off by default: no depth limit applies to it.
    z_units: [none, depth, altitude]
  # Geofence and envelope (docs/security.md). A vehicle's own `fence:` replaces
  # this section whole. Checked on every plan request (topic and service) after
  # the limits above; a violation is rejected with the offending maneuver or
  # leg named and nothing is sent.
  fence:
    # Operating area: exactly one of `circle` or `polygon`, or null for none.
    # Every maneuver (a Loiter/StationKeeping with its whole circle) and every
    # leg between two maneuvers of a plan must stay inside. At most 100 km across
    # from its centre / first vertex.
    area:
      circle: { lat_deg: 41.1850, lon_deg: -8.7060, radius_m: 2000.0 }
      # polygon:                 # [lat_deg, lon_deg] vertices, 3..1000, simple
      #   - [41.180, -8.712]
      #   - [41.180, -8.700]
      #   - [41.190, -8.700]
    # A plan's first maneuver at most this far from the vehicle's last position
    # (null: no check). Without a position yet, such a plan is rejected.
    max_first_waypoint_distance_m: 1000.0
    # Seen more than breach_margin_m outside the area while executing a plan,
    # the vehicle is parked like the watchdog does (watchdog.action, a
    # GEOFENCE_BREACH event on /formation/events, a warning), once per excursion.
    park_on_breach: true
    breach_margin_m: 10.0
  # Most PlanControl requests in flight to one vehicle, from all clients together
  # (topic, services, watchdog); beyond it a request gets a FAILURE reply at once.
  max_in_flight: 16
  # JSON Lines audit journal: one line per command received (who, what, when, what
  # the bridge did; format in docs/ros-interface.md, "Audit trail"), appended. null =
  # published on /<vehicle>/imc/audit only.
  audit_journal: null
  # Coordinator watchdog: once a request arrived on imc/plan_control_request and the
  # coordinator's status says PHASE_RUNNING with this vehicle as a member, a
  # silence of the status longer than timeout_s parks the vehicle (once) and
  # publishes a COORDINATOR_LOST event on /formation/events.
  watchdog:
    enabled: true
    timeout_s: 5.0
    action: station_keeping   # station_keeping (at the current position) | stop
    radius_m: 15.0            # StationKeeping radius
    speed_mps: 1.0            # StationKeeping speed (must be within limits)
    status_topic: /formation/status
  # IMC link timing (every key optional; see config/link_tuning.example.yaml).
  link:
    rx_timeout_s: 3.0            # link "up" while a packet arrived within this
    request_retry_period_s: 1.0  # resend an unanswered PlanControl after this
    request_deadline_s: 10.0     # give a request up after this

vehicles:
  # name: ROS name = node namespace (/lauv_1/imc_bridge); letters, digits, '_'.
  # link: tcp://host:port (DUNE BackSeat 6006, lauv_sim) or udp://host:port (6002).
  # bridge_imc_id: the bridge's own IMC address on this link (CCU range
  #   0x4000-0x5FFF, one per vehicle; avoid 0x4000, Neptus' default).
  # vehicle_imc_id: optional; learnt from the vehicle's packets when absent.
  # limits / publish_raw / fence: optional per-vehicle overrides of the bridge
  #   section (each replaces that section whole).
  - name: lauv_1
    link: tcp://127.0.0.1:6006
    bridge_imc_id: 0x4001
    vehicle_imc_id: 0x00D1
  # The same three vehicles as the simulated team config/team.yaml (lauv-1..3,
  # TCP ports 6006-6008, IMC ids 0x00D1-0x00D3): launch_scripts/sim_team.sh.
  - name: lauv_2
    link: tcp://127.0.0.1:6007
    bridge_imc_id: 0x4002
    vehicle_imc_id: 0x00D2
    limits:
      max_speed_mps: 2.0
      max_speed_rpm: 1500.0
      max_speed_percent: 80.0
      max_depth_m: 50.0
      max_altitude_m: 50.0
      max_radius_m: 1000.0
      max_maneuvers: 100
      max_text_len: 512
      z_units: [depth]
    publish_raw: true
    # lauv_2 works a smaller box (a polygon) and has no first-waypoint check.
    fence:
      area:
        polygon:
          - [41.1830, -8.7090]
          - [41.1830, -8.7030]
          - [41.1880, -8.7030]
          - [41.1880, -8.7090]
      max_first_waypoint_distance_m: null
  - name: lauv_3
    link: tcp://127.0.0.1:6008
    bridge_imc_id: 0x4003
    vehicle_imc_id: 0x00D3
