# lauv_sim team file with every option (values shown are the defaults unless noted).
# Unknown keys are errors.  Run:  lauv_sim --team config/sim-full.yaml
vehicles:
  - name: lauv-simulator-1     # Announce sys_name (required)
    imc_id: 0x00D1             # IMC address, hex or decimal (required)
    lat_deg: 41.1850           # start position, degrees (required)
    lon_deg: -8.7062
    heading_deg: 0.0           # start heading, degrees clockwise from north
    bind: 127.0.0.1            # address of every socket; keep loopback for tests
    tcp_port: 6006             # TCP server (DUNE BackSeat); 0 = any free port
    udp_port: 6002             # UDP transport; 0 = any free port; null = no UDP
    discovery_port: null       # null = first free of discovery_ports; 0 = any free port
    discovery_ports: [30100, 30101, 30102, 30103, 30104]  # tried in order; none free: no discovery listener (a warning; TCP, UDP, Announces still work)
    announce_ports: [30100, 30101, 30102, 30103, 30104]   # our Announce goes to 127.0.0.1:these
    udp_contact_refresh_s: 5.0 # how often UDP peers are activated (DUNE: 5 s)
    boot_time_s: 2.0           # seconds in BOOT before SERVICE
    current:                   # water current, m/s (ground velocity of the water)
      north_mps: 0.0
      east_mps: 0.0
    profile:                   # which model: ideal (default) | dune | realistic
      kind: realistic          # realistic = DUNE's simulated LAUV (dune) made imperfect, seeded:
      seed: 7                  #   this vehicle's draws (speed bias, slower start, fluctuation)
      current_seed: 1          #   the water's draws: give a team the same one (default 0)
      speed_bias_sd: 0.04      #   speed bias, standard deviation (fraction of the speed)
      speed_fluctuation: 0.03  #   slow fluctuation of the held speed (fraction)
      correlation_s: 30.0      #   correlation time of the fluctuation and the current, s
      slow_start: 0.6          #   acceleration = DUNE's x a factor drawn in [slow_start, 1]
      heavy: false             #   true: turns on a 12 m circle at 0.2 rad/s at most, -25 % speed
      current_mps: 0.08        #   mean current (direction drawn), m/s, added to `current`
      current_variation_mps: 0.03  # slow variation of the current per component, m/s
    model:                     # vehicle model overrides on top of the profile (omit a key for its value)
      min_speed_mps: 0.5       # commanded speeds are clamped to [min, max]
      max_speed_mps: 2.0
      speed_time_constant_s: 2.0   # first-order speed response
      coast_time_constant_s: 8.0   # speed decay with the propeller off
      max_yaw_rate_rad_s: 0.35
      min_turn_radius_m: 12.0      # yaw rate also limited to u / radius
      acceptance_radius_m: 4.0     # a Goto is done within this distance...
      arrival_time_s: 5.0          # ...or this many seconds before arrival at the current speed (DUNE)
      lookahead_m: 15.0            # line-of-sight guidance look-ahead
    faults:                    # timed faults, seconds after start (none by default)
      - at_s: 120
        fault: { kind: current, north_mps: 0.1, east_mps: -0.05 }
      - at_s: 300
        fault: { kind: stop, duration_s: 30 }            # propulsion lost, drifts
      - at_s: 400
        fault: { kind: speed_degradation, factor: 0.5, duration_s: 60 }
      - at_s: 500
        fault: { kind: link_drop, duration_s: 20 }       # links silent both ways
      - at_s: 600
        fault: { kind: error, entity: GPS, description: no fix, duration_s: 10 }
      - at_s: 700
        fault: { kind: clear }                           # ends every active fault
log_dir: null                  # write <log_dir>/<name>/Data.lsf (also --log DIR)
