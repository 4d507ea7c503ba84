//! TC2 collision avoidance ([beyond the thesis], method section 6), with priority over every
//! other behaviour in every method.
//!
//! * **Detection** looks ahead: a pair is in conflict when it is, or within
//!   `max(prediction_horizon, tc2_guard_time)` seconds at its current velocities
//!   will be, closer than its guard distance (between `d_min` and
//!   `retreat_factor * d_min`, never more than halfway to the pair's desired
//!   distance). A LAUV needs seconds and metres to stop or turn (it coasts about
//!   8 m from 1 m/s and turns on a 12 m circle), so acting only at `d_min` is too
//!   late to hold `d_min`.
//! * **Manoeuvre**: only the lower-priority vehicle (the yielder) gets a new plan;
//!   the holder keeps the one it has (a vehicle pushed off course keeps being the
//!   stand-on vessel). The yielder's manoeuvre is the one of a small set (propeller
//!   off and coast, or a Goto at the highest speed on one of twelve headings) that
//!   keeps the pair farthest apart over the next [`LOOK_AHEAD`] seconds on a
//!   LAUV-class kinematic model: braking or slowing off the holder's line when
//!   it comes up behind, turning away when they meet. The model carries the
//!   yielder's drift (its ground velocity minus its own forward speed along its
//!   heading: a current, which keeps pushing whatever it is told) and DUNE's
//!   response to a PlanControl START (the speed loop restarts: a vehicle under
//!   way drops to the propeller's floor and builds thrust at about 0.1 m/s², so
//!   an escape takes 10-15 s to reach speed).
//!   It is re-chosen every [`REPLAN_PERIOD`] seconds only if the running one is
//!   predicted to come closer than the guard and another does clearly better, each
//!   candidate from a fresh START and the running one from where its ramp is (no
//!   plan churn: every change costs the ramp again). Once escaping the yielder
//!   never goes back to braking: STOP then START would lose the thrust twice.
//! * **Release** only past the release distance (the guard plus the same margin
//!   again), with no approach closer than that predicted, and none closer than the
//!   guard once the yielder flies its path again (its plan speed towards its next
//!   waypoint, plus its drift), for [`RELEASE_DWELL`] seconds; then the yielder
//!   resumes its path
//!   (the holder only if its plan was changed). Until the pair is well apart
//!   (halfway to its desired distance) both are "cautioned": speed
//!   synchronisation does not speed them up past the plan speed, which would
//!   close the gap again. While in avoidance neither vehicle
//!   is the subject of a TC1 strategy (see `tc1`), and speed synchronisation never
//!   re-sends a plan to it.

use super::types::{Behaviour, EventKind, Time, WaitReason};
use super::{Controller, tc1};
use crate::formation::mission::Role;
use crate::formation::request::{CommandKind, MemberId, PlanOp, retreat_plan};
use crate::geo::{Wgs84, bearing, destination, haversine_distance};

/// Seconds of motion over which the yielder's candidate manoeuvres are compared.
pub const LOOK_AHEAD: f64 = 20.0;
/// A running manoeuvre is reconsidered at most this often, s.
pub const REPLAN_PERIOD: f64 = 2.0;
/// A pair is released once it has been apart (past the release distance, no
/// conflict predicted) for this long, s: marginal predictions do not flip it.
pub const RELEASE_DWELL: f64 = 5.0;
/// Distance of an escape Goto's target, m: far enough that the Goto never
/// completes during the avoidance (the release ends it).
const ESCAPE_DISTANCE: f64 = 200.0;
/// LAUV-class model used only to rank manoeuvres (not a guarantee): turning
/// radius, m; yaw-rate limit, rad/s; speed time constants propelled and coasting, s.
const TURN_RADIUS: f64 = 12.0;
const MAX_YAW_RATE: f64 = 0.35;
const TAU_PROPELLED: f64 = 2.0;
const TAU_COAST: f64 = 8.0;
/// DUNE's speed loop after a PlanControl START, for the ranking model: the water
/// speed the propeller's floor sustains, m/s, and the rate at which thrust then
/// grows, m/s² (measured on DUNE's LAUV simulator: 200 rpm, 80 rpm/s, at
/// 1.22e-3 m/s per rpm). A vehicle that starts from a long rest gets more at once;
/// ranking with the floor is the cautious side.
const START_THRUST: f64 = 0.24;
const START_ACCELERATION: f64 = 0.098;
/// Integration step of the ranking model, s.
const MODEL_DT: f64 = 0.25;

