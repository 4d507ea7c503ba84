# shellcheck shell=bash
# A DDS domain of our own for a script run, leased like the Rust tests' domains
# (tests/dds_domain/mod.rs) and the rclpy suite's (tests/python/harness.py): an
# exclusive flock on $TMPDIR/imc_ros2-dds-domains/<id>.lock, for an id in 1-99
# (every DDS port of those domains lies below Linux's ephemeral range, 32768+).
# Two runs at once - two checkouts, a test and a demo - never meet on a domain.
# Sourced, never run.

# Sets and exports ROS_DOMAIN_ID unless the caller set it. The lock is held by
# file descriptor 9 of this shell (and of the processes it starts, which inherit
# it) until they all end. Returns 1, saying why, when every domain is leased.
dds_domain_lease() { # WHO (the script's name, for the message)
  [ -z "${ROS_DOMAIN_ID:-}" ] || return 0
  local dir="${TMPDIR:-/tmp}/imc_ros2-dds-domains" id
  mkdir -p "$dir" || return 1
  for id in $(seq 1 99 | shuf 2>/dev/null || seq 1 99); do
    exec 9>"$dir/$id.lock"
    if flock -n 9; then
      export ROS_DOMAIN_ID=$id
      return 0
    fi
    exec 9>&-
  done
  echo "$1: every DDS domain 1-99 is leased (lock files in $dir)" >&2
  return 1
}
