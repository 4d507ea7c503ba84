//! The scenarios: the four reference missions of the method document, the
//! "unsuccessful mission" sequence, a TC2 near-collision (with and without
//! prediction, and the family over cross currents and offsets), master error, slave error, master link loss, a detach
//! mid-mission, a lossy network and a 10-vehicle team.

use super::{Action, Knobs, Scenario, Scripted, Start};
use imc_ros2::formation::mission::{
    Constraints, Epsilon, MemberSpec, Method, MethodOptions, Mission, Role, SpeedLimits, Waypoint,
};
use imc_ros2::geo::Ned;
use imc_ros2::sim::faults::SimFault;

fn mission(yaml: &str) -> Mission {
    // The reference files are ours and parsed by a test; a broken one is a bug.
    Mission::from_yaml(yaml).unwrap_or_else(|e| panic!("reference mission: {e}"))
}

const SLAVE_B: &str = include_str!("../../../../config/missions/slave_b_falls_behind.yaml");
const MASTER_BEHIND: &str = include_str!("../../../../config/missions/master_falls_behind.yaml");
const CATCHES_UP: &str = include_str!("../../../../config/missions/slave_catches_up.yaml");
const MASTER_CATCHES_UP: &str = include_str!("../../../../config/missions/master_catches_up.yaml");

fn stop(vehicle: usize, at: f64, duration: f64) -> Scripted {
    Scripted {
        at,
        action: Action::Fault {
            vehicle,
            fault: SimFault::Stop {
                duration_s: Some(duration),
            },
        },
    }
}

fn error(vehicle: usize, at: f64) -> Scripted {
    Scripted {
        at,
        action: Action::Fault {
            vehicle,
            fault: SimFault::Error {
                entity: "Simulated Fault".into(),
                description: "scenario".into(),
                duration_s: None,
            },
        },
    }
}

fn base(name: &'static str, description: &'static str, m: Mission) -> Scenario {
    Scenario {
        name,
        description,
        mission: m,
        start: Start::Prepared,
        script: Vec::new(),
        knobs: Knobs::default(),
        max_time: 700.0,
        setup: None,
    }
}

/// Reference: slave B stopped 14 s in (for 60 s): CS1 + CS5, the master and A
/// wait 30 s, then go on; B is left behind (and finishes late).
pub fn slave_b_falls_behind() -> Scenario {
    Scenario {
        script: vec![stop(2, 14.0, 60.0)],
        ..base(
            "slave_b_falls_behind",
            "B stopped at 14 s for 60 s",
            mission(SLAVE_B),
        )
    }
}

/// Reference: master stopped at 2 s, restarted at 20 s: CS2, the slave waits.
pub fn master_falls_behind() -> Scenario {
    Scenario {
        script: vec![stop(0, 2.0, 18.0)],
        ..base(
            "master_falls_behind",
            "master stopped 2-20 s",
            mission(MASTER_BEHIND),
        )
    }
}

/// Reference: master stopped at 17 s, restarted at 45 s: CS3, the slave waits.
pub fn slave_catches_up() -> Scenario {
    Scenario {
        script: vec![stop(0, 17.0, 28.0)],
        ..base(
            "slave_catches_up",
            "master stopped 17-45 s",
            mission(CATCHES_UP),
        )
    }
}

/// Reference: nothing induced, but the slave starts 10 m west of and 1 m ahead of
/// its first waypoint (no prepare): CS3 then CS4 from path deviations early on,
/// then the formation holds.
pub fn master_catches_up() -> Scenario {
    Scenario {
        start: Start::Direct(vec![Ned::default(), Ned::new(1.0, -10.0, 0.0)]),
        ..base(
            "master_catches_up",
            "slave starts 10 m off its path",
            mission(MASTER_CATCHES_UP),
        )
    }
}

/// The thesis' unsuccessful mission: the master stops twice (10-40 s, 90-110 s);
/// both slaves wait each time - they must wait again the second time.
pub fn unsuccessful_mission() -> Scenario {
    Scenario {
        script: vec![stop(0, 10.0, 30.0), stop(0, 90.0, 20.0)],
        ..base(
            "unsuccessful_mission",
            "master stops twice",
            mission(SLAVE_B),
        )
    }
}

fn current(vehicle: usize, at: f64, east_mps: f64) -> Scripted {
    Scripted {
        at,
        action: Action::Fault {
            vehicle,
            fault: SimFault::Current {
                north_mps: 0.0,
                east_mps,
            },
        },
    }
}

/// The TC2 family: slaves A (`a_east`, -20) and B (`b_east`, -20); from `at` s
/// for `duration` s a cross current of `current_east` m/s (negative: west) acts
/// on B, pushing it towards (or past) A's line.
pub fn tc2_cross_current(
    a_east: f64,
    b_east: f64,
    current_east: f64,
    at: f64,
    duration: f64,
) -> Scenario {
    let mut m = mission(SLAVE_B);
    m.name = "tc2_cross_current".into();
    m.team[1].east = a_east;
    m.team[2].east = b_east;
    Scenario {
        script: vec![current(2, at, current_east), current(2, at + duration, 0.0)],
        ..base(
            "tc2_cross_current",
            "B pushed towards A's line by a cross current",
            m,
        )
    }
}

/// TC2: slaves A (10, -20) and B (-10, -20), 20 m apart; from 30 s to 120 s a
/// cross current of 0.8 m/s east pushes B about 20 m off its path, onto A's line,
/// and slows its progress, so B comes up behind A.
pub fn tc2_near_collision() -> Scenario {
    let mut s = tc2_cross_current(10.0, -10.0, 0.8, 30.0, 90.0);
    s.mission.name = "tc2_near_collision".into();
    s.renamed(
        "tc2_near_collision",
        "B pushed onto A's line by a current 30-120 s",
    )
}