/// The yielder's running manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Avoidance {
    /// What the yielder was told.
    pub manoeuvre: Manoeuvre,
    /// When it was commanded (an escape's thrust ramp starts here).
    pub commanded: Time,
    /// When it was last reconsidered.
    pub reconsidered: Time,
}

/// The yielder's manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Manoeuvre {
    /// Propeller off (PlanControl STOP): the vehicle coasts to a halt.
    Brake,
    /// A Goto at the highest speed towards this course, rad clockwise from north.
    Escape(f64),
}

/// Priority: the master first, then slaves in team order (lower value = higher).
fn priority(c: &Controller, id: MemberId) -> usize {
    if c.members[id].plan.role == Role::Master {
        0
    } else {
        id + 1
    }
}

/// How far ahead conflicts are predicted, s.
fn horizon(c: &Controller) -> f64 {
    c.mission
        .method
        .prediction_horizon
        .max(c.mission.method.tc2_guard_time)
}

/// Desired distance of a pair in formation, m (offset difference).
fn desired_pair_distance(c: &Controller, a: MemberId, b: MemberId) -> f64 {
    let (pa, pb) = (&c.members[a].plan, &c.members[b].plan);
    (pa.east - pb.east).hypot(pa.north - pb.north)
}

/// Guard distance of a pair: `retreat_factor * d_min`, at most halfway between
/// `d_min` and the pair's desired distance (a formation in shape is never in
/// conflict), at least `d_min`.
fn guard_distance(c: &Controller, a: MemberId, b: MemberId) -> f64 {
    let d_min = c.mission.constraints.d_min;
    let desired = desired_pair_distance(c, a, b);
    (c.mission.method.retreat_factor * d_min)
        .min(0.5 * (d_min + desired))
        .max(d_min)
}

/// Release distance of a pair: the guard plus the guard's margin over `d_min`
/// again, at most halfway between the guard and the desired distance.
fn release_distance(c: &Controller, a: MemberId, b: MemberId) -> f64 {
    let d_min = c.mission.constraints.d_min;
    let guard = guard_distance(c, a, b);
    let desired = desired_pair_distance(c, a, b);
    (2.0 * guard - d_min)
        .min(0.5 * (guard + desired))
        .max(guard)
}

/// Flat distance of the pair now, m (a cheap pre-filter).
fn flat_distance(c: &Controller, a: MemberId, b: MemberId) -> f64 {
    let (ma, mb) = (&c.members[a], &c.members[b]);
    (mb.xy[0] - ma.xy[0]).hypot(mb.xy[1] - ma.xy[1])
}

/// Distance of the pair now on the sphere, m (infinite if a position is unknown).
fn distance(c: &Controller, a: MemberId, b: MemberId) -> f64 {
    match (c.members[a].position, c.members[b].position) {
        (Some(p), Some(q)) => haversine_distance(p, q),
        _ => f64::INFINITY,
    }
}

/// Closest approach within `horizon` s from flat positions and velocities:
/// (distance at CPA, time of CPA).
fn cpa(c: &Controller, a: MemberId, b: MemberId, horizon: f64) -> (f64, f64) {
    cpa_with(c, a, c.members[a].vxy, b, horizon)
}

/// As [`cpa`], with member `a` at ground velocity `va` (east, north), m/s.
fn cpa_with(c: &Controller, a: MemberId, va: [f64; 2], b: MemberId, horizon: f64) -> (f64, f64) {
    let (ma, mb) = (&c.members[a], &c.members[b]);
    let r = [mb.xy[0] - ma.xy[0], mb.xy[1] - ma.xy[1]];
    let v = [mb.vxy[0] - va[0], mb.vxy[1] - va[1]];
    let vv = v[0] * v[0] + v[1] * v[1];
    let t = if vv > 1e-12 {
        (-(r[0] * v[0] + r[1] * v[1]) / vv).clamp(0.0, horizon)
    } else {
        0.0
    };
    ((r[0] + v[0] * t).hypot(r[1] + v[1] * t), t)
}

/// The yielder's ground velocity (east, north) once it resumes its path: its
/// plan speed towards its next waypoint plus its drift, m/s.
fn resume_velocity(c: &Controller, id: MemberId) -> [f64; 2] {
    let m = &c.members[id];
    let (_, drift) = water_speed_and_drift(m);
    let course = match (m.position, m.plan.path.waypoints().get(m.next_wp)) {
        (Some(p), Some(&w)) => bearing(p, w),
        _ => m.psi,
    };
    let (s, co) = course.sin_cos();
    [m.plan_speed * s + drift[0], m.plan_speed * co + drift[1]]
}

