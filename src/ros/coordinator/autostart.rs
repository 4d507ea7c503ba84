//! The headless driver (`--autostart`): prepare once the team is heard from,
//! start once it is in formation, finish when the mission ends or the time limit
//! is reached. Pure: the node asks [`Autostart::poll`] every loop turn.

use crate::formation::controller::Phase;

use super::journal::Outcome;

/// Limits of the headless run, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutostartOptions {
    /// Give up when the team is not heard from (telemetry, bridges listening,
    /// LOAD acknowledged) within this long after the load.
    pub ready_timeout: f64,
    /// Give up when the team is not in formation this long after `prepare`.
    pub prepare_timeout: f64,
    /// Stop the whole run (abort the team) this long after the load.
    pub time_limit: Option<f64>,
}

impl Default for AutostartOptions {
    fn default() -> Self {
        AutostartOptions {
            ready_timeout: 60.0,
            prepare_timeout: 300.0,
            time_limit: None,
        }
    }
}

/// What the node should do now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AutoAction {
    /// Nothing.
    Wait,
    /// Call prepare.
    Prepare,
    /// Call start.
    Start,
    /// The run is over: abort the team first when `abort`, then write the summary
    /// and exit with `outcome`.
    Finish {
        /// How it ended.
        outcome: Outcome,
        /// The team is still moving: abort it before exiting.
        abort: bool,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    WaitTeam,
    Preparing { since: f64 },
    Running,
    Finished,
}

/// The headless driver. See the module documentation.
#[derive(Debug, Clone)]
pub struct Autostart {
    opts: AutostartOptions,
    t0: f64,
    stage: Stage,
}

impl Autostart {
    /// A driver for a mission loaded at `t0`.
    pub fn new(opts: AutostartOptions, t0: f64) -> Autostart {
        Autostart {
            opts,
            t0,
            stage: Stage::WaitTeam,
        }
    }

    /// The run has finished (a `Finish` was returned).
    pub fn finished(&self) -> bool {
        self.stage == Stage::Finished
    }

    /// Next action at `now`, given the mission phase and whether the team is
    /// ready (heard from) for prepare.
    pub fn poll(&mut self, now: f64, phase: Phase, team_ready: bool) -> AutoAction {
        if self.stage == Stage::Finished {
            return AutoAction::Wait;
        }
        let finish = |s: &mut Self, outcome, abort| {
            s.stage = Stage::Finished;
            AutoAction::Finish { outcome, abort }
        };
        match phase {
            Phase::Done => return finish(self, Outcome::Done, false),
            Phase::Aborted => return finish(self, Outcome::Aborted, false),
            _ => {}
        }
        if self.opts.time_limit.is_some_and(|l| now - self.t0 > l) {
            let moving = matches!(phase, Phase::Preparing | Phase::Ready | Phase::Running);
            return finish(self, Outcome::TimeLimit, moving);
        }
        match self.stage {
            Stage::WaitTeam => {
                if phase == Phase::Loaded && team_ready {
                    self.stage = Stage::Preparing { since: now };
                    AutoAction::Prepare
                } else if now - self.t0 > self.opts.ready_timeout {
                    finish(self, Outcome::NotReady, false)
                } else {
                    AutoAction::Wait
                }
            }
            Stage::Preparing { since } => {
                if phase == Phase::Ready {
                    self.stage = Stage::Running;
                    AutoAction::Start
                } else if now - since > self.opts.prepare_timeout {
                    finish(self, Outcome::NotReady, true)
                } else {
                    AutoAction::Wait
                }
            }
            Stage::Running | Stage::Finished => AutoAction::Wait,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts() -> AutostartOptions {
        AutostartOptions {
            ready_timeout: 10.0,
            prepare_timeout: 20.0,
            time_limit: Some(100.0),
        }
    }

    #[test]
    fn prepares_when_ready_then_starts_then_finishes() {
        let mut a = Autostart::new(opts(), 0.0);
        assert_eq!(a.poll(1.0, Phase::Loaded, false), AutoAction::Wait);
        assert_eq!(a.poll(2.0, Phase::Loaded, true), AutoAction::Prepare);
        assert_eq!(a.poll(3.0, Phase::Preparing, true), AutoAction::Wait);
        assert_eq!(a.poll(4.0, Phase::Ready, true), AutoAction::Start);
        assert_eq!(a.poll(5.0, Phase::Running, true), AutoAction::Wait);
        assert_eq!(
            a.poll(50.0, Phase::Done, true),
            AutoAction::Finish {
                outcome: Outcome::Done,
                abort: false
            }
        );
        assert!(a.finished());
        assert_eq!(a.poll(51.0, Phase::Done, true), AutoAction::Wait);
    }

    #[test]
    fn timeouts_and_aborts_end_the_run() {
        let mut a = Autostart::new(opts(), 0.0);
        assert_eq!(
            a.poll(11.0, Phase::Loaded, false),
            AutoAction::Finish {
                outcome: Outcome::NotReady,
                abort: false
            }
        );
        let mut a = Autostart::new(opts(), 0.0);
        a.poll(1.0, Phase::Loaded, true);
        assert_eq!(
            a.poll(22.0, Phase::Preparing, true),
            AutoAction::Finish {
                outcome: Outcome::NotReady,
                abort: true
            }
        );
        let mut a = Autostart::new(opts(), 0.0);
        a.poll(1.0, Phase::Loaded, true);
        a.poll(2.0, Phase::Ready, true);
        assert_eq!(
            a.poll(101.0, Phase::Running, true),
            AutoAction::Finish {
                outcome: Outcome::TimeLimit,
                abort: true
            }
        );
        let mut a = Autostart::new(opts(), 0.0);
        assert_eq!(
            a.poll(1.0, Phase::Aborted, true),
            AutoAction::Finish {
                outcome: Outcome::Aborted,
                abort: false
            }
        );
    }
}
