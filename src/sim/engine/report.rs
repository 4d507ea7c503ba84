//! Periodic and on-change output: EstimatedState, VehicleState, PlanControlState,
//! Heartbeat, Announce, PlanDB BOOT, EntityList replies.

use crate::imc::{
    Announce, CLoopsMask, EntityList, EntityListOp, EntityState, EntityStateState, EstimatedState,
    GpsFix, GpsFixType, GpsFixValidity, Header, Heartbeat, Message, Plaintext, PlanControlState,
    PlanDB, PlanDBOp, PlanDBType, SystemType, VehicleState, VehicleStateFlags, VehicleStateOpMode,
    addr,
};

use super::super::engine::OutputRates;
use super::SimVehicle;

/// Entity ids of the simulated vehicle: those of DUNE's lauv-simulator-1 (as its
/// EntityList REPORT gives them), so logs and filters look the same.
pub mod entity {
    /// The system itself.
    pub const DAEMON: u8 = 0;
    /// Navigation (EstimatedState).
    pub const NAVIGATION: u8 = 49;
    /// Plan database (PlanDB).
    pub const PLAN_DB: u8 = 50;
    /// Plan engine (PlanControl, PlanControlState).
    pub const PLAN_ENGINE: u8 = 51;
    /// Vehicle supervisor (VehicleState).
    pub const VEHICLE_SUPERVISOR: u8 = 71;
    /// Service announcer (Announce).
    pub const SERVICE_ANNOUNCER: u8 = 72;
    /// The GPS receiver (GpsFix), as in DUNE's lauv-simulator-1 logs (not in
    /// the daemon's EntityList REPORT of this simulator).
    pub const GPS: u8 = 59;
    /// DUNE sends Heartbeat with the "any" entity.
    pub const HEARTBEAT: u8 = 0xFF;
    /// `Label=id;...` as in an EntityList REPORT.
    pub const LIST: &str = "Daemon=0;Navigation=49;Plan Database=50;Plan Engine=51;Vehicle Supervisor=71;Service Announcer=72";
    /// Every entity id, for the periodic EntityState.
    pub const ALL: [u8; 6] = [
        DAEMON,
        NAVIGATION,
        PLAN_DB,
        PLAN_ENGINE,
        VEHICLE_SUPERVISOR,
        SERVICE_ANNOUNCER,
    ];
}

