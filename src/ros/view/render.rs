//! Pure rendering of the team view: a [`StatusSnapshot`] and the recent
//! [`ViewEvent`]s become lines of text no wider than the terminal.
//!
//! Everything shown comes from the network, so text fields are sanitised
//! (control characters, including ANSI escapes, become `?`) and every line is
//! cut to the requested width.

use std::fmt::Write as _;

use crate::ros::msg::{FormationEvent, FormationMember, FormationStatus};
use crate::ros::std_types::Time;

/// How many recent events the view keeps and shows.
pub const MAX_EVENTS: usize = 8;

/// Longest name or text shown for one field (longer ones are cut).
const MAX_FIELD: usize = 200;

/// What the view knows about the coordinator's status at one instant.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StatusSnapshot {
    /// The last status received (None: nothing heard yet).
    pub status: Option<FormationStatus>,
    /// Seconds since that status arrived (None: unknown).
    pub age_s: Option<f64>,
}

/// One event for the view (a `FormationEvent` with its time in seconds).
#[derive(Debug, Clone, PartialEq)]
pub struct ViewEvent {
    /// Time of the event, s since the Unix epoch (header stamp).
    pub time_s: f64,
    /// `FormationEvent` kind.
    pub kind: u8,
    /// Vehicles concerned.
    pub vehicles: Vec<String>,
    /// Description.
    pub text: String,
}

impl From<&FormationEvent> for ViewEvent {
    fn from(e: &FormationEvent) -> ViewEvent {
        ViewEvent {
            time_s: stamp_s(&e.header.stamp),
            kind: e.kind,
            vehicles: e.vehicles.clone(),
            text: e.text.clone(),
        }
    }
}

/// A ROS time as seconds since the epoch.
pub fn stamp_s(t: &Time) -> f64 {
    f64::from(t.sec) + f64::from(t.nanosec) * 1e-9
}

/// Name of a `FormationStatus` phase.
pub fn phase_name(phase: u8) -> &'static str {
    match phase {
        FormationStatus::PHASE_IDLE => "IDLE",
        FormationStatus::PHASE_LOADED => "LOADED",
        FormationStatus::PHASE_PREPARING => "PREPARING",
        FormationStatus::PHASE_PREPARED => "PREPARED",
        FormationStatus::PHASE_RUNNING => "RUNNING",
        FormationStatus::PHASE_DONE => "DONE",
        FormationStatus::PHASE_ABORTED => "ABORTED",
        _ => "UNKNOWN",
    }
}

/// Name of a `FormationMember` behaviour.
pub fn behaviour_name(b: u8) -> &'static str {
    match b {
        FormationMember::BEHAVIOUR_IDLE => "idle",
        FormationMember::BEHAVIOUR_PATH_FOLLOWING => "path following",
        FormationMember::BEHAVIOUR_FORMATION_PRESERVATION => "waiting",
        FormationMember::BEHAVIOUR_COLLISION_AVOIDANCE => "avoiding",
        FormationMember::BEHAVIOUR_DONE => "done",
        _ => "unknown",
    }
}

/// Name of a `FormationEvent` kind.
pub fn event_kind_name(kind: u8) -> &'static str {
    match kind {
        FormationEvent::CONSTRAINT_VIOLATION => "TC1",
        FormationEvent::STRATEGY_CS1 => "CS1",
        FormationEvent::STRATEGY_CS2 => "CS2",
        FormationEvent::STRATEGY_CS3 => "CS3",
        FormationEvent::STRATEGY_CS4 => "CS4",
        FormationEvent::STRATEGY_CS5 => "CS5",
        FormationEvent::STRATEGY_TC2 => "TC2",
        FormationEvent::RESUME => "RESUME",
        FormationEvent::PHASE_CHANGE => "PHASE",
        FormationEvent::FAULT => "FAULT",
        FormationEvent::INFEASIBLE => "INFEASIBLE",
        FormationEvent::LAGGING => "LAGGING",
        FormationEvent::COORDINATOR_LOST => "COORD_LOST",
        FormationEvent::INFO => "INFO",
        FormationEvent::GEOFENCE_BREACH => "FENCE",
        _ => "?",
    }
}

/// Text from the network made safe for a terminal: control characters
/// (ESC included) become `?`, at most [`MAX_FIELD`] characters.
fn clean(s: &str) -> String {
    s.chars()
        .take(MAX_FIELD)
        .map(|c| if c.is_control() { '?' } else { c })
        .collect()
}

/// `s` cut to `width` characters.
fn cut(s: &str, width: usize) -> String {
    s.chars().take(width).collect()
}

/// A percentage, or `-` when unknown (negative or not finite).
fn percent(p: f32) -> String {
    if p.is_finite() && p >= 0.0 {
        format!("{p:.1}%")
    } else {
        "-".into()
    }
}

