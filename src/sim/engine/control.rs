//! PlanControl requests and plan execution (DUNE Plan.Engine behaviour, see
//! `docs/imc-protocol.md` section 5).

use crate::imc::{
    Header, Message, Plaintext, PlanControl, PlanControlFlags, PlanControlOp,
    PlanControlStateLastOutcome, PlanControlType, PlanDB, PlanDBOp, PlanDBType, PlanSpecification,
    VehicleStateOpMode, addr,
};

use super::super::model::Guidance;
use super::super::plan::{ManeuverSpec, Next, is_maneuver, parse_plan, single_maneuver_plan};
use super::super::progress::{Progress, TimeProfile};
use super::report::entity;
use super::{Execution, ManeuverRun, RequestRef, SimVehicle};

/// Largest ETA a VehicleState can carry before "unknown" (65535).
const ETA_MAX: f64 = 65534.0;

impl SimVehicle {
    pub(super) fn handle_plan_control(&mut self, pc: &PlanControl, h: &Header, now: f64) {
        if pc.r#type != PlanControlType::REQUEST {
            return;
        }
        self.last_request = Some(RequestRef {
            op: pc.op,
            request_id: pc.request_id,
            plan_id: pc.plan_id.clone(),
            src: self.requester(h),
            src_ent: h.src_ent,
        });
        match pc.op {
            PlanControlOp::START => self.start_request(pc, now),
            PlanControlOp::LOAD => self.load_request(pc, now),
            PlanControlOp::STOP => self.stop_request(now),
            PlanControlOp::GET => match &self.exec {
                Some(e) => {
                    let arg = Message::PlanSpecification(e.plan.spec.clone());
                    let id = e.plan_id.clone();
                    self.reply(PlanControlType::SUCCESS, Some(id), Some(arg), "", now);
                }
                None => self.reply(
                    PlanControlType::FAILURE,
                    None,
                    None,
                    "no plan is running",
                    now,
                ),
            },
            _ => self.reply(
                PlanControlType::FAILURE,
                None,
                None,
                "unknown operation",
                now,
            ),
        }
    }

    /// The specification a START/LOAD refers to, or the FAILURE text.
    fn resolve(&self, pc: &PlanControl) -> Result<(PlanSpecification, bool), &'static str> {
        match pc.arg.as_deref() {
            Some(Message::PlanSpecification(spec)) => {
                Ok((spec.clone(), spec.plan_id == pc.plan_id))
            }
            Some(m) if is_maneuver(m) => Ok((
                single_maneuver_plan(&pc.plan_id.to_string_lossy(), m),
                false,
            )),
            Some(_) => Err("undefined maneuver or plan"),
            None if pc.plan_id.is_empty() => Err("undefined plan id"),
            None => self
                .db
                .get(&pc.plan_id)
                .cloned()
                .map(|s| (s, false))
                .ok_or("undefined plan"),
        }
    }

    /// Resolves and parses; on failure replies FAILURE and returns None.
    fn prepare(&mut self, pc: &PlanControl, calibrate: bool, now: f64) -> Option<Execution> {
        let (spec, store) = match self.resolve(pc) {
            Ok(s) => s,
            Err(why) => {
                self.reply(PlanControlType::FAILURE, None, None, why, now);
                return None;
            }
        };
        let plan = match parse_plan(&spec, self.cfg.max_depth_m) {
            Ok(p) => p,
            Err(e) => {
                self.reply(PlanControlType::FAILURE, None, None, &e.to_string(), now);
                return None;
            }
        };
        let sid = self.last_request.as_ref().map_or(addr::NULL, |r| r.src);
        let sname = self.systems.get(&sid).cloned().unwrap_or_default();
        // DUNE's Plan.DB stores a START's specification named like the request and
        // tells everyone (dst 0xFFFF).
        if store && let Some((info, is_new)) = self.db.set(spec.clone(), now, sid, &sname) {
            let h = Header {
                timestamp: now,
                src: self.cfg.imc_id,
                src_ent: entity::PLAN_DB,
                ..Header::default()
            };
            let note = PlanDB {
                r#type: PlanDBType::SUCCESS,
                op: PlanDBOp::SET,
                request_id: 0,
                plan_id: spec.plan_id.clone(),
                arg: Some(Box::new(Message::PlanDBInformation(info))),
                info: crate::sim::plandb::PlanDb::set_info(is_new).into(),
            };
            self.push(h, Message::PlanDB(note));
        }
        let calib_s = if calibrate {
            self.cfg.calibration_s.max(0.0)
        } else {
            0.0
        };
        let profile = TimeProfile::new(&plan, self.model.state().position, calib_s);
        Some(Execution {
            plan,
            plan_id: pc.plan_id.clone(),
            progress: Progress::new(profile),
            calibrating_until: calibrate.then_some(now + calib_s),
            ignore_errors: pc.flags.contains(PlanControlFlags::IGNORE_ERRORS),
            maneuver: None,
        })
    }

    fn start_request(&mut self, pc: &PlanControl, now: f64) {
        let mode = self.op_mode_at(now);
        let ignore = pc.flags.contains(PlanControlFlags::IGNORE_ERRORS);
        let blocked = match mode {
            VehicleStateOpMode::BOOT => Some("vehicle not ready: booting"),
            VehicleStateOpMode::ERROR if self.abort_error_until.is_some() || !ignore => {
                Some("vehicle in error mode")
            }
            _ => None,
        };
        if let Some(why) = blocked {
            self.reply(PlanControlType::FAILURE, None, None, why, now);
            return;
        }
        // Any running plan is stopped first; its outcome is a failure.
        if self.exec.is_some() {
            self.exec = None;
            self.last_outcome = PlanControlStateLastOutcome::FAILURE;
            self.model.set_command(Guidance::Idle);
        }
        let calibrate = pc.flags.contains(PlanControlFlags::CALIBRATE);
        let Some(exec) = self.prepare(pc, calibrate, now) else {
            return;
        };
        let stats = exec.progress.profile().statistics(&exec.plan);
        let start = exec.plan.start;
        self.plan_id = exec.plan_id.clone();
        self.exec = Some(exec);
        // DUNE restarts its speed controller on every START (even at cruise).
        self.model.restart_propulsion();
        self.reply(
            PlanControlType::SUCCESS,
            None,
            Some(Message::PlanStatistics(stats.clone())),
            "plan loaded",
            now,
        );
        self.report_changes(now);
        if !calibrate {
            let id = self.start_maneuver(start, now);
            self.report_changes(now);
            let info = format!("{id}: executing maneuver");
            self.reply(
                PlanControlType::SUCCESS,
                None,
                Some(Message::PlanStatistics(stats)),
                &info,
                now,
            );
        }
    }

    fn load_request(&mut self, pc: &PlanControl, now: f64) {
        if self.exec.is_some() {
            self.reply(
                PlanControlType::FAILURE,
                None,
                None,
                "cannot load plan now",
                now,
            );
            return;
        }
        if let Some(exec) = self.prepare(pc, false, now) {
            let stats = exec.progress.profile().statistics(&exec.plan);
            self.plan_id = exec.plan_id.clone();
            self.reply(
                PlanControlType::SUCCESS,
                None,
                Some(Message::PlanStatistics(stats)),
                "plan loaded",
                now,
            );
        }
    }

    fn stop_request(&mut self, now: f64) {
        match self.exec.take() {
            Some(e) => {
                self.model.set_command(Guidance::Idle);
                self.last_outcome = PlanControlStateLastOutcome::FAILURE;
                // DUNE's STOP reply carries the plan's statistics too.
                let stats = e.progress.profile().statistics(&e.plan);
                let arg = Some(Message::PlanStatistics(stats));
                self.reply(PlanControlType::SUCCESS, Some(e.plan_id), arg, "OK", now);
            }
            None => self.reply(
                PlanControlType::FAILURE,
                Some(Plaintext::new()),
                None,
                "no plan is running, request ignored",
                now,
            ),
        }
    }

    /// Starts maneuver `index` of the current execution; returns its id.
    fn start_maneuver(&mut self, index: usize, now: f64) -> String {
        let Some(exec) = self.exec.as_mut() else {
            return String::new();
        };
        let Some(m) = exec.plan.maneuvers.get(index) else {
            return String::new();
        };
        let guidance = match m.spec {
            ManeuverSpec::Goto {
                target, speed_mps, ..
            } => Guidance::Goto { target, speed_mps },
            ManeuverSpec::StationKeeping {
                center,
                radius_m,
                speed_mps,
                ..
            } => Guidance::StationKeeping {
                center,
                radius_m,
                speed_mps,
            },
            ManeuverSpec::Loiter {
                center,
                radius_m,
                speed_mps,
                clockwise,
                ..
            } => Guidance::Loiter {
                center,
                radius_m,
                speed_mps,
                clockwise,
            },
        };
        let id = m.id.clone();
        exec.calibrating_until = None;
        exec.maneuver = Some(ManeuverRun {
            index,
            spec: m.spec,
            stime: now,
            on_station_since: None,
        });
        self.model.set_command(guidance);
        id
    }

    /// Ends the execution with FAILURE `why` (reply reusing the last request).
    pub(super) fn fail_plan(&mut self, why: &str, now: f64) {
        if self.exec.take().is_some() {
            self.model.set_command(Guidance::Idle);
            self.reply(PlanControlType::FAILURE, None, None, why, now);
        }
    }

    fn complete_plan(&mut self, now: f64) {
        if self.exec.take().is_some() {
            self.model.set_command(Guidance::Idle);
            self.last_outcome = PlanControlStateLastOutcome::SUCCESS;
            self.reply(PlanControlType::SUCCESS, None, None, "plan completed", now);
        }
    }

    /// The running maneuver's ETA in seconds (65535 = unknown / forever).
    pub(super) fn maneuver_eta(&self, now: f64) -> u16 {
        let Some(run) = self.exec.as_ref().and_then(|e| e.maneuver.as_ref()) else {
            return u16::MAX;
        };
        let p = self.model.params();
        let speed = (run.spec.speed_mps() * self.faults.speed.map_or(1.0, |(f, _)| f))
            .clamp(p.min_speed_mps, p.max_speed_mps);
        let travel = self.model.distance_to_go() / speed;
        let eta = match run.spec.dwell_s() {
            None => return u16::MAX,
            Some(dwell) => match run.on_station_since {
                Some(t) => (dwell - (now - t)).max(0.0),
                None => travel + dwell,
            },
        };
        if eta.is_finite() {
            eta.ceil().clamp(0.0, ETA_MAX) as u16
        } else {
            u16::MAX
        }
    }

    /// Calibration end, maneuver completion, transitions, progress.
    pub(super) fn advance_execution(&mut self, now: f64) {
        let Some(exec) = self.exec.as_mut() else {
            return;
        };
        if let Some(until) = exec.calibrating_until {
            if now >= until {
                let start = exec.plan.start;
                self.start_maneuver(start, now);
            } else {
                self.pcs_progress = exec.progress.calibrating(until - now) as f32;
                self.pcs_eta = exec.progress.eta(f64::from(self.pcs_progress));
                return;
            }
        }
        let arrived = self.model.arrived();
        let Some(exec) = self.exec.as_mut() else {
            return;
        };
        let Some(run) = exec.maneuver.as_mut() else {
            return;
        };
        let elapsed = now - run.stime;
        let (done, timeout) = match run.spec {
            ManeuverSpec::Goto { timeout_s, .. } => (arrived, timeout_s),
            ManeuverSpec::StationKeeping { duration_s, .. }
            | ManeuverSpec::Loiter { duration_s, .. } => {
                if arrived && run.on_station_since.is_none() {
                    run.on_station_since = Some(now);
                }
                let dwell_over = duration_s > 0
                    && run
                        .on_station_since
                        .is_some_and(|t| now - t >= f64::from(duration_s));
                let timeout = match run.spec {
                    ManeuverSpec::Loiter { timeout_s, .. } => timeout_s,
                    _ => 0,
                };
                (dwell_over, timeout)
            }
        };
        let index = run.index;
        let id = exec
            .plan
            .maneuvers
            .get(index)
            .map(|m| m.id.clone())
            .unwrap_or_default();
        if !done && timeout > 0 && elapsed > f64::from(timeout) {
            self.fail_plan(&format!("{id}: maneuver timed out"), now);
            return;
        }
        if done {
            self.report.maneuver_done();
            let next = exec
                .plan
                .maneuvers
                .get(index)
                .map_or(Next::Done, |m| m.next);
            match next {
                Next::Maneuver(j) => {
                    self.report_changes(now);
                    self.start_maneuver(j, now);
                }
                Next::Done => self.complete_plan(now),
                Next::Error => {
                    self.last_outcome = PlanControlStateLastOutcome::FAILURE;
                    self.fail_plan(&format!("{id}: plan ended in error"), now);
                }
            }
            return;
        }
        let eta = self.maneuver_eta(now);
        if let Some(exec) = self.exec.as_mut() {
            let p = exec.progress.executing(index, eta);
            self.pcs_progress = p as f32;
            self.pcs_eta = exec.progress.eta(p);
        }
    }

    /// Sends a PlanControl reply reusing the last request's op and request id.
    /// DUNE: every reply resets progress to −1 and ETA to 0; FAILURE sets the last
    /// outcome to FAILURE.
    pub(super) fn reply(
        &mut self,
        r#type: PlanControlType,
        plan_id: Option<Plaintext>,
        arg: Option<Message>,
        info: &str,
        now: f64,
    ) {
        let Some(req) = self.last_request.clone() else {
            return;
        };
        if r#type == PlanControlType::FAILURE {
            self.last_outcome = PlanControlStateLastOutcome::FAILURE;
        }
        self.pcs_progress = -1.0;
        self.pcs_eta = 0;
        let pc = PlanControl {
            r#type,
            op: req.op,
            request_id: req.request_id,
            plan_id: plan_id.unwrap_or(req.plan_id),
            flags: Default::default(),
            arg: arg.map(Box::new),
            info: info.into(),
        };
        let h = Header {
            timestamp: now,
            src: self.cfg.imc_id,
            src_ent: entity::PLAN_ENGINE,
            dst: req.src,
            dst_ent: req.src_ent,
        };
        self.push(h, Message::PlanControl(pc));
    }
}