/// Answer to an EntityList QUERY.
pub(super) fn entity_list_reply(q: &EntityList) -> Option<EntityList> {
    (q.op == EntityListOp::QUERY).then(|| EntityList {
        op: EntityListOp::REPORT,
        list: entity::LIST.into(),
    })
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Ticker {
    period: f64,
    next: f64,
}

impl Ticker {
    fn new(hz: f64) -> Self {
        let period = if hz.is_finite() && hz > 0.0 {
            1.0 / hz
        } else {
            f64::INFINITY
        };
        Ticker {
            period,
            next: f64::INFINITY,
        }
    }

    fn due(&mut self, now: f64) -> bool {
        if now < self.next {
            return false;
        }
        // Never bursts after a long pause: schedule from now when behind.
        let next = self.next + self.period;
        self.next = if next > now { next } else { now + self.period };
        true
    }
}

/// What was last reported, for on-change reports.
#[derive(Debug, Clone)]
pub(super) struct Reporter {
    estate: Ticker,
    vstate: Ticker,
    pcs: Ticker,
    heartbeat: Ticker,
    entity_state: Ticker,
    announce: Ticker,
    gps_fix: Ticker,
    last_vstate: Option<VehicleState>,
    last_pcs: Option<PlanControlState>,
    done_flag: bool,
}

impl Reporter {
    pub(super) fn new(rates: &OutputRates) -> Self {
        let announce_hz = if rates.announce_period_s > 0.0 {
            1.0 / rates.announce_period_s
        } else {
            0.0
        };
        Reporter {
            estate: Ticker::new(rates.estimated_state_hz),
            vstate: Ticker::new(rates.vehicle_state_hz),
            pcs: Ticker::new(rates.plan_control_state_hz),
            heartbeat: Ticker::new(rates.heartbeat_hz),
            // DUNE's daemon reports every entity once a second.
            entity_state: Ticker::new(1.0),
            announce: Ticker::new(announce_hz),
            // DUNE's simulated GPS: one fix a second.
            gps_fix: Ticker::new(1.0),
            last_vstate: None,
            last_pcs: None,
            done_flag: false,
        }
    }

    pub(super) fn start(&mut self, now: f64) {
        for t in [
            &mut self.estate,
            &mut self.vstate,
            &mut self.pcs,
            &mut self.heartbeat,
            &mut self.entity_state,
            &mut self.announce,
            &mut self.gps_fix,
        ] {
            if t.period.is_finite() {
                t.next = now;
            }
        }
    }

    /// The next VehicleState carries MANEUVER_DONE.
    pub(super) fn maneuver_done(&mut self) {
        self.done_flag = true;
    }
}

impl SimVehicle {
    fn header(&self, src_ent: u8, now: f64) -> Header {
        Header {
            timestamp: now,
            src: self.cfg.imc_id,
            src_ent,
            dst: addr::NULL,
            dst_ent: crate::imc::ENTITY_ANY,
        }
    }

    pub(super) fn push_plan_db_boot(&mut self, now: f64) {
        let h = self.header(entity::PLAN_DB, now);
        for (t, arg) in [
            (PlanDBType::IN_PROGRESS, None),
            (PlanDBType::SUCCESS, Some(self.db.state(false))),
        ] {
            let m = PlanDB {
                r#type: t,
                op: PlanDBOp::BOOT,
                request_id: 0,
                plan_id: Plaintext::new(),
                arg: arg.map(|s| Box::new(Message::PlanDBState(s))),
                info: Plaintext::new(),
            };
            self.push(h, Message::PlanDB(m));
        }
    }

    fn estimated_state(&self) -> EstimatedState {
        let s = self.model.state();
        EstimatedState {
            lat: s.reference.lat,
            lon: s.reference.lon,
            height: s.reference.height as f32,
            x: s.ned.north as f32,
            y: s.ned.east as f32,
            z: s.ned.down as f32,
            psi: s.heading_rad as f32,
            u: s.u_mps as f32,
            vx: s.vx_mps as f32,
            vy: s.vy_mps as f32,
            r: s.r_rad_s as f32,
            depth: 0.0,
            // No altimeter reading on the surface: invalid.
            alt: -1.0,
            ..Default::default()
        }
    }

    /// The simulated receiver's fix at the current position: always valid (the
    /// model stays at the surface), with the constants of DUNE's simulated GPS
    /// in its logs (all validity bits, STANDALONE, 8 satellites, HDOP 0.9,
    /// horizontal accuracy 2 m).
    fn gps_fix(&self, now: f64) -> GpsFix {
        let s = self.model.state();
        let secs = now.max(0.0);
        let days = (secs / 86_400.0).floor();
        let (year, month, day) = crate::clock::civil_from_days(days as i64);
        GpsFix {
            validity: GpsFixValidity(0x01FF),
            r#type: GpsFixType::STANDALONE,
            utc_year: u16::try_from(year).unwrap_or(0),
            utc_month: u8::try_from(month).unwrap_or(0),
            utc_day: u8::try_from(day).unwrap_or(0),
            utc_time: (secs - days * 86_400.0) as f32,
            lat: s.position.lat,
            lon: s.position.lon,
            height: s.position.height as f32,
            satellites: 8,
            cog: s.vy_mps.atan2(s.vx_mps) as f32,
            sog: s.speed_over_ground_mps as f32,
            hdop: 0.9,
            vdop: 0.0,
            hacc: 2.0,
            vacc: 0.0,
        }
    }

    fn vehicle_state(&self, now: f64) -> VehicleState {
        let mode = self.op_mode_at(now);
        let run = self.exec.as_ref().and_then(|e| e.maneuver.as_ref());
        let (error_count, error_ents) = match &self.faults.error {
            Some((entity, _, _)) => (1, entity.as_str().into()),
            None => (0, Plaintext::new()),
        };
        let mut flags = VehicleStateFlags::empty();
        if self.report.done_flag {
            flags |= VehicleStateFlags::MANEUVER_DONE;
        }
        let maneuvering = mode == VehicleStateOpMode::MANEUVER;
        VehicleState {
            op_mode: mode,
            error_count,
            error_ents,
            maneuver_type: run
                .filter(|_| maneuvering)
                .map_or(0xFFFF, |r| r.spec.imc_id()),
            maneuver_stime: run.filter(|_| maneuvering).map_or(-1.0, |r| r.stime),
            maneuver_eta: if maneuvering {
                self.maneuver_eta(now)
            } else {
                u16::MAX
            },
            // What DUNE's LAUV reports while a Goto runs (1225).
            control_loops: if maneuvering {
                CLoopsMask::PATH
                    | CLoopsMask::DEPTH
                    | CLoopsMask::YAW
                    | CLoopsMask::SPEED
                    | CLoopsMask::TORQUE
            } else {
                CLoopsMask::NONE
            },
            flags,
            last_error: self.last_error.as_str().into(),
            last_error_time: self.last_error_time,
        }
    }

    fn plan_control_state(&self, now: f64) -> PlanControlState {
        let run = self
            .exec
            .as_ref()
            .and_then(|e| e.maneuver.as_ref().map(|r| (e, r)));
        let (man_id, man_type) = match run {
            Some((e, r)) => (
                e.plan
                    .maneuvers
                    .get(r.index)
                    .map(|m| m.id.as_str().into())
                    .unwrap_or_default(),
                r.spec.imc_id(),
            ),
            None => (Plaintext::new(), 0xFFFF),
        };
        // DUNE copies VehicleState.maneuver_eta: 65535 when unknown or idle.
        let man_eta = if run.is_some() {
            i32::from(self.maneuver_eta(now))
        } else {
            i32::from(u16::MAX)
        };
        PlanControlState {
            state: self.plan_state_at(now),
            plan_id: self.plan_id.clone(),
            plan_eta: self.pcs_eta,
            plan_progress: self.pcs_progress,
            man_id,
            man_type,
            man_eta,
            last_outcome: self.last_outcome,
        }
    }

    pub(super) fn plan_state_at(&self, now: f64) -> crate::imc::PlanControlStateState {
        use crate::imc::PlanControlStateState as S;
        match self.op_mode_at(now) {
            VehicleStateOpMode::BOOT | VehicleStateOpMode::ERROR => S::BLOCKED,
            _ => match &self.exec {
                Some(e) if e.maneuver.is_some() => S::EXECUTING,
                Some(_) => S::INITIALIZING,
                None => S::READY,
            },
        }
    }

    fn announce(&self) -> Announce {
        let p = self.model.state().position;
        Announce {
            sys_name: self.cfg.name.as_str().into(),
            sys_type: SystemType::UUV,
            owner: 0xFFFF,
            lat: p.lat,
            lon: p.lon,
            height: p.height as f32,
            services: self.cfg.services.as_str().into(),
        }
    }

    fn send_vehicle_state(&mut self, now: f64) {
        let vs = self.vehicle_state(now);
        self.report.done_flag = false;
        self.report.last_vstate = Some(vs.clone());
        let h = self.header(entity::VEHICLE_SUPERVISOR, now);
        self.push(h, Message::VehicleState(vs));
    }

    fn send_plan_control_state(&mut self, now: f64) {
        let pcs = self.plan_control_state(now);
        self.report.last_pcs = Some(pcs.clone());
        let h = self.header(entity::PLAN_ENGINE, now);
        self.push(h, Message::PlanControlState(pcs));
    }

    pub(super) fn report_periodic(&mut self, now: f64) {
        if self.report.estate.due(now) {
            let h = self.header(entity::NAVIGATION, now);
            let es = self.estimated_state();
            self.push(h, Message::EstimatedState(es));
        }
        if self.report.vstate.due(now) {
            self.send_vehicle_state(now);
        }
        if self.report.gps_fix.due(now) {
            let h = self.header(entity::GPS, now);
            let fix = self.gps_fix(now);
            self.push(h, Message::GpsFix(fix));
        }
        if self.report.pcs.due(now) {
            self.send_plan_control_state(now);
        }
        if self.report.heartbeat.due(now) {
            let h = self.header(entity::HEARTBEAT, now);
            self.push(h, Message::Heartbeat(Heartbeat {}));
        }
        if self.report.entity_state.due(now) {
            let booting = self.op_mode_at(now) == VehicleStateOpMode::BOOT;
            let (state, description) = if booting {
                (EntityStateState::BOOT, "booting")
            } else {
                (EntityStateState::NORMAL, "active")
            };
            for ent in entity::ALL {
                let h = self.header(ent, now);
                let m = EntityState {
                    state,
                    description: description.into(),
                    ..Default::default()
                };
                self.push(h, Message::EntityState(m));
            }
        }
        if self.report.announce.due(now) {
            let h = Header {
                dst: addr::ANNOUNCE,
                ..self.header(entity::SERVICE_ANNOUNCER, now)
            };
            let a = self.announce();
            self.push(h, Message::Announce(a));
        }
    }

    /// VehicleState on a change of mode, maneuver, ETA, errors or the done flag;
    /// PlanControlState on a change of state, plan, maneuver or outcome.
    pub(super) fn report_changes(&mut self, now: f64) {
        if self.started.is_none() {
            return;
        }
        let vs = self.vehicle_state(now);
        let changed = match &self.report.last_vstate {
            None => true,
            Some(last) => {
                last.op_mode != vs.op_mode
                    || last.maneuver_type != vs.maneuver_type
                    || last.maneuver_stime != vs.maneuver_stime
                    || last.maneuver_eta != vs.maneuver_eta
                    || last.error_count != vs.error_count
                    || last.flags != vs.flags
            }
        };
        if changed {
            self.send_vehicle_state(now);
        }
        let pcs = self.plan_control_state(now);
        let changed = match &self.report.last_pcs {
            None => true,
            Some(last) => {
                last.state != pcs.state
                    || last.plan_id != pcs.plan_id
                    || last.man_id != pcs.man_id
                    || last.last_outcome != pcs.last_outcome
            }
        };
        if changed {
            self.send_plan_control_state(now);
        }
    }
}