/// Metres with one decimal, or `-` when not finite.
fn metres(m: f64) -> String {
    if m.is_finite() {
        format!("{m:.1}")
    } else {
        "-".into()
    }
}

/// A duration in seconds as `M:SS` (`H:MM:SS` from an hour), `-` when unknown.
fn duration(s: f64) -> String {
    if !s.is_finite() || s < 0.0 {
        return "-".into();
    }
    // Saturating float-to-int cast: huge ETAs stay huge, never wrap.
    let total = s.round() as u64;
    let (h, m, sec) = (total / 3600, (total / 60) % 60, total % 60);
    if h > 0 {
        format!("{h}:{m:02}:{sec:02}")
    } else {
        format!("{m}:{sec:02}")
    }
}

/// Time of day (UTC) of an epoch time, `HH:MM:SS.s`.
fn time_of_day(t: f64) -> String {
    if !t.is_finite() || t < 0.0 {
        return "--:--:--".into();
    }
    let day = t % 86_400.0;
    let whole = day.floor() as u64;
    let tenths = ((day - day.floor()) * 10.0).floor() as u64 % 10;
    format!(
        "{:02}:{:02}:{:02}.{tenths}",
        whole / 3600,
        (whole / 60) % 60,
        whole % 60
    )
}

/// The TC1 error in units of epsilon (`0.4 eps`), `-` when epsilon is not
/// positive (the master).
fn error_vs_epsilon(m: &FormationMember) -> String {
    if m.epsilon.is_finite() && m.epsilon > 0.0 && m.error.is_finite() {
        let ratio = m.error / m.epsilon;
        let mark = if ratio > 1.0 { " !" } else { "" };
        format!("{ratio:.1} eps{mark}")
    } else {
        "-".into()
    }
}

