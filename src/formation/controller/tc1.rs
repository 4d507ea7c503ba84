//! TC1 handling: the cooperative strategies CS1-CS5 with the once-per-slave
//! master wait (method section 5), and the speed-synchronisation method
//! (section 9).

use super::Controller;
use super::types::{Behaviour, EventKind, Strategy, Time, WaitReason};
use crate::formation::mission::Role;
use crate::formation::request::{CommandKind, MemberId, PlanOp};

/// Count TC1 violations and emit violation/restoration events (both methods).
fn track_violations(c: &mut Controller, now: Time) {
    let master_ok = c.members[c.master].usable();
    for id in 0..c.members.len() {
        let m = &c.members[id];
        if id == c.master || m.plan.role != Role::Slave || !m.usable() || !m.tc1_known || !master_ok
        {
            continue;
        }
        // Debounced: violated above epsilon, restored only below
        // restore_fraction * epsilon.
        let restore = c.mission.constraints.restore_fraction * m.plan.epsilon;
        let violated = if m.violated {
            m.error > restore
        } else {
            m.error > m.plan.epsilon
        };
        if violated == m.violated {
            continue;
        }
        let (error, epsilon) = (m.error, m.plan.epsilon);
        let m = &mut c.members[id];
        m.violated = violated;
        if violated {
            m.violations = m.violations.saturating_add(1);
            m.violated_since = Some(now);
            c.emit(
                now,
                EventKind::Tc1Violated {
                    slave: id,
                    error,
                    epsilon,
                },
            );
        } else {
            m.violated_since = None;
            c.emit(now, EventKind::Tc1Restored { slave: id });
        }
    }
}

/// Resume path following (from a wait or an avoidance) and report it.
pub(super) fn resume(c: &mut Controller, id: MemberId, now: Time) {
    let since = match c.members[id].behaviour {
        Behaviour::Waiting(
            WaitReason::MasterFor { since, .. }
            | WaitReason::SlaveAhead { since, .. }
            | WaitReason::WithMaster { since },
        ) => Some(since),
        Behaviour::CollisionAvoidance { .. } => Some(now),
        Behaviour::PathFollowing => None,
    };
    c.members[id].behaviour = Behaviour::PathFollowing;
    if !c.members[id].active || c.members[id].finished {
        return;
    }
    c.command_resume(id);
    c.emit(
        now,
        EventKind::Resumed {
            member: id,
            waited: since.map_or(0.0, |s| now - s),
        },
    );
}

/// End the master's wait: the master and every CS5 waiter resume.
pub(super) fn end_master_wait(c: &mut Controller, now: Time) {
    let master = c.master;
    if !matches!(
        c.members[master].behaviour,
        Behaviour::Waiting(WaitReason::MasterFor { .. })
    ) {
        return;
    }
    resume(c, master, now);
    for id in 0..c.members.len() {
        if matches!(
            c.members[id].behaviour,
            Behaviour::Waiting(WaitReason::WithMaster { .. })
        ) {
            resume(c, id, now);
        }
    }
}

fn within_resume(c: &Controller, id: MemberId) -> bool {
    let m = &c.members[id];
    m.tc1_known && m.error <= c.mission.constraints.resume_fraction * m.plan.epsilon
}

