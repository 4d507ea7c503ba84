//! Shared rig for the controller tests: scripted observations on a virtual clock.
#![allow(dead_code, clippy::unwrap_used)]

use imc_ros2::formation::Controller;
use imc_ros2::formation::controller::{Event, EventKind, Input, LastOutcome, PlanState, Strategy};
use imc_ros2::formation::mission::Mission;
use imc_ros2::formation::request::{Command, CommandKind, MemberId, PlanOp};
use imc_ros2::geo::{Wgs84, destination};

pub fn load(name: &str) -> Mission {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("config/missions")
        .join(name);
    Mission::from_yaml(&std::fs::read_to_string(p).unwrap()).unwrap()
}

pub struct Rig {
    pub c: Controller,
    pub t: f64,
    pub commands: Vec<Command>,
    pub events: Vec<Event>,
    /// Course of the first leg, rad.
    pub course: f64,
}

impl Rig {
    /// Controller for `mission`, started at t = 0 (LOAD and START drained).
    pub fn started(mission: Mission) -> Rig {
        let mut r = Rig::with_starts(mission);
        r.commands.clear();
        r
    }

    /// Controller for `mission`, started at t = 0, with the STARTs kept in
    /// `commands` (the LOADs and the events dropped): for a rig that plays the
    /// vehicles and so must know which plan each was told to run.
    pub fn with_starts(mission: Mission) -> Rig {
        let course = {
            let w = &mission.waypoints;
            imc_ros2::geo::bearing(
                Wgs84::from_degrees(w[0].lat, w[0].lon, 0.0),
                Wgs84::from_degrees(w[1].lat, w[1].lon, 0.0),
            )
        };
        let mut c = Controller::new(mission, 0.0).unwrap();
        while c.poll_command().is_some() {}
        c.start(0.0).unwrap();
        let mut r = Rig {
            c,
            t: 0.0,
            commands: Vec::new(),
            events: Vec::new(),
            course,
        };
        r.drain();
        r.events.clear();
        r
    }

    pub fn drain(&mut self) {
        while let Some(c) = self.c.poll_command() {
            self.commands.push(c);
        }
        while let Some(e) = self.c.poll_event() {
            self.events.push(e);
        }
    }

    /// Point `along` metres along the member's first leg course from its first
    /// waypoint, moved `right` metres to the right of the course.
    pub fn on_path(&self, id: MemberId, along: f64, right: f64) -> Wgs84 {
        let a = self.c.member_path(id).unwrap().waypoints()[0];
        let p = destination(a, self.course, along);
        if right == 0.0 {
            p
        } else {
            destination(p, self.course + std::f64::consts::FRAC_PI_2, right)
        }
    }

    pub fn nav(&mut self, id: MemberId, p: Wgs84) {
        self.c.handle_input(
            Input::Navigation {
                member: id,
                position: p,
                speed: 1.0,
                course: self.course,
                psi: self.course,
                u: 1.0,
            },
            self.t,
        );
    }

    /// Feed one position per member (in team order, `None` = no observation),
    /// advance the clock by `dt` and tick.
    pub fn step(&mut self, dt: f64, positions: &[Option<Wgs84>]) {
        self.t += dt;
        for (id, p) in positions.iter().enumerate() {
            if let Some(p) = p {
                self.nav(id, *p);
            }
        }
        self.c.tick(self.t);
        self.drain();
    }

    /// Like [`Rig::step_along`], but member `silent` gives no observation (its
    /// link or its navigation is gone).
    pub fn step_along_silent(&mut self, dt: f64, along: &[f64], silent: MemberId) {
        let ps: Vec<_> = along
            .iter()
            .enumerate()
            .map(|(i, s)| (i != silent).then(|| self.on_path(i, *s, 0.0)))
            .collect();
        self.step(dt, &ps);
    }

    /// The bridge reports the member's link down (`up` false) or up again.
    pub fn link(&mut self, member: MemberId, up: bool) {
        self.input(Input::Link { member, up });
    }

    /// Members all placed at `along[i]` metres along their own paths.
    pub fn step_along(&mut self, dt: f64, along: &[f64]) {
        let ps: Vec<_> = along
            .iter()
            .enumerate()
            .map(|(i, s)| Some(self.on_path(i, *s, 0.0)))
            .collect();
        self.step(dt, &ps);
    }

    pub fn input(&mut self, input: Input<'_>) {
        self.c.handle_input(input, self.t);
        self.drain();
    }

    /// The member reports its current plan as completed.
    pub fn complete_current(&mut self, id: MemberId) {
        let plan = self.current_plan(id).unwrap();
        self.c.handle_input(plan_completed(id, &plan), self.t);
        self.drain();
    }

    /// Plan id of the last START sent to `id`.
    pub fn current_plan(&self, id: MemberId) -> Option<String> {
        self.commands
            .iter()
            .rev()
            .find(|c| c.member == id && c.op == PlanOp::Start)
            .map(|c| c.plan_id.clone())
    }

    pub fn strategies(&self) -> Vec<(Strategy, MemberId, MemberId)> {
        self.events
            .iter()
            .filter_map(|e| match e.kind {
                EventKind::Strategy {
                    strategy,
                    waiting,
                    for_member,
                } => Some((strategy, waiting, for_member)),
                _ => None,
            })
            .collect()
    }

    pub fn count(&self, f: impl Fn(&EventKind) -> bool) -> usize {
        self.events.iter().filter(|e| f(&e.kind)).count()
    }

    pub fn commands_to(&self, id: MemberId, kind: fn(&CommandKind) -> bool) -> Vec<&Command> {
        self.commands
            .iter()
            .filter(|c| c.member == id && kind(&c.kind))
            .collect()
    }

    pub fn clear(&mut self) {
        self.commands.clear();
        self.events.clear();
    }

    pub fn behaviour(&self, id: MemberId) -> imc_ros2::formation::controller::Behaviour {
        self.c.status().members[id].behaviour
    }
}

/// The member's report that plan `plan_id` ended well: READY, 100 %, SUCCESS.
pub fn plan_completed(member: MemberId, plan_id: &str) -> Input<'_> {
    Input::PlanControlState {
        member,
        state: PlanState::Ready,
        plan_id,
        plan_progress: 100.0,
        plan_eta: 0.0,
        last_outcome: LastOutcome::Success,
    }
}

pub fn is_wait(k: &CommandKind) -> bool {
    *k == CommandKind::Wait
}

pub fn is_resume(k: &CommandKind) -> bool {
    matches!(k, CommandKind::Resume { .. } | CommandKind::Mission)
}
