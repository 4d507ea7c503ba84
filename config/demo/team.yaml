# lauv_sim team of the demo (launch_scripts/demo.sh): three LAUVs as in
# config/team.yaml, on their own ports (16006-16008) so the demo does not
# collide with a lauv_sim started by hand on DUNE's default ports, and with one
# induced fault. Every option: config/sim-full.yaml.
#
# The fault is timed from the simulator's start (lauv_sim applies it; the
# coordinator only ever talks to the bridges): lauv-2 loses propulsion for 15 s
# about 40 s after start, i.e. on the first leg once the demo mission runs. The
# coordinator sees the slave fall behind (TC1) and lets the master wait (CS1).
vehicles:
  - name: lauv-1
    imc_id: 0x00D1
    lat_deg: 41.1850
    lon_deg: -8.7062
    tcp_port: 16006
    udp_port: 16002
    discovery_port: 31100
  - name: lauv-2
    imc_id: 0x00D2
    lat_deg: 41.1850
    lon_deg: -8.7058   # ~34 m east of lauv-1
    tcp_port: 16007
    udp_port: 16003
    discovery_port: 31101
    faults:
      - at_s: 40
        fault: { kind: stop, duration_s: 15 }
  - name: lauv-3
    imc_id: 0x00D3
    lat_deg: 41.1850
    lon_deg: -8.7066   # ~34 m west of lauv-1
    tcp_port: 16008
    udp_port: 16004
    discovery_port: 31102