/// Rate of change of the pair's distance now, m/s (negative: closing).
fn range_rate(c: &Controller, a: MemberId, b: MemberId) -> f64 {
    let (ma, mb) = (&c.members[a], &c.members[b]);
    let r = [mb.xy[0] - ma.xy[0], mb.xy[1] - ma.xy[1]];
    let v = [mb.vxy[0] - ma.vxy[0], mb.vxy[1] - ma.vxy[1]];
    let d = r[0].hypot(r[1]);
    if d > 1e-6 {
        (r[0] * v[0] + r[1] * v[1]) / d
    } else {
        0.0
    }
}

/// The yielder's own forward speed and its drift (east, north), m/s: its ground
/// velocity minus `u` along its heading.
fn water_speed_and_drift(y: &super::member::Member) -> (f64, [f64; 2]) {
    let (s, co) = y.psi.sin_cos();
    let u = y.u.max(0.0);
    (u, [y.vxy[0] - u * s, y.vxy[1] - u * co])
}

/// The pair's predicted distances over [`LOOK_AHEAD`] for one manoeuvre, m.
#[derive(Debug, Clone, Copy)]
struct Prediction {
    /// The smallest.
    min: f64,
    /// At the end of the look-ahead.
    end: f64,
}

impl Prediction {
    /// Clearly better than `other`: a larger smallest distance (by more than
    /// 0.25 m), or, when `other` does not keep the `guard`, as safe and ending
    /// clearly farther apart (by more than 2 m: of two manoeuvres that both lose
    /// the first seconds to a current, the one that gets away).
    fn beats(&self, other: &Prediction, guard: f64) -> bool {
        self.min > other.min + 0.25
            || (other.min < guard && self.min > other.min - 0.25 && self.end > other.end + 2.0)
    }
}

/// The pair's distances if the yielder flies `m`, commanded `age` seconds ago
/// (LAUV-class kinematics, its drift and DUNE's thrust ramp after a START), while
/// the holder keeps its ground velocity, or, when it is waiting (told to hold or
/// stop, or its plan is over), coasts to a halt and keeps only its drift.
fn predict(
    c: &Controller,
    yielder: MemberId,
    holder: MemberId,
    m: Manoeuvre,
    age: f64,
) -> Prediction {
    let (y, h) = (&c.members[yielder], &c.members[holder]);
    let u_max = c.mission.speed_limits.max;
    let (mut px, mut py) = (y.xy[0], y.xy[1]);
    let (mut hx, mut hy) = (h.xy[0], h.xy[1]);
    let (mut u, drift) = water_speed_and_drift(y);
    // A holder in a wait keeps it through the avoidance (its behaviour then says
    // CollisionAvoidance): its plan says what it does.
    let holder_stops = h.plan_done
        || h.current
            .as_ref()
            .is_some_and(|p| matches!(p.kind, CommandKind::Wait | CommandKind::SafeStop));
    let (mut hu, h_drift) = if holder_stops {
        water_speed_and_drift(h)
    } else {
        (0.0, h.vxy)
    };
    let (h_s, h_co) = h.psi.sin_cos();
    let mut psi = y.psi;
    let mut best = (hx - px).hypot(hy - py);
    let steps = (LOOK_AHEAD / MODEL_DT) as usize;
    for k in 0..steps {
        match m {
            Manoeuvre::Brake => u -= u * MODEL_DT / TAU_COAST,
            Manoeuvre::Escape(course) => {
                let t = age.max(0.0) + k as f64 * MODEL_DT;
                let thrust = (START_THRUST + START_ACCELERATION * t).min(u_max);
                u += if u < thrust {
                    (thrust - u) * MODEL_DT / TAU_PROPELLED
                } else {
                    // Above what the thrust sustains: slows down as if coasting.
                    -(u - thrust).min(u * MODEL_DT / TAU_COAST)
                };
                let rate = MAX_YAW_RATE.min(u / TURN_RADIUS);
                let err = wrap(course - psi);
                psi += err.clamp(-rate * MODEL_DT, rate * MODEL_DT);
            }
        }
        let (s, co) = psi.sin_cos();
        px += (u * s + drift[0]) * MODEL_DT;
        py += (u * co + drift[1]) * MODEL_DT;
        hu -= hu * MODEL_DT / TAU_COAST;
        hx += (hu * h_s + h_drift[0]) * MODEL_DT;
        hy += (hu * h_co + h_drift[1]) * MODEL_DT;
        best = best.min((hx - px).hypot(hy - py));
    }
    Prediction {
        min: best,
        end: (hx - px).hypot(hy - py),
    }
}