/// Renders the view: header (phase, mission, team progress and ETA), one row
/// per member, then the last [`MAX_EVENTS`] events (oldest first). Every line
/// is at most `width` characters (a `width` of 0 is treated as 1).
pub fn render(snapshot: &StatusSnapshot, events: &[ViewEvent], width: usize) -> String {
    let width = width.max(1);
    let mut lines: Vec<String> = Vec::new();
    match &snapshot.status {
        None => lines.push("waiting for /formation/status...".into()),
        Some(s) => {
            let age = match snapshot.age_s {
                Some(a) if a.is_finite() && a >= 0.0 => format!("  (status {a:.1} s old)"),
                _ => String::new(),
            };
            lines.push(format!(
                "formation  phase {}  mission {}{age}",
                phase_name(s.phase),
                if s.mission_id.is_empty() {
                    "-".to_string()
                } else {
                    clean(&s.mission_id)
                }
            ));
            lines.push(format!(
                "team progress {}  ETA {}",
                percent(s.team_progress),
                duration(s.team_eta)
            ));
            lines.push(String::new());
            lines.push(format!(
                "{:<12} {:<6} {:<15} {:>7} {:>9} {:>8} {:>10} {:>4}",
                "member", "role", "behaviour", "prog", "d_master", "desired", "error", "link"
            ));
            for m in &s.members {
                let role = match m.role {
                    FormationMember::ROLE_MASTER => "master",
                    FormationMember::ROLE_SLAVE => "slave",
                    _ => "?",
                };
                lines.push(format!(
                    "{:<12} {:<6} {:<15} {:>7} {:>9} {:>8} {:>10} {:>4}",
                    clean(&m.name),
                    role,
                    behaviour_name(m.behaviour),
                    percent(m.progress),
                    metres(m.distance_to_master),
                    metres(m.desired_distance),
                    error_vs_epsilon(m),
                    if m.link_ok { "ok" } else { "DOWN" }
                ));
            }
            if s.members.is_empty() {
                lines.push("(no members)".into());
            }
        }
    }
    lines.push(String::new());
    lines.push("last events:".into());
    if events.is_empty() {
        lines.push("  (none)".into());
    }
    let skip = events.len().saturating_sub(MAX_EVENTS);
    for e in events.iter().skip(skip) {
        let mut line = format!(
            "  {} {:<10}",
            time_of_day(e.time_s),
            event_kind_name(e.kind)
        );
        if !e.vehicles.is_empty() {
            let names: Vec<String> = e.vehicles.iter().take(10).map(|v| clean(v)).collect();
            let _ = write!(line, " [{}]", names.join(","));
        }
        let _ = write!(line, " {}", clean(&e.text));
        lines.push(line);
    }
    let mut out = String::new();
    for l in lines {
        out.push_str(&cut(&l, width));
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn member(name: &str, role: u8, error: f64, epsilon: f64, link_ok: bool) -> FormationMember {
        FormationMember {
            name: name.into(),
            role,
            behaviour: FormationMember::BEHAVIOUR_PATH_FOLLOWING,
            progress: 42.5,
            distance_to_master: 28.3,
            desired_distance: 28.28,
            error,
            epsilon,
            link_ok,
        }
    }

    fn status() -> FormationStatus {
        FormationStatus {
            phase: FormationStatus::PHASE_RUNNING,
            mission_id: "demo".into(),
            members: vec![
                member("lauv_1", FormationMember::ROLE_MASTER, 0.0, 0.0, true),
                member("lauv_2", FormationMember::ROLE_SLAVE, 2.0, 5.0, true),
                member("lauv_3", FormationMember::ROLE_SLAVE, 7.5, 5.0, false),
            ],
            team_progress: 40.0,
            team_eta: 125.0,
            ..FormationStatus::default()
        }
    }

    fn event(t: f64, kind: u8, text: &str) -> ViewEvent {
        ViewEvent {
            time_s: t,
            kind,
            vehicles: vec!["lauv_2".into()],
            text: text.into(),
        }
    }

    #[test]
    fn without_status_it_says_it_is_waiting() {
        let out = render(&StatusSnapshot::default(), &[], 80);
        assert!(out.starts_with("waiting for /formation/status..."));
        assert!(out.contains("(none)"));
    }

    #[test]
    fn running_team_shows_phase_members_and_errors_in_epsilon() {
        let snap = StatusSnapshot {
            status: Some(status()),
            age_s: Some(0.25),
        };
        let out = render(&snap, &[], 120);
        assert!(out.contains("phase RUNNING"), "{out}");
        assert!(out.contains("mission demo"));
        assert!(out.contains("team progress 40.0%"));
        assert!(out.contains("ETA 2:05"));
        let row2 = out.lines().find(|l| l.starts_with("lauv_2")).unwrap();
        assert!(row2.contains("slave"));
        assert!(row2.contains("0.4 eps"), "{row2}");
        assert!(row2.contains("ok"));
        let row3 = out.lines().find(|l| l.starts_with("lauv_3")).unwrap();
        assert!(row3.contains("1.5 eps !"), "{row3}");
        assert!(row3.contains("DOWN"));
        let row1 = out.lines().find(|l| l.starts_with("lauv_1")).unwrap();
        assert!(row1.contains("master"));
        assert!(row1.contains("42.5%"));
        assert!(row1.contains("28.3"));
    }

    #[test]
    fn unknown_values_show_as_dashes() {
        let mut s = status();
        s.team_progress = -1.0;
        s.team_eta = f64::NAN;
        s.phase = 99;
        s.members[1].progress = f32::NAN;
        let out = render(
            &StatusSnapshot {
                status: Some(s),
                age_s: None,
            },
            &[],
            120,
        );
        assert!(out.contains("phase UNKNOWN"));
        assert!(out.contains("team progress -  ETA -"), "{out}");
    }

    #[test]
    fn only_the_last_events_are_shown_oldest_first_with_times() {
        let base = 1_765_500_000.0; // 00:40:00 UTC
        let events: Vec<ViewEvent> = (0..12)
            .map(|i| event(base + f64::from(i), FormationEvent::INFO, &format!("e{i}")))
            .collect();
        let out = render(&StatusSnapshot::default(), &events, 120);
        let shown: Vec<&str> = out.lines().filter(|l| l.contains(" INFO ")).collect();
        assert_eq!(shown.len(), MAX_EVENTS);
        assert!(shown[0].ends_with(" e4"), "{}", shown[0]);
        assert!(shown[7].ends_with(" e11"));
        assert!(shown[0].contains("00:40:04.0"), "{}", shown[0]);
        assert!(shown[0].contains("[lauv_2]"));
    }

    #[test]
    fn lines_fit_the_width_and_escapes_are_neutralised() {
        let mut s = status();
        s.members[0].name = "\u{1b}[2Jevil".into();
        let ev = [event(0.0, FormationEvent::FAULT, "stop\u{1b}[H\nnow")];
        let snap = StatusSnapshot {
            status: Some(s),
            age_s: None,
        };
        for width in [0, 1, 10, 40] {
            let out = render(&snap, &ev, width);
            assert!(out.lines().all(|l| l.chars().count() <= width.max(1)));
        }
        let out = render(&snap, &ev, 200);
        assert!(!out.contains('\u{1b}'));
        assert!(out.contains("?[2Jevil"));
        assert!(out.contains("stop?[H?now"));
    }

    #[test]
    fn event_from_message_keeps_time_and_fields() {
        let mut m = FormationEvent {
            kind: FormationEvent::STRATEGY_CS1,
            vehicles: vec!["lauv_1".into()],
            text: "master waits".into(),
            ..FormationEvent::default()
        };
        m.header.stamp = Time {
            sec: 10,
            nanosec: 500_000_000,
        };
        let e = ViewEvent::from(&m);
        assert!((e.time_s - 10.5).abs() < 1e-9);
        assert_eq!(e.kind, FormationEvent::STRATEGY_CS1);
        assert_eq!(event_kind_name(e.kind), "CS1");
    }
}
