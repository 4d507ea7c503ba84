# shellcheck shell=bash
# Helpers shared by the scripted three-LAUV team runs (faults.sh, hosts.sh,
# secure_team.sh). Sourced, never run: it defines functions and sets nothing.
#
# One formation for all of them: lauv_1 leads, lauv_2 flies 20 m east and 20 m
# behind, lauv_3 20 m west and 20 m behind, north along lon -8.7062 at 1 m/s.
# Each vehicle starts at its lead-in point (10 m before the first waypoint plus
# its offset, heading north), so the runs differ only in what they put around
# the team (links, faults, security), not in the mission the team flies.

# The lead-in point of lauv-I (I = 1, 2 or 3), printed as "LAT LON".
team_lead_in() { # I
  case $1 in
  1) echo "41.18491 -8.7062" ;;
  2) echo "41.18473 -8.70596" ;;
  3) echo "41.18473 -8.70644" ;;
  *) echo "team_lead_in: no vehicle $1 (1 to 3)" >&2; return 1 ;;
  esac
}

# lauv-I's entry of a lauv_sim --team file: at its lead-in point, IMC on TCP PORT
# only (no UDP, no discovery, no announces).
team_sim_entry() { # I PORT
  local lat lon
  read -r lat lon < <(team_lead_in "$1") || return 1
  echo "  - { name: lauv-$1, imc_id: 0x00D$1, lat_deg: $lat, lon_deg: $lon, tcp_port: $2,"
  echo "      udp_port: null, discovery_port: 0, announce_ports: [] }"
}

# lauv_I's entry of an imc_bridge --vehicles file: its simulator at
# tcp://127.0.0.1:PORT, bridge IMC address 0x400I.
team_bridge_entry() { # I PORT
  echo "  - { name: lauv_$1, link: \"tcp://127.0.0.1:$2\", bridge_imc_id: 0x400$1, vehicle_imc_id: 0x00D$1 }"
}

# The mission file (formation_coordinator --mission) for the first N vehicles
# (2 or 3) of the formation, named NAME, with the waypoints at latitudes LAT...
# and a member dropped after LINK_TIMEOUT s out of touch.
team_mission() { # NAME N LINK_TIMEOUT LAT...
  local name=$1 n=$2 link_timeout=$3 lat
  shift 3
  echo "name: $name"
  echo "team:"
  echo "  - { name: lauv_1, role: master }"
  if [ "$n" -ge 2 ]; then echo "  - { name: lauv_2, role: slave, east: 20.0, north: -20.0 }"; fi
  if [ "$n" -ge 3 ]; then echo "  - { name: lauv_3, role: slave, east: -20.0, north: -20.0 }"; fi
  echo "waypoints:"
  for lat in "$@"; do echo "  - { lat: $lat, lon: -8.7062 }"; done
  cat <<EOF
speed: 1.0
depth: 0.0
constraints:
  epsilon: { percent: 20 }
  d_min: 5.0
  master_wait_max: 15.0
  link_timeout: $link_timeout
method:
  lead_in: 10.0
EOF
}

# Stops the processes PID...: SIGINT to each in the order given (a caller that
# wants the coordinator stopped before the bridges lists it first), up to 10 s
# for them to end (the relays and the coordinator write their summaries on
# SIGINT), then SIGKILL to any still alive; every child of the shell is reaped.
team_stop() { # PID...
  local p alive
  for p in "$@"; do kill -INT "$p" 2>/dev/null || true; done
  for _ in $(seq 50); do
    alive=0
    for p in "$@"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.2
  done
  for p in "$@"; do kill -KILL "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