/// Angle wrapped to (-pi, pi].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r > std::f64::consts::PI { r - t } else { r }
}

/// The best manoeuvre for the yielder and its predicted smallest distance.
/// Ties go to the smaller change (braking first, then the smallest turn);
/// `brake: false` leaves braking out.
fn choose(c: &Controller, yielder: MemberId, holder: MemberId, brake: bool) -> (Manoeuvre, f64) {
    let (y, h) = (&c.members[yielder], &c.members[holder]);
    let away = (y.xy[0] - h.xy[0]).atan2(y.xy[1] - h.xy[1]);
    let guard = guard_distance(c, yielder, holder);
    let mut best = if brake {
        let m = Manoeuvre::Brake;
        (m, predict(c, yielder, holder, m, 0.0))
    } else {
        let never = Prediction {
            min: f64::NEG_INFINITY,
            end: f64::NEG_INFINITY,
        };
        (Manoeuvre::Escape(away), never)
    };
    for k in 0..12 {
        let course = wrap(away + f64::from(k) * std::f64::consts::PI / 6.0);
        let m = Manoeuvre::Escape(course);
        let p = predict(c, yielder, holder, m, 0.0);
        // A clear gain is needed to prefer an escape over braking or a wider turn.
        if p.beats(&best.1, guard) {
            best = (m, p);
        }
    }
    (best.0, best.1.min)
}

/// Command the yielder's manoeuvre; returns the target (its own position when braking).
fn command(c: &mut Controller, yielder: MemberId, m: Manoeuvre, now: Time) -> Wgs84 {
    let here = c.members[yielder].position.unwrap_or_default();
    c.members[yielder].avoid = Some(Avoidance {
        manoeuvre: m,
        commanded: now,
        reconsidered: now,
    });
    match m {
        Manoeuvre::Brake => {
            c.send(yielder, PlanOp::Stop, None, CommandKind::Retreat);
            here
        }
        Manoeuvre::Escape(course) => {
            let target = destination(here, course, ESCAPE_DISTANCE);
            let spec = retreat_plan(
                &c.members[yielder].base,
                target,
                c.mission.depth,
                c.mission.speed_limits.max,
            );
            c.send(yielder, PlanOp::Start, Some(spec), CommandKind::Retreat);
            target
        }
    }
}

/// End one member's avoidance: the yielder resumes its path; the holder resumes
/// only if its plan is not its path any more (it kept its plan otherwise).
fn end_avoidance(c: &mut Controller, id: MemberId, now: Time) {
    if !matches!(
        c.members[id].behaviour,
        Behaviour::CollisionAvoidance { .. }
    ) {
        return;
    }
    c.members[id].avoid = None;
    c.members[id].apart_since = None;
    let kept_path = c.members[id].path_plan().is_some() && !c.members[id].plan_done;
    let yielding = matches!(
        c.members[id].behaviour,
        Behaviour::CollisionAvoidance { yielding: true, .. }
    );
    if !yielding && kept_path {
        c.members[id].behaviour = Behaviour::PathFollowing;
        let waited = 0.0;
        c.emit(now, EventKind::Resumed { member: id, waited });
    } else {
        tc1::resume(c, id, now);
    }
}

/// End the avoidance of the pair (a, b) without a clearance event (re-pairing).
fn release_pair(c: &mut Controller, a: MemberId, b: MemberId, now: Time) {
    for id in [a, b] {
        end_avoidance(c, id, now);
    }
}

/// Would member `id` at plan speed `u` come within the release distance of any
/// other usable member within the look-ahead (its velocity scaled to `u`)?
pub(super) fn speed_up_closes(c: &Controller, id: MemberId, u: f64) -> bool {
    let h = horizon(c);
    let m = &c.members[id];
    let scale = if m.speed > 0.1 { u / m.speed } else { 1.0 };
    let v = [m.vxy[0] * scale, m.vxy[1] * scale];
    (0..c.members.len()).any(|j| {
        let o = &c.members[j];
        if j == id || !o.usable() || o.finished {
            return false;
        }
        let r = [o.xy[0] - m.xy[0], o.xy[1] - m.xy[1]];
        let w = [o.vxy[0] - v[0], o.vxy[1] - v[1]];
        let ww = w[0] * w[0] + w[1] * w[1];
        let t = if ww > 1e-12 {
            (-(r[0] * w[0] + r[1] * w[1]) / ww).clamp(0.0, h)
        } else {
            0.0
        };
        (r[0] + w[0] * t).hypot(r[1] + w[1] * t) <= release_distance(c, id, j)
    })
}

