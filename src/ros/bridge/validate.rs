//! Validation of ROS plan requests before anything reaches a vehicle: every value
//! finite and in its IMC range, enumerations known, speeds and depths within the
//! configured [`Limits`], plans well formed (the checks DUNE's plan parser makes,
//! done here so a bad plan is refused with a reason and never sent).
//!
//! Pure: [`check_plan_control`] inspects a message and returns the first problem.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use crate::imc::plan_graph::{PlanGraphError, check_plan_graph};
use crate::ros::imc_mirror::RequestError;
use crate::ros::msg::{Goto, Loiter, Maneuver, PlanControl, PlanSpecification, StationKeeping};

use super::config::Limits;

type R = Result<(), RequestError>;

fn bad(field: &str, reason: impl Into<String>) -> R {
    Err(RequestError::Invalid {
        field: field.to_string(),
        reason: reason.into(),
    })
}

fn text(field: &str, s: &str, limits: &Limits) -> R {
    if s.len() > limits.max_text_len {
        return bad(field, format!("longer than {} bytes", limits.max_text_len));
    }
    if s.contains('\0') {
        return bad(field, "contains a NUL character");
    }
    Ok(())
}

fn id(field: &str, s: &str, limits: &Limits) -> R {
    if s.is_empty() {
        return bad(field, "must not be empty");
    }
    text(field, s, limits)
}

fn lat_lon(field: &str, lat: f64, lon: f64) -> R {
    if !lat.is_finite() || !(-FRAC_PI_2..=FRAC_PI_2).contains(&lat) {
        return bad(
            &format!("{field}lat"),
            format!("{lat} is not a latitude in radians [-pi/2, pi/2]"),
        );
    }
    if !lon.is_finite() || !(-PI..=PI).contains(&lon) {
        return bad(
            &format!("{field}lon"),
            format!("{lon} is not a longitude in radians [-pi, pi]"),
        );
    }
    Ok(())
}

fn z_ref(field: &str, z: f32, z_units: u8, limits: &Limits) -> R {
    if !z.is_finite() {
        return bad(&format!("{field}z"), "not finite");
    }
    if z_units <= Goto::Z_UNITS_HEIGHT && !limits.z_units.iter().any(|u| u.imc_value() == z_units) {
        let allowed: Vec<&str> = limits.z_units.iter().map(|u| u.name()).collect();
        return bad(
            &format!("{field}z_units"),
            format!(
                "{z_units} is not allowed for this vehicle (allowed: {})",
                allowed.join(", ")
            ),
        );
    }
    match z_units {
        Goto::Z_UNITS_NONE => Ok(()),
        Goto::Z_UNITS_DEPTH if (0.0..=limits.max_depth_m).contains(&z) => Ok(()),
        Goto::Z_UNITS_DEPTH => bad(
            &format!("{field}z"),
            format!("depth {z} m outside [0, {}] m", limits.max_depth_m),
        ),
        Goto::Z_UNITS_ALTITUDE if (0.0..=limits.max_altitude_m).contains(&z) => Ok(()),
        Goto::Z_UNITS_ALTITUDE => bad(
            &format!("{field}z"),
            format!("altitude {z} m outside [0, {}] m", limits.max_altitude_m),
        ),
        // A height above the ellipsoid: any finite value is a place; the vehicle
        // itself refuses what it cannot reach.
        Goto::Z_UNITS_HEIGHT => Ok(()),
        other => bad(&format!("{field}z_units"), format!("unknown value {other}")),
    }
}

fn speed(field: &str, speed: f32, units: u8, limits: &Limits) -> R {
    let (max, unit) = match units {
        Goto::SPEED_UNITS_METERS_PS => (limits.max_speed_mps, "m/s"),
        Goto::SPEED_UNITS_RPM => (limits.max_speed_rpm, "RPM"),
        Goto::SPEED_UNITS_PERCENTAGE => (limits.max_speed_percent, "%"),
        other => {
            return bad(
                &format!("{field}speed_units"),
                format!("unknown value {other}"),
            );
        }
    };
    if !speed.is_finite() || speed <= 0.0 || speed > max {
        return bad(
            &format!("{field}speed"),
            format!("{speed} {unit} outside (0, {max}] {unit}"),
        );
    }
    Ok(())
}

