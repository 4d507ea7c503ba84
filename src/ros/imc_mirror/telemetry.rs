//! EstimatedState, VehicleState, PlanControlState (IMC -> ROS).

use crate::geo;
use crate::imc;
use crate::ros::msg;

use super::nav::wgs84_position;

impl From<&imc::EstimatedState> for msg::EstimatedState {
    /// Every IMC field as is, plus the absolute position computed with DUNE's
    /// displace from this message's own reference point.
    fn from(m: &imc::EstimatedState) -> Self {
        let abs: geo::Wgs84 = wgs84_position(m);
        msg::EstimatedState {
            header: Default::default(),
            lat: m.lat,
            lon: m.lon,
            height: m.height,
            x: m.x,
            y: m.y,
            z: m.z,
            phi: m.phi,
            theta: m.theta,
            psi: m.psi,
            u: m.u,
            v: m.v,
            w: m.w,
            vx: m.vx,
            vy: m.vy,
            vz: m.vz,
            p: m.p,
            q: m.q,
            r: m.r,
            depth: m.depth,
            alt: m.alt,
            latitude: abs.lat_deg(),
            longitude: abs.lon_deg(),
            absolute_height: abs.height,
        }
    }
}

impl From<&imc::VehicleState> for msg::VehicleState {
    fn from(m: &imc::VehicleState) -> Self {
        msg::VehicleState {
            header: Default::default(),
            op_mode: m.op_mode.into(),
            error_count: m.error_count,
            error_ents: m.error_ents.to_string_lossy().into_owned(),
            maneuver_type: m.maneuver_type,
            maneuver_stime: m.maneuver_stime,
            maneuver_eta: m.maneuver_eta,
            control_loops: m.control_loops.into(),
            flags: m.flags.into(),
            last_error: m.last_error.to_string_lossy().into_owned(),
            last_error_time: m.last_error_time,
        }
    }
}

impl From<&imc::PlanControlState> for msg::PlanControlState {
    fn from(m: &imc::PlanControlState) -> Self {
        msg::PlanControlState {
            header: Default::default(),
            state: m.state.into(),
            plan_id: m.plan_id.to_string_lossy().into_owned(),
            plan_eta: m.plan_eta,
            plan_progress: m.plan_progress,
            man_id: m.man_id.to_string_lossy().into_owned(),
            man_type: m.man_type,
            man_eta: m.man_eta,
            last_outcome: m.last_outcome.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vehicle_state_keeps_every_field() {
        let m = imc::VehicleState {
            op_mode: imc::VehicleStateOpMode::MANEUVER,
            error_count: 3,
            error_ents: "GPS, Depth".into(),
            maneuver_type: 450,
            maneuver_stime: 12.5,
            maneuver_eta: 30,
            control_loops: imc::CLoopsMask::PATH | imc::CLoopsMask::SPEED,
            flags: imc::VehicleStateFlags::MANEUVER_DONE,
            last_error: "x".into(),
            last_error_time: 11.0,
        };
        let r = msg::VehicleState::from(&m);
        assert_eq!(r.op_mode, msg::VehicleState::OP_MODE_MANEUVER);
        assert_eq!((r.error_count, r.error_ents.as_str()), (3, "GPS, Depth"));
        assert_eq!(
            (r.maneuver_type, r.maneuver_stime, r.maneuver_eta),
            (450, 12.5, 30)
        );
        assert_eq!(r.control_loops, 0x81);
        assert_eq!(r.flags, msg::VehicleState::VFLG_MANEUVER_DONE);
        assert_eq!((r.last_error.as_str(), r.last_error_time), ("x", 11.0));
    }

    #[test]
    fn plan_control_state_keeps_every_field() {
        let m = imc::PlanControlState {
            state: imc::PlanControlStateState::EXECUTING,
            plan_id: "p".into(),
            plan_eta: 99,
            plan_progress: 12.5,
            man_id: "wp1".into(),
            man_type: 450,
            man_eta: 65535,
            last_outcome: imc::PlanControlStateLastOutcome::FAILURE,
        };
        let r = msg::PlanControlState::from(&m);
        assert_eq!(r.state, msg::PlanControlState::STATE_EXECUTING);
        assert_eq!(
            (r.plan_id.as_str(), r.plan_eta, r.plan_progress),
            ("p", 99, 12.5)
        );
        assert_eq!(
            (r.man_id.as_str(), r.man_type, r.man_eta),
            ("wp1", 450, 65535)
        );
        assert_eq!(r.last_outcome, msg::PlanControlState::LPO_FAILURE);
    }

    #[test]
    fn estimated_state_position_is_dune_displace() {
        let m = imc::EstimatedState {
            lat: 41.185_f64.to_radians(),
            lon: (-8.706_f64).to_radians(),
            height: 2.0,
            x: 100.0,
            y: -50.0,
            z: 3.0,
            depth: 3.0,
            alt: -1.0,
            ..Default::default()
        };
        let r = msg::EstimatedState::from(&m);
        let want = geo::displace(
            geo::Wgs84::new(m.lat, m.lon, 2.0),
            geo::Ned::new(100.0, -50.0, 3.0),
        );
        assert_eq!(r.latitude, want.lat_deg());
        assert_eq!(r.longitude, want.lon_deg());
        assert_eq!(r.absolute_height, want.height);
        assert_eq!(
            (r.x, r.y, r.z, r.depth, r.alt),
            (100.0, -50.0, 3.0, 3.0, -1.0)
        );
        // About 100 m north, 50 m west of the reference.
        assert!((r.latitude - 41.185 - 100.0 / 111_000.0).abs() < 1e-4);
    }
}
