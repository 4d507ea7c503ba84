# imc_bridge team file for three DUNE LAUV simulators on this computer (a DUNE
# you built yourself, `lauv-simulator-1..3`, Simulation profile, each BackSeat TCP
# server on loopback): the team of config/missions/field/*.yaml and demo.yaml.
#   imc_bridge --vehicles config/dune_sims.yaml
# Every key is explained in config/vehicles.yaml. Unknown keys are errors.

dds:
  domain_id: null          # $ROS_DOMAIN_ID, else 0; --domain-id wins
  localhost_only: true     # bridges and coordinator on this computer

bridge:
  # DUNE's default simulator position (all three start there): one odom frame.
  odom_origin: { lat_deg: 41.1850, lon_deg: -8.7062, height_m: 0.0 }

vehicles:
  - name: lauv_1                 # the missions' master
    link: tcp://127.0.0.1:6006   # lauv-simulator-1's BackSeat TCP server
    bridge_imc_id: 0x4101        # ours: CCU range, one per vehicle, not Neptus's 0x4000
    vehicle_imc_id: 0x00D1       # lauv-simulator-1 (each server also relays the others)
  - name: lauv_2
    link: tcp://127.0.0.1:6016   # lauv-simulator-2
    bridge_imc_id: 0x4102
    vehicle_imc_id: 0x00D3
  - name: lauv_3
    link: tcp://127.0.0.1:6026   # lauv-simulator-3
    bridge_imc_id: 0x4103
    vehicle_imc_id: 0x00D4