fn angle_or_dont_care(field: &str, a: f64) -> R {
    if a == -1.0 || (a.is_finite() && (0.0..=TAU).contains(&a)) {
        Ok(())
    } else {
        bad(
            field,
            format!("{a} is neither -1 (don't care) nor in [0, 2pi] rad"),
        )
    }
}

fn radius(field: &str, r: f32, min: f32, limits: &Limits) -> R {
    if !r.is_finite() || r < min || r > limits.max_radius_m {
        return bad(
            field,
            format!("{r} m outside [{min}, {}] m", limits.max_radius_m),
        );
    }
    Ok(())
}

fn goto(f: &str, m: &Goto, limits: &Limits) -> R {
    lat_lon(f, m.lat, m.lon)?;
    z_ref(f, m.z, m.z_units, limits)?;
    speed(f, m.speed, m.speed_units, limits)?;
    angle_or_dont_care(&format!("{f}roll"), m.roll)?;
    angle_or_dont_care(&format!("{f}pitch"), m.pitch)?;
    angle_or_dont_care(&format!("{f}yaw"), m.yaw)?;
    text(&format!("{f}custom"), &m.custom, limits)
}

fn loiter(f: &str, m: &Loiter, limits: &Limits) -> R {
    lat_lon(f, m.lat, m.lon)?;
    z_ref(f, m.z, m.z_units, limits)?;
    speed(f, m.speed, m.speed_units, limits)?;
    if m.r#type > Loiter::TYPE_HOVER {
        return bad(&format!("{f}type"), format!("unknown value {}", m.r#type));
    }
    if m.direction > Loiter::DIRECTION_IWINDCURR {
        return bad(
            &format!("{f}direction"),
            format!("unknown value {}", m.direction),
        );
    }
    radius(&format!("{f}radius"), m.radius, 1.0, limits)?;
    if matches!(m.r#type, Loiter::TYPE_RACETRACK | Loiter::TYPE_EIGHT) {
        radius(&format!("{f}length"), m.length, 1.0, limits)?;
    } else if !m.length.is_finite() {
        return bad(&format!("{f}length"), "not finite");
    }
    if !m.bearing.is_finite() || !(0.0..=TAU).contains(&m.bearing) {
        return bad(
            &format!("{f}bearing"),
            format!("{} outside [0, 2pi] rad", m.bearing),
        );
    }
    text(&format!("{f}custom"), &m.custom, limits)
}

fn station_keeping(f: &str, m: &StationKeeping, limits: &Limits) -> R {
    lat_lon(f, m.lat, m.lon)?;
    z_ref(f, m.z, m.z_units, limits)?;
    speed(f, m.speed, m.speed_units, limits)?;
    radius(&format!("{f}radius"), m.radius, 1.0, limits)?;
    text(&format!("{f}custom"), &m.custom, limits)
}

/// Checks one maneuver; `f` is the field path prefix.
pub fn check_maneuver(f: &str, m: &Maneuver, limits: &Limits) -> R {
    match m.maneuver_type {
        Maneuver::GOTO => goto(&format!("{f}goto_maneuver."), &m.goto_maneuver, limits),
        Maneuver::LOITER => loiter(&format!("{f}loiter."), &m.loiter, limits),
        Maneuver::STATION_KEEPING => {
            station_keeping(&format!("{f}station_keeping."), &m.station_keeping, limits)
        }
        value => Err(RequestError::UnknownManeuver {
            field: format!("{f}maneuver_type"),
            value,
        }),
    }
}

/// Checks a plan: maneuvers valid, ids unique, start and transitions name
/// existing maneuvers, every maneuver but the first is reachable.
pub fn check_plan(f: &str, p: &PlanSpecification, limits: &Limits) -> R {
    id(&format!("{f}plan_id"), &p.plan_id, limits)?;
    text(&format!("{f}description"), &p.description, limits)?;
    if p.maneuvers.is_empty() {
        return bad(
            &format!("{f}maneuvers"),
            "a plan needs at least one maneuver",
        );
    }
    if p.maneuvers.len() > limits.max_maneuvers {
        return bad(
            &format!("{f}maneuvers"),
            format!("more than {} maneuvers", limits.max_maneuvers),
        );
    }
    for (i, pm) in p.maneuvers.iter().enumerate() {
        let mf = format!("{f}maneuvers[{i}].");
        id(&format!("{mf}maneuver_id"), &pm.maneuver_id, limits)?;
        if matches!(pm.maneuver_id.as_str(), "_done_" | "_error_" | ".") {
            return bad(
                &format!("{mf}maneuver_id"),
                format!("{:?} is reserved", pm.maneuver_id),
            );
        }
        check_maneuver(&format!("{mf}data."), &pm.data, limits)?;
    }
    if p.transitions.len() > limits.max_maneuvers.saturating_mul(4) {
        return bad(&format!("{f}transitions"), "too many transitions");
    }
    for (i, t) in p.transitions.iter().enumerate() {
        text(
            &format!("{f}transitions[{i}].conditions"),
            &t.conditions,
            limits,
        )?;
    }
    // The structure, as the simulator (and DUNE's parser) checks it.
    let ids: Vec<&str> = p.maneuvers.iter().map(|m| m.maneuver_id.as_str()).collect();
    let edges: Vec<(&str, &str)> = p
        .transitions
        .iter()
        .map(|t| (t.source_man.as_str(), t.dest_man.as_str()))
        .collect();
    let id_at = |i: usize| ids.get(i).copied().unwrap_or("");
    let edge_at = |t: usize| edges.get(t).copied().unwrap_or(("", ""));
    match check_plan_graph(&ids, &p.start_man_id, &edges) {
        Ok(_) => {}
        Err(PlanGraphError::DuplicateManeuver(i)) => {
            return bad(
                &format!("{f}maneuvers[{i}].maneuver_id"),
                format!("{:?} appears twice", id_at(i)),
            );
        }
        Err(PlanGraphError::InvalidStart) => {
            return bad(
                &format!("{f}start_man_id"),
                format!("{:?} is not a maneuver of the plan", p.start_man_id),
            );
        }
        Err(PlanGraphError::UnknownSource(t)) => {
            return bad(
                &format!("{f}transitions[{t}].source_man"),
                format!("{:?} is not a maneuver of the plan", edge_at(t).0),
            );
        }
        Err(PlanGraphError::UnknownDestination(t)) => {
            return bad(
                &format!("{f}transitions[{t}].dest_man"),
                format!("{:?} is not a maneuver, _done_ or _error_", edge_at(t).1),
            );
        }
        Err(PlanGraphError::Unreachable(i)) => {
            return bad(
                &format!("{f}maneuvers[{i}].maneuver_id"),
                format!("{:?} has no incoming transition", id_at(i)),
            );
        }
    }
    Ok(())
}

/// Checks a PlanControl request (type must be REQUEST).
pub fn check_plan_control(pc: &PlanControl, limits: &Limits) -> R {
    if pc.r#type != PlanControl::TYPE_REQUEST {
        return bad("type", format!("{} is not TYPE_REQUEST (0)", pc.r#type));
    }
    let known_flags = PlanControl::FLG_CALIBRATE | PlanControl::FLG_IGNORE_ERRORS;
    if pc.flags & !known_flags != 0 {
        return bad(
            "flags",
            format!("unknown bits 0x{:04x}", pc.flags & !known_flags),
        );
    }
    text("plan_id", &pc.plan_id, limits)?;
    text("info", &pc.info, limits)?;
    let has_arg = !pc.plan_specification.is_empty() || !pc.maneuver.is_empty();
    match (pc.plan_specification.as_slice(), pc.maneuver.as_slice()) {
        ([], []) => {}
        ([ps], []) => check_plan("plan_specification[0].", ps, limits)?,
        ([], [m]) => check_maneuver("maneuver[0].", m, limits)?,
        _ => return Err(RequestError::TooManyArguments),
    }
    match pc.op {
        PlanControl::OP_START | PlanControl::OP_LOAD => id("plan_id", &pc.plan_id, limits),
        PlanControl::OP_STOP | PlanControl::OP_GET if has_arg => {
            bad("op", "STOP and GET take no argument")
        }
        PlanControl::OP_STOP | PlanControl::OP_GET => Ok(()),
        other => bad("op", format!("unknown value {other}")),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::ros::msg::{PlanManeuver, PlanTransition};

    fn goto_m() -> Maneuver {
        Maneuver::goto(Goto {
            lat: 0.7188,
            lon: -0.1519,
            z: 2.0,
            z_units: Goto::Z_UNITS_DEPTH,
            speed: 1.2,
            speed_units: Goto::SPEED_UNITS_METERS_PS,
            roll: -1.0,
            pitch: -1.0,
            yaw: -1.0,
            ..Default::default()
        })
    }

    fn plan() -> PlanSpecification {
        PlanSpecification {
            plan_id: "p".into(),
            start_man_id: "a".into(),
            maneuvers: vec![
                PlanManeuver {
                    maneuver_id: "a".into(),
                    data: goto_m(),
                },
                PlanManeuver {
                    maneuver_id: "b".into(),
                    data: goto_m(),
                },
            ],
            transitions: vec![PlanTransition {
                source_man: "a".into(),
                dest_man: "b".into(),
                conditions: "ManeuverIsDone".into(),
            }],
            ..Default::default()
        }
    }

    fn start(p: PlanSpecification) -> PlanControl {
        PlanControl {
            plan_id: "p".into(),
            plan_specification: vec![p],
            ..Default::default()
        }
    }

    fn field_of(r: R) -> String {
        match r {
            Err(RequestError::Invalid { field, .. })
            | Err(RequestError::UnknownManeuver { field, .. }) => field,
            other => format!("{other:?}"),
        }
    }

    #[test]
    fn a_good_plan_passes() {
        let l = Limits::default();
        check_plan_control(&start(plan()), &l).unwrap();
        let stop = PlanControl {
            op: PlanControl::OP_STOP,
            ..Default::default()
        };
        check_plan_control(&stop, &l).unwrap();
    }

    #[test]
    fn speeds_depths_and_positions_are_checked() {
        let l = Limits {
            max_speed_mps: 2.0,
            max_depth_m: 50.0,
            ..Default::default()
        };
        let with = |f: &dyn Fn(&mut Goto)| {
            let mut p = plan();
            f(&mut p.maneuvers[1].data.goto_maneuver);
            field_of(check_plan_control(&start(p), &l))
        };
        let g = "plan_specification[0].maneuvers[1].data.goto_maneuver.";
        assert_eq!(with(&|g| g.speed = 2.5), format!("{g}speed"));
        assert_eq!(with(&|g| g.speed = 0.0), format!("{g}speed"));
        assert_eq!(with(&|g| g.speed = f32::NAN), format!("{g}speed"));
        assert_eq!(with(&|g| g.speed_units = 7), format!("{g}speed_units"));
        assert_eq!(with(&|g| g.z = 60.0), format!("{g}z"));
        assert_eq!(with(&|g| g.z = -1.0), format!("{g}z"));
        assert_eq!(with(&|g| g.z_units = 9), format!("{g}z_units"));
        // Height above the ellipsoid escapes the depth limit: not allowed by default.
        assert_eq!(
            with(&|g| g.z_units = Goto::Z_UNITS_HEIGHT),
            format!("{g}z_units")
        );
        assert_eq!(with(&|g| g.lat = 41.0), format!("{g}lat"));
        assert_eq!(with(&|g| g.lon = f64::INFINITY), format!("{g}lon"));
        assert_eq!(with(&|g| g.yaw = 7.0), format!("{g}yaw"));
        assert_eq!(with(&|g| g.custom = "a\0b".into()), format!("{g}custom"));
        // RPM has its own limit.
        assert!(
            with(&|g| {
                g.speed_units = Goto::SPEED_UNITS_RPM;
                g.speed = 1500.0
            })
            .starts_with("Ok")
        );
    }

    #[test]
    fn plan_structure_is_checked() {
        let l = Limits::default();
        let check = |p: PlanSpecification| field_of(check_plan_control(&start(p), &l));
        let mut p = plan();
        p.start_man_id = "x".into();
        assert_eq!(check(p), "plan_specification[0].start_man_id");
        let mut p = plan();
        p.maneuvers[1].maneuver_id = "a".into();
        assert_eq!(check(p), "plan_specification[0].maneuvers[1].maneuver_id");
        let mut p = plan();
        p.transitions.clear();
        assert_eq!(check(p), "plan_specification[0].maneuvers[1].maneuver_id");
        let mut p = plan();
        p.transitions[0].dest_man = "nowhere".into();
        assert_eq!(check(p), "plan_specification[0].transitions[0].dest_man");
        let mut p = plan();
        p.maneuvers.clear();
        assert_eq!(check(p), "plan_specification[0].maneuvers");
        let mut p = plan();
        p.maneuvers[0].data.maneuver_type = 457;
        assert_eq!(
            check(p),
            "plan_specification[0].maneuvers[0].data.maneuver_type"
        );
    }

    #[test]
    fn request_fields_are_checked() {
        let l = Limits::default();
        let reply = PlanControl {
            r#type: PlanControl::TYPE_SUCCESS,
            ..start(plan())
        };
        assert_eq!(field_of(check_plan_control(&reply, &l)), "type");
        let op = PlanControl {
            op: 9,
            ..start(plan())
        };
        assert_eq!(field_of(check_plan_control(&op, &l)), "op");
        let flags = PlanControl {
            flags: 0x10,
            ..start(plan())
        };
        assert_eq!(field_of(check_plan_control(&flags, &l)), "flags");
        let no_id = PlanControl {
            plan_id: String::new(),
            ..start(plan())
        };
        assert_eq!(field_of(check_plan_control(&no_id, &l)), "plan_id");
        let both = PlanControl {
            maneuver: vec![goto_m()],
            ..start(plan())
        };
        assert_eq!(
            check_plan_control(&both, &l),
            Err(RequestError::TooManyArguments)
        );
        let stop_arg = PlanControl {
            op: PlanControl::OP_STOP,
            ..start(plan())
        };
        assert_eq!(field_of(check_plan_control(&stop_arg, &l)), "op");
    }

    #[test]
    fn loiter_and_station_keeping_are_checked() {
        let l = Limits::default();
        let mut lo = Loiter {
            lat: 0.7,
            lon: 0.1,
            speed: 1.0,
            radius: 20.0,
            r#type: Loiter::TYPE_CIRCULAR,
            ..Default::default()
        };
        check_maneuver("", &Maneuver::loiter(lo.clone()), &l).unwrap();
        lo.radius = 0.5;
        assert_eq!(
            field_of(check_maneuver("", &Maneuver::loiter(lo.clone()), &l)),
            "loiter.radius"
        );
        lo.radius = 20.0;
        lo.r#type = 5;
        assert_eq!(
            field_of(check_maneuver("", &Maneuver::loiter(lo), &l)),
            "loiter.type"
        );
        let sk = StationKeeping {
            lat: 0.7,
            lon: 0.1,
            speed: 1.0,
            radius: 0.0,
            ..Default::default()
        };
        assert_eq!(
            field_of(check_maneuver("", &Maneuver::station_keeping(sk), &l)),
            "station_keeping.radius"
        );
    }
}
