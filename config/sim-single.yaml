# One simulated LAUV exactly like DUNE's lauv-simulator-1 on loopback
# (TCP 6006, UDP 6002, discovery on the first free of 30100-30104).
#   lauv_sim --team config/sim-single.yaml
vehicles:
  - name: lauv-simulator-1
    imc_id: 0x00D1
    lat_deg: 41.1850
    lon_deg: -8.7062
