# Link tuning (imc_ros2::link::LinkTuning): every key is optional, the values shown are
# the defaults. Embed it as a `link:` block in a bridge or simulator configuration.
# Durations are seconds.

# Entity id we put in src_ent (255 = unknown/any).
own_entity: 255
# The link counts as "up" while some packet arrived within this.
rx_timeout_s: 3.0
# Heartbeat period (DUNE's UDP transport drops contacts silent for 30 s; Neptus uses 1 s).
heartbeat_period_s: 1.0
# Announce period for udp:// links (at most 10 s).
announce_period_s: 10.0
# Reconnect delay: starts at backoff_min_s, doubles up to backoff_max_s, reset once a
# valid packet arrives on the new connection.
backoff_min_s: 0.25
backoff_max_s: 10.0
# Give up a TCP connect after this.
connect_timeout_s: 5.0
# A socket write that takes longer ends the session (DUNE uses 5 s too).
write_timeout_s: 5.0
# A session without any packet for this long is dropped and re-established
# (TCP reconnect; UDP rebind on the same port and re-announce).
silence_timeout_s: 10.0
# PlanControl/PlanDB requests are resent this often until a reply arrives ...
request_retry_period_s: 1.0
# ... and reported as failed if no SUCCESS/FAILURE came within this.
request_deadline_s: 10.0
# Packets buffered per subscriber before a slow one starts losing them.
packet_capacity: 1024
# Longest interval between two link-state publications.
state_period_s: 0.25