/// The stop-and-wait method: end the waits whose condition holds, then start the
/// waits the table of section 5 asks for. In effect the vehicle with the higher
/// progress waits.
pub(super) fn stop_and_wait(c: &mut Controller, now: Time) {
    track_violations(c, now);
    let master = c.master;
    let max_wait = c.mission.constraints.master_wait_max;

    // 1. Ends of waits.
    if let Behaviour::Waiting(WaitReason::MasterFor { slave, since, .. }) =
        c.members[master].behaviour
    {
        let s = &c.members[slave];
        let timed_out = now - since >= max_wait;
        let restored = s.usable() && within_resume(c, slave);
        let flipped = s.usable() && s.progress > c.members[master].progress;
        let gone = !s.active || s.finished;
        if timed_out && !(restored || flipped || gone) {
            c.emit(now, EventKind::MasterWaitTimeout { slave });
            if !c.members[slave].lagging
                && c.members[slave].master_waits_used
                    >= c.mission.constraints.master_waits_per_slave
            {
                c.members[slave].lagging = true;
                c.members[slave].violations = c.members[slave].violations.saturating_add(1);
                c.emit(now, EventKind::Lagging { slave });
            }
        }
        if timed_out || restored || flipped || gone {
            end_master_wait(c, now);
        }
    }
    let master_progress = c.members[master].progress;
    let master_finished = c.members[master].finished;
    for id in 0..c.members.len() {
        if let Behaviour::Waiting(WaitReason::SlaveAhead { .. }) = c.members[id].behaviour {
            let s = &c.members[id];
            let flipped = s.usable() && s.progress < master_progress;
            if within_resume(c, id) || flipped || master_finished || !c.members[master].usable() {
                resume(c, id, now);
            }
        }
        // A CS5 waiter whose master is no longer waiting (e.g. unwound by an
        // avoidance) must not stay parked.
        if matches!(
            c.members[id].behaviour,
            Behaviour::Waiting(WaitReason::WithMaster { .. })
        ) && !matches!(
            c.members[master].behaviour,
            Behaviour::Waiting(WaitReason::MasterFor { .. })
        ) {
            resume(c, id, now);
        }
    }

    // 2. New waits.
    if !c.members[master].usable() || master_finished {
        return;
    }
    for id in 0..c.members.len() {
        let s = &c.members[id];
        if id == master
            || s.plan.role != Role::Slave
            || !s.usable()
            || !s.tc1_known
            || s.finished
            || !s.violated
            || s.behaviour != Behaviour::PathFollowing
        {
            continue;
        }
        if matches!(
            c.members[master].behaviour,
            Behaviour::CollisionAvoidance { .. }
        ) {
            return;
        }
        let too_far = s.too_far;
        if s.progress > master_progress {
            // CS2 / CS3: the slave is ahead and waits, always.
            let strategy = if too_far {
                Strategy::Cs2
            } else {
                Strategy::Cs3
            };
            c.members[id].behaviour = Behaviour::Waiting(WaitReason::SlaveAhead {
                strategy,
                since: now,
            });
            c.command_wait(id);
            c.emit(
                now,
                EventKind::Strategy {
                    strategy,
                    waiting: id,
                    for_member: master,
                },
            );
        } else if s.progress < master_progress {
            if c.members[master].behaviour != Behaviour::PathFollowing {
                continue; // the master already waits for another slave
            }
            if c.members[id].master_waits_used >= c.mission.constraints.master_waits_per_slave {
                if !c.members[id].lagging {
                    c.members[id].lagging = true;
                    c.members[id].violations = c.members[id].violations.saturating_add(1);
                    c.emit(now, EventKind::Lagging { slave: id });
                }
                continue;
            }
            // CS1 / CS4: the master waits for this slave, once.
            let strategy = if too_far {
                Strategy::Cs1
            } else {
                Strategy::Cs4
            };
            c.members[id].master_waits_used += 1;
            c.members[master].behaviour = Behaviour::Waiting(WaitReason::MasterFor {
                slave: id,
                strategy,
                since: now,
            });
            c.command_wait(master);
            c.emit(
                now,
                EventKind::Strategy {
                    strategy,
                    waiting: master,
                    for_member: id,
                },
            );
            // CS5: every other slave that satisfies TC1 waits too.
            for other in 0..c.members.len() {
                let o = &c.members[other];
                if other == master
                    || other == id
                    || o.plan.role != Role::Slave
                    || !o.usable()
                    || o.finished
                    || o.violated
                    || o.behaviour != Behaviour::PathFollowing
                {
                    continue;
                }
                c.members[other].behaviour =
                    Behaviour::Waiting(WaitReason::WithMaster { since: now });
                c.command_wait(other);
                c.emit(
                    now,
                    EventKind::Strategy {
                        strategy: Strategy::Cs5,
                        waiting: other,
                        for_member: id,
                    },
                );
            }
        }
    }
}

/// The speed-synchronisation method: `u_i = u_0 (1 + k (s_master - s_i) / L)`
/// with `s / L` the fraction of its own path a vehicle has covered, clamped to the
/// speed limits; the remaining plan is re-sent only on a change above the
/// threshold and at most every `min_interval` seconds.
pub(super) fn speed_sync(c: &mut Controller, now: Time) {
    track_violations(c, now);
    let master = c.master;
    if !c.members[master].usable() {
        return;
    }
    let opts = c.mission.method.speed_sync;
    let lim = c.mission.speed_limits;
    let u0 = c.mission.speed;
    let m = &c.members[master];
    let s_master = m.arc / m.plan.path.length().max(f64::MIN_POSITIVE);
    for id in 0..c.members.len() {
        let m = &c.members[id];
        if id == master
            || !m.usable()
            || m.finished
            || m.behaviour != Behaviour::PathFollowing
            || m.path_plan().is_none()
        {
            continue;
        }
        let s_i = m.arc / m.plan.path.length().max(f64::MIN_POSITIVE);
        let mut u = (u0 * (1.0 + opts.gain * (s_master - s_i))).clamp(lim.min, lim.max);
        if u > u0 && (m.caution.is_some() || super::tc2::speed_up_closes(c, id, u)) {
            // Just released from a collision avoidance, or a faster plan would bring
            // it within the release distance of another vehicle: TC2 first.
            u = u0;
        }
        if (u - m.plan_speed).abs() > opts.speed_threshold
            && now - m.last_speed_send >= opts.min_interval
        {
            let from = m.next_wp;
            let spec = c.mission_spec(id, from, u);
            c.members[id].plan_speed = u;
            c.members[id].last_speed_send = now;
            let kind = CommandKind::SpeedChange { from_wp: from };
            c.send(id, PlanOp::Start, Some(spec), kind);
            c.emit(
                now,
                EventKind::SpeedChanged {
                    member: id,
                    speed: u,
                },
            );
        }
    }
}
