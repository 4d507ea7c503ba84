# A team of three simulated LAUVs in one process:   lauv_sim --team config/team.yaml
#
# Each vehicle behaves like DUNE's lauv-simulator-1: a TCP server without handshake
# (DUNE's BackSeat port, EstimatedState at 20 Hz), a UDP transport (EstimatedState at
# 2 Hz, needs the peer's Announce on the discovery port first) and a discovery port.
# Everything binds 127.0.0.1. Every option is listed in config/sim-full.yaml.
vehicles:
  - name: lauv-1
    imc_id: 0x00D1
    lat_deg: 41.1850
    lon_deg: -8.7062
    tcp_port: 6006
    udp_port: 6002
    discovery_port: 30100
  - name: lauv-2
    imc_id: 0x00D2
    lat_deg: 41.1850
    lon_deg: -8.7056   # ~50 m east of lauv-1
    tcp_port: 6007
    udp_port: 6003
    discovery_port: 30101
  - name: lauv-3
    imc_id: 0x00D3
    lat_deg: 41.1846   # ~45 m south of lauv-1
    lon_deg: -8.7062
    tcp_port: 6008
    udp_port: 6004
    discovery_port: 30102