/// Every TC2 scenario (the report and the TC2 tests run each in every method).
pub fn tc2_all() -> Vec<Scenario> {
    vec![tc2_near_collision(), tc2_predicted()]
}

/// The same near-collision with a 20 s prediction horizon (beyond the 15 s that
/// TC2 always looks ahead).
pub fn tc2_predicted() -> Scenario {
    let mut s = tc2_near_collision();
    s.name = "tc2_predicted";
    s.description = "as tc2_near_collision, 20 s CPA horizon";
    s.mission.method.prediction_horizon = 20.0;
    s
}

/// Master VehicleState ERROR at 30 s: abort, everyone stopped.
pub fn master_error() -> Scenario {
    Scenario {
        script: vec![error(0, 30.0)],
        ..base("master_error", "master ERROR at 30 s", mission(SLAVE_B))
    }
}

/// Slave B ERROR at 30 s: B out of the team and stopped; the mission goes on.
pub fn slave_error() -> Scenario {
    Scenario {
        script: vec![error(2, 30.0)],
        ..base("slave_error", "B ERROR at 30 s", mission(SLAVE_B))
    }
}

/// A 4 s link blip of A at 10 s (tolerated), then the master's link lost at 30 s
/// for 20 s: abort after the 10 s link timeout.
pub fn master_link_loss() -> Scenario {
    Scenario {
        script: vec![
            Scripted {
                at: 10.0,
                action: Action::LinkLoss {
                    vehicle: 1,
                    duration: 4.0,
                },
            },
            Scripted {
                at: 30.0,
                action: Action::LinkLoss {
                    vehicle: 0,
                    duration: 20.0,
                },
            },
        ],
        ..base(
            "master_link_loss",
            "A blip 10-14 s, master link lost at 30 s",
            mission(SLAVE_B),
        )
    }
}

/// B detached at 30 s, then stopped at 40 s: nobody waits for it; the mission
/// completes with the master and A.
pub fn detach_mid_mission() -> Scenario {
    Scenario {
        script: vec![
            Scripted {
                at: 30.0,
                action: Action::Detach(2),
            },
            stop(2, 40.0, 1000.0),
        ],
        ..base(
            "detach_mid_mission",
            "B detached at 30 s, stopped at 40 s",
            mission(SLAVE_B),
        )
    }
}

/// The master-falls-behind reference over a lossy network: 0.5 s observation
/// delay, 0.3 s command delay, 10 % of messages lost (the bridge re-sends).
pub fn lossy_network() -> Scenario {
    Scenario {
        knobs: Knobs {
            obs_delay: 0.5,
            cmd_delay: 0.3,
            drop: 0.1,
            seed: 7,
            ..Knobs::default()
        },
        ..master_falls_behind()
    }
    .renamed("lossy_network", "master_falls_behind, delays and 10 % loss")
}

impl Scenario {
    fn renamed(mut self, name: &'static str, description: &'static str) -> Self {
        self.name = name;
        self.description = description;
        self
    }
}

/// The 10-vehicle mission: a master and 9 slaves in two rows, heading north.
pub fn ten_vehicle_mission() -> Mission {
    let mut team = vec![MemberSpec {
        name: "lauv_1".into(),
        role: Role::Master,
        east: 0.0,
        north: 0.0,
    }];
    let offsets = [
        (-50.0, 0.0),
        (-25.0, 0.0),
        (25.0, 0.0),
        (50.0, 0.0),
        (-50.0, -30.0),
        (-25.0, -30.0),
        (0.0, -30.0),
        (25.0, -30.0),
        (50.0, -30.0),
    ];
    for (i, (east, north)) in offsets.into_iter().enumerate() {
        team.push(MemberSpec {
            name: format!("lauv_{}", i + 2),
            role: Role::Slave,
            east,
            north,
        });
    }
    Mission {
        name: "ten_vehicles".into(),
        team,
        waypoints: vec![
            Waypoint {
                lat: 41.185,
                lon: -8.7062,
            },
            Waypoint {
                lat: 41.186349,
                lon: -8.7062,
            },
            Waypoint {
                lat: 41.187698,
                lon: -8.7062,
            },
        ],
        speed: 1.0,
        depth: 0.0,
        speed_limits: SpeedLimits::default(),
        constraints: Constraints {
            epsilon: Epsilon::Percent(20.0),
            d_min: 5.0,
            master_wait_max: 30.0,
            master_waits_per_slave: 1,
            resume_fraction: 0.5,
            restore_fraction: 0.9,
            infeasible_violations: 5,
            infeasible_duration: 60.0,
            link_timeout: 10.0,
        },
        method: MethodOptions {
            kind: Method::StopAndWait,
            ..MethodOptions::default()
        },
    }
}

/// 10 vehicles; slave lauv_8 (member 7, 0 east 30 south) stopped 20-40 s.
pub fn ten_vehicles() -> Scenario {
    Scenario {
        script: vec![stop(7, 20.0, 20.0)],
        ..base(
            "ten_vehicles",
            "10 vehicles, member 7 stopped 20-40 s",
            ten_vehicle_mission(),
        )
    }
}

/// Every scenario, in report order.
pub fn all() -> Vec<Scenario> {
    vec![
        slave_b_falls_behind(),
        master_falls_behind(),
        slave_catches_up(),
        master_catches_up(),
        unsuccessful_mission(),
        tc2_near_collision(),
        tc2_predicted(),
        master_error(),
        slave_error(),
        master_link_loss(),
        detach_mid_mission(),
        lossy_network(),
        ten_vehicles(),
    ]
}
