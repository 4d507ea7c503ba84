//! The field-like missions of `config/missions/field/` and the teams they are
//! flown with: mixed teams of the simulator's realistic preset (seeded per
//! vehicle, one shared current per run), all vehicles starting together at
//! DUNE's default position like the DUNE runs of issue 12.

use super::{Action, Knobs, Scenario, Scripted, Start, scenarios};
use imc_ros2::formation::mission::Mission;
use imc_ros2::geo::Wgs84;
use imc_ros2::sim::faults::SimFault;
use imc_ros2::sim::profile::{Realism, VehicleProfile};

const L_TWO: &str = include_str!("../../../../config/missions/field/l_two.yaml");
const STRAIGHT: &str = include_str!("../../../../config/missions/field/straight_master_stops.yaml");
const U_THREE: &str = include_str!("../../../../config/missions/field/u_three.yaml");

/// A scenario and the kind of vehicle each member is in the realistic preset.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The scenario.
    pub scenario: Scenario,
    /// Per member: true = a heavy (wide-turning) vehicle.
    pub heavy: Vec<bool>,
}

impl Case {
    /// The team of run `seed`: every member realistic, its own draws, one current.
    pub fn team(&self, seed: u64) -> Vec<VehicleProfile> {
        self.heavy
            .iter()
            .enumerate()
            .map(|(i, &heavy)| {
                VehicleProfile::Realistic(Realism {
                    heavy,
                    ..Realism::new(seed * 64 + i as u64, seed)
                })
            })
            .collect()
    }
}

fn mission(yaml: &str) -> Mission {
    // The field files are ours and parsed by a test; a broken one is a bug.
    Mission::from_yaml(yaml).unwrap_or_else(|e| panic!("field mission: {e}"))
}

/// DUNE's default simulator position, where every vehicle starts.
pub fn dune_default_start() -> Wgs84 {
    Wgs84::from_degrees(41.1850, -8.7062, 0.0)
}

fn field(
    name: &'static str,
    description: &'static str,
    m: Mission,
    script: Vec<Scripted>,
) -> Scenario {
    Scenario {
        name,
        description,
        mission: m,
        start: Start::PreparedAt(dune_default_start()),
        script,
        knobs: Knobs::default(),
        max_time: 600.0,
        setup: None,
    }
}

/// The three field-like missions with their teams.
pub fn field_cases() -> Vec<Case> {
    vec![
        Case {
            scenario: field("field_l_two", "L, slave heavy", mission(L_TWO), Vec::new()),
            heavy: vec![false, true],
        },
        Case {
            scenario: field(
                "field_straight_master_stops",
                "straight, master stopped 10-25 s",
                mission(STRAIGHT),
                vec![Scripted {
                    at: 10.0,
                    action: Action::Fault {
                        vehicle: 0,
                        fault: SimFault::Stop {
                            duration_s: Some(15.0),
                        },
                    },
                }],
            ),
            heavy: vec![false, false],
        },
        Case {
            scenario: field(
                "field_u_three",
                "U, lauv_3 heavy",
                mission(U_THREE),
                Vec::new(),
            ),
            heavy: vec![false, false, true],
        },
    ]
}

/// The TC2 (collision) scenarios, every member realistic: TC2 must hold d_min in
/// every method with imperfect vehicles too.
pub fn tc2_cases() -> Vec<Case> {
    scenarios::tc2_all()
        .into_iter()
        .map(|sc| Case {
            heavy: vec![false; sc.mission.team.len()],
            scenario: sc,
        })
        .collect()
}

/// The four reference missions of the method document, all members realistic
/// (none heavy), started from their lead-in points as in the ideal report.
pub fn reference_cases() -> Vec<Case> {
    [
        scenarios::slave_b_falls_behind(),
        scenarios::master_falls_behind(),
        scenarios::slave_catches_up(),
        scenarios::master_catches_up(),
    ]
    .into_iter()
    .map(|sc| Case {
        heavy: vec![false; sc.mission.team.len()],
        scenario: sc,
    })
    .collect()
}
