//! TC2 collision avoidance ([ours], method section 6): pairwise distance (and,
//! with a horizon, closest point of approach); the lower-priority vehicle retreats,
//! the other holds; both resume once apart with the same hysteresis idea as TC1.

use super::types::{Behaviour, EventKind, Time, WaitReason};
use super::{Controller, tc1};
use crate::formation::mission::Role;
use crate::formation::request::MemberId;
use crate::geo::{bearing, destination, haversine_distance};

/// Priority: the master first, then slaves in team order (lower value = higher).
fn priority(c: &Controller, id: MemberId) -> usize {
    if c.members[id].plan.role == Role::Master {
        0
    } else {
        id + 1
    }
}

/// Closest approach within `horizon` s from flat positions and velocities:
/// (distance at CPA, time of CPA).
fn cpa(c: &Controller, a: MemberId, b: MemberId, horizon: f64) -> (f64, f64) {
    let (ma, mb) = (&c.members[a], &c.members[b]);
    let r = [mb.xy[0] - ma.xy[0], mb.xy[1] - ma.xy[1]];
    let v = [mb.vxy[0] - ma.vxy[0], mb.vxy[1] - ma.vxy[1]];
    let vv = v[0] * v[0] + v[1] * v[1];
    let t = if vv > 1e-12 {
        (-(r[0] * v[0] + r[1] * v[1]) / vv).clamp(0.0, horizon)
    } else {
        0.0
    };
    ((r[0] + v[0] * t).hypot(r[1] + v[1] * t), t)
}

/// Release distance: `d_min (1 + (1 - resume_fraction) (retreat_factor - 1))`, so
/// with the seed's `resume_fraction = 1` the pair resumes as soon as it is more
/// than `d_min` apart, and with 0.5 halfway to the retreat distance.
fn release_distance(c: &Controller) -> f64 {
    let d_min = c.mission.constraints.d_min;
    let rf = c.mission.constraints.resume_fraction;
    d_min * (1.0 + (1.0 - rf) * (c.mission.method.retreat_factor - 1.0))
}

/// Distance of the retreat point from the other vehicle: `retreat_factor * d_min`,
/// but never closer to it than the yielder already is (a predicted conflict is
/// found while still farther apart than that): then the current distance plus
/// `(retreat_factor - 1) d_min`.
fn retreat_distance(c: &Controller, current: f64) -> f64 {
    let d_min = c.mission.constraints.d_min;
    let rf = c.mission.method.retreat_factor;
    (rf * d_min).max(current + (rf - 1.0) * d_min)
}

/// End the avoidance of the pair (a, b) without a clearance event (re-pairing).
fn release_pair(c: &mut Controller, a: MemberId, b: MemberId, now: Time) {
    for id in [a, b] {
        if matches!(
            c.members[id].behaviour,
            Behaviour::CollisionAvoidance { .. }
        ) {
            tc1::resume(c, id, now);
        }
    }
}

pub(super) fn check(c: &mut Controller, now: Time) {
    let d_min = c.mission.constraints.d_min;
    let horizon = c.mission.method.prediction_horizon;
    let release = release_distance(c);
    let n = c.members.len();

    // 1. Releases (checked from the yielder's side, once per pair).
    for id in 0..n {
        if let Behaviour::CollisionAvoidance {
            other,
            yielding: true,
        } = c.members[id].behaviour
        {
            let (Some(p), Some(q)) = (c.members[id].position, c.members[other].position) else {
                continue;
            };
            let apart = haversine_distance(p, q) > release
                && (horizon <= 0.0 || cpa(c, id, other, horizon).0 > d_min);
            if apart || !c.members[other].active {
                c.emit(
                    now,
                    EventKind::Tc2Cleared {
                        holder: other,
                        yielder: id,
                    },
                );
                tc1::resume(c, id, now);
                if matches!(
                    c.members[other].behaviour,
                    Behaviour::CollisionAvoidance { .. }
                ) {
                    tc1::resume(c, other, now);
                }
            } else if c.members[id].plan_done {
                // Retreat finished but still too close (the other drifted): retreat
                // again from the new geometry.
                let d = retreat_distance(c, haversine_distance(p, q));
                let retreat = destination(q, bearing(q, p), d);
                c.command_retreat(id, q, retreat);
            }
        }
    }

    // 2. New violations (pairwise; cheap flat pre-filter before haversine).
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (&c.members[i], &c.members[j]);
            if !a.usable() || !b.usable() || a.finished || b.finished {
                continue;
            }
            let partner = |m: &super::member::Member| match m.behaviour {
                Behaviour::CollisionAvoidance { other, .. } => Some(other),
                _ => None,
            };
            let (pa_, pb_) = (partner(a), partner(b));
            if pa_ == Some(j) {
                continue; // this pair is already being handled
            }
            let busy = pa_.is_some() || pb_.is_some();
            let dx = b.xy[0] - a.xy[0];
            let dy = b.xy[1] - a.xy[1];
            let reach = d_min + horizon * (a.speed + b.speed) + 1.0;
            if dx * dx + dy * dy > reach * reach * 1.1 {
                continue;
            }
            let (Some(pa), Some(pb)) = (a.position, b.position) else {
                continue;
            };
            let distance = haversine_distance(pa, pb);
            let now_violated = distance <= d_min;
            // A member busy with another pair is re-paired only for an actual
            // violation (the nearer threat wins), never for a prediction.
            let predicted = !now_violated && !busy && horizon > 0.0 && {
                let (d, t) = cpa(c, i, j, horizon);
                d <= d_min && t > 0.0
            };
            if now_violated || predicted {
                for id in [i, j] {
                    if let Some(old) = partner(&c.members[id]) {
                        release_pair(c, id, old, now);
                    }
                }
                start_avoidance(c, i, j, distance, predicted, now);
            }
        }
    }
}

fn start_avoidance(
    c: &mut Controller,
    i: MemberId,
    j: MemberId,
    distance: f64,
    predicted: bool,
    now: Time,
) {
    let (holder, yielder) = if priority(c, i) <= priority(c, j) {
        (i, j)
    } else {
        (j, i)
    };
    // Avoidance overrides TC1: unwind a master wait involving either vehicle.
    for id in [holder, yielder] {
        if matches!(
            c.members[id].behaviour,
            Behaviour::Waiting(WaitReason::MasterFor { .. })
        ) {
            tc1::end_master_wait(c, now);
        }
    }
    let (Some(ph), Some(py)) = (c.members[holder].position, c.members[yielder].position) else {
        return;
    };
    let retreat = destination(ph, bearing(ph, py), retreat_distance(c, distance));
    c.members[holder].behaviour = Behaviour::CollisionAvoidance {
        other: yielder,
        yielding: false,
    };
    c.members[yielder].behaviour = Behaviour::CollisionAvoidance {
        other: holder,
        yielding: true,
    };
    c.command_wait(holder);
    c.command_retreat(yielder, ph, retreat);
    c.emit(
        now,
        EventKind::Tc2Violated {
            holder,
            yielder,
            distance,
            predicted,
            retreat,
        },
    );
}
