# Formation mission: every option, with its default and meaning.
# Loaded by the formation coordinator (`load_mission` service or a file path).
# Unknown keys are errors. Angles in degrees here; the method's document is
# docs/formation-method.md.

# Mission name: letters, digits, '_', '-' and '.' (what DUNE and Neptus take in plan
# ids), starting with a letter or digit, at most 64; e.g. thesis-2018-U. Every IMC
# plan id sent to a vehicle starts with "<name>_<vehicle>".
name: example_survey

# The team: exactly one master and one or more slaves. Slaves keep a fixed offset
# from the master in metres EAST and NORTH (the formation does not rotate with the
# heading). Priority for collision avoidance: the master, then slaves in this order.
team:
  - { name: lauv_1, role: master }                        # no offset
  - { name: lauv_2, role: slave, east: 20.0, north: -20.0 } # 20 m east, 20 m south
  - { name: lauv_3, role: slave, east: -20.0, north: -20.0 }

# The master's waypoints (at least two, no zero-length leg). Slave paths are these
# displaced by each slave's offset; each path gets a lead-in point X before A.
waypoints:
  - { lat: 41.1850, lon: -8.7062 }
  - { lat: 41.1865, lon: -8.7062 }
  - { lat: 41.1865, lon: -8.7040 }

# Plan speed, m/s; must lie within speed_limits.
speed: 1.0
# Plan depth, m (0 = surface; at most 100, DUNE's maximum depth).
depth: 0.0
# Vehicle speed limits, m/s (LAUV: 0.5 - 2.0). Default { min: 0.5, max: 2.0 }.
speed_limits: { min: 0.5, max: 2.0 }

constraints:
  # TC1 allowed deviation: a percentage of each slave's desired distance
  # ({ percent: 20 }, the thesis) or metres for every slave ({ metres: 5.0 }).
  epsilon: { percent: 20 }
  # TC2 minimum distance between any two vehicles, m. Must be smaller than every
  # desired pairwise distance.
  d_min: 5.0
  # Longest master wait (CS1/CS4), s. Default 30 (thesis).
  master_wait_max: 30.0
  # How many times the master waits for one slave, then the slave is left
  # behind. Default 3 (thesis: once): on DUNE a master resuming from a wait
  # outruns the slave for about a minute (its speed controller's kick after a
  # START), so one wait leaves that slave behind for the rest of the mission.
  master_waits_per_slave: 3
  # Hysteresis: a waiting vehicle resumes when its error is back within
  # resume_fraction * epsilon. Default 0.5; 1.0 reproduces the thesis.
  resume_fraction: 0.5
  # Debounce of TC1 itself: a violation counts as restored only once the error is
  # back below restore_fraction * epsilon, so an error hovering at the bound is
  # one violation (one event, one strategy), not dozens. Default 0.9; 1.0 = thesis.
  restore_fraction: 0.9
  # Infeasibility: "mission infeasible" after more than this many TC1 violations
  # of one slave... Default 5.
  infeasible_violations: 5
  # ...or after one continuous violation longer than this, s. Default 60.
  infeasible_duration: 60.0
  # A member whose link stays down longer than this is faulty, s (master: abort;
  # slave: taken out of the team). Default 10.
  link_timeout: 10.0

method:
  # stop_and_wait (thesis: cooperative strategies CS1-CS5) or speed_sync (every
  # vehicle keeps moving, plan speeds nudged by progress error). Default stop_and_wait.
  kind: stop_and_wait
  # continuous (arc length along the full path, continuous through corners: a
  # position between two corner bisectors is interpolated between them; default),
  # geometric (arc length of the closest point of the full path: jumps at corners)
  # or vehicle (PlanControlState.plan_progress, the thesis).
  progress_source: continuous
  # station_keeping (park at the current position; default) or stop (PlanControl
  # STOP, the vehicle drifts; the thesis).
  wait_behaviour: station_keeping
  # position_error (|p_slave - (p_master + offset)|; default) or distance_band
  # (|d - d_ms|, the thesis).
  tc1_check: position_error
  # TC2 prediction horizon, s: also act when the closest point of approach within
  # this horizon is closer than d_min. 0 = off (default).
  prediction_horizon: 0.0
  # TC2 guard in units of d_min (> 1): a pair closer than retreat_factor * d_min
  # (at most halfway to its desired distance), now or within the look-ahead, is a
  # conflict (the lower-priority vehicle brakes or turns away, the other keeps its
  # plan); released past twice that margin with no conflict predicted. Default 1.5.
  retreat_factor: 1.5
  # TC2 always looks this far ahead, s (closest point of approach at the current
  # velocities), whatever prediction_horizon says: a LAUV needs seconds to get
  # away (after a START, DUNE's speed loop builds thrust from its floor at about
  # 0.1 m/s^2). 0 = only prediction_horizon. Default 15.
  tc2_guard_time: 15.0
  # Slave path displacement: spherical (destination point, R = 6371 km; default)
  # or ellipsoidal (WGS-84, DUNE's displace).
  path_model: spherical
  # Lead-in distance of X before the first waypoint, m. Default 20 (thesis).
  lead_in: 20.0
  # StationKeeping radius used for waiting, m, and the largest start-hold radius.
  # Default 10 (more than a LAUV coasts after its propeller stops, so a vehicle
  # told to wait at cruise does not loop back to the centre).
  station_keeping_radius: 10.0
  # release: formation: the radius of the hold at the lead-in point follows the
  # band: hold_radius_fraction * epsilon (the master: its slaves' smallest
  # epsilon), at least 3 m, at most station_keeping_radius; 0 = always
  # station_keeping_radius. Default 0.5.
  hold_radius_fraction: 0.5
  # When the prepared team is released: arrived (prepare plan [X, A] to its end,
  # ready when all arrived; the thesis; default) or formation (each member comes
  # to its lead-in point X along its first leg and holds there in StationKeeping;
  # ready once all are at rest in their holds and every slave's TC1 error is
  # within release_fraction * epsilon; the team then leaves X together).
  release: arrived
  # release: formation: every slave within this fraction of epsilon. Default 0.5.
  release_fraction: 0.5
  # release: formation: ready anyway this long after all reached their hold, s
  # (an event says the formation was not reached); 0 = never. Default 120.
  release_timeout: 120.0
  # Completion radius of the vehicles' Goto, m. Default 5. (Kept for older
  # files: collision avoidance no longer aims Gotos at a nearby point.)
  goto_tolerance: 5.0
  # Speed synchronisation (kind: speed_sync): u_i = u_0 (1 + gain (s_master - s_i)/L)
  # with s/L the fraction of its own path covered, clamped to speed_limits.
  speed_sync:
    gain: 20.0            # default 20
    speed_threshold: 0.05 # re-send the plan only when the speed changes more (m/s)
    min_interval: 3.0     # and at most this often (s)