pub(super) fn check(c: &mut Controller, now: Time) {
    let d_min = c.mission.constraints.d_min;
    let h = horizon(c);
    let n = c.members.len();

    // 1. Releases and re-planning (from the yielder's side, once per pair).
    for id in 0..n {
        let Behaviour::CollisionAvoidance {
            other,
            yielding: true,
        } = c.members[id].behaviour
        else {
            continue;
        };
        if c.members[id].position.is_none() || c.members[other].position.is_none() {
            continue;
        }
        let guard = guard_distance(c, id, other);
        let distance = distance(c, id, other);
        let release = release_distance(c, id, other);
        // Apart, and staying apart once the yielder is back on its path (a current
        // that pushed it in would otherwise bring the pair back in conflict).
        let apart = distance > release
            && cpa(c, id, other, h).0 > release
            && cpa_with(c, id, resume_velocity(c, id), other, h).0 > guard;
        let since = if apart {
            *c.members[id].apart_since.get_or_insert(now)
        } else {
            c.members[id].apart_since = None;
            now
        };
        let released = apart && now - since >= RELEASE_DWELL;
        if released || !c.members[other].active || !c.members[id].active {
            c.emit(
                now,
                EventKind::Tc2Cleared {
                    holder: other,
                    yielder: id,
                },
            );
            end_avoidance(c, id, now);
            end_avoidance(c, other, now);
            c.members[id].caution = Some(other);
            c.members[other].caution = Some(id);
            continue;
        }
        let Some(avoidance) = c.members[id].avoid else {
            continue;
        };
        if now - avoidance.reconsidered < REPLAN_PERIOD {
            continue;
        }
        let running = avoidance.manoeuvre;
        // Reconsider only when the running manoeuvre no longer keeps the guard
        // (or an escape Goto ended) and another one does clearly better.
        let current = predict(c, id, other, running, now - avoidance.commanded).min;
        let ended = matches!(running, Manoeuvre::Escape(_)) && c.members[id].plan_done;
        // Braking that does not open the distance (more current than the model
        // saw) gives way to an escape.
        let braking = running == Manoeuvre::Brake;
        let drifting_in = braking && range_rate(c, id, other) < -0.05;
        if current < guard || ended || drifting_in {
            let (m, d) = choose(c, id, other, braking && !drifting_in);
            if ended || drifting_in || (m != running && d > current + 1.0) {
                command(c, id, m, now);
            } else if let Some(a) = c.members[id].avoid.as_mut() {
                a.reconsidered = now;
            }
        }
    }

    // Caution after a release ends once the pair is well apart (halfway from the
    // release distance to its desired distance).
    for id in 0..n {
        if let Some(other) = c.members[id].caution {
            let clear =
                0.5 * (release_distance(c, id, other) + desired_pair_distance(c, id, other));
            if distance(c, id, other) >= clear || !c.members[other].active {
                c.members[id].caution = None;
            }
        }
    }

    // 2. New conflicts (pairwise; cheap flat pre-filter first).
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
            let guard = guard_distance(c, i, j);
            let reach = guard + h * (a.speed + b.speed) + 1.0;
            if flat_distance(c, i, j) > 1.05 * reach {
                continue;
            }
            let distance = distance(c, i, j);
            // A member busy with another pair is re-paired only for an actual
            // violation of d_min (the nearer threat wins), never for a prediction.
            let conflict = if busy {
                distance <= d_min
            } else {
                distance <= guard || {
                    let (d, t) = cpa(c, i, j, h);
                    d <= guard && t > 0.0
                }
            };
            if conflict {
                for id in [i, j] {
                    if let Some(old) = partner(&c.members[id]) {
                        release_pair(c, id, old, now);
                    }
                }
                start_avoidance(c, i, j, distance, distance > d_min, now);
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
    c.members[holder].behaviour = Behaviour::CollisionAvoidance {
        other: yielder,
        yielding: false,
    };
    c.members[yielder].behaviour = Behaviour::CollisionAvoidance {
        other: holder,
        yielding: true,
    };
    let (m, _) = choose(c, yielder, holder, true);
    let target = command(c, yielder, m, now);
    c.emit(
        now,
        EventKind::Tc2Violated {
            holder,
            yielder,
            distance,
            predicted,
            retreat: target,
        },
    );
}
