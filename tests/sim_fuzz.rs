//! Arbitrary plans and requests never panic the engine; every addressed request gets
//! a reply, and the engine keeps running.
#![allow(clippy::unwrap_used)]

mod sim_support;

use imc_ros2::imc::{
    Goto, Loiter, LoiterType, Message, PlanControlOp, PlanControlType, PlanDB, PlanDBOp,
    PlanDBType, PlanManeuver, PlanSpecification, PlanTransition, SpeedUnits, StationKeeping,
};
use imc_ros2::sim::engine::{SimVehicle, SimVehicleConfig};
use proptest::prelude::*;
use sim_support::*;

fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (-0.001f64..0.001).prop_map(|d| d),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => -10.0f64..10.0,
    ]
}

fn maneuver_msg() -> impl Strategy<Value = Message> {
    let base = sim_support::origin();
    (
        0u8..5,
        coord(),
        coord(),
        -1.0f32..3.0,
        0u8..4,
        0u16..30,
        -5.0f32..60.0,
        0u8..5,
    )
        .prop_map(
            move |(kind, dlat, dlon, speed, units, duration, radius, ltype)| {
                let (lat, lon) = (base.lat + dlat, base.lon + dlon);
                let speed_units = SpeedUnits(units);
                match kind {
                    0 | 1 => Message::Goto(Goto {
                        lat,
                        lon,
                        speed,
                        speed_units,
                        timeout: duration,
                        ..Default::default()
                    }),
                    2 => Message::StationKeeping(StationKeeping {
                        lat,
                        lon,
                        speed,
                        speed_units,
                        duration,
                        radius,
                        ..Default::default()
                    }),
                    3 => Message::Loiter(Loiter {
                        lat,
                        lon,
                        speed,
                        speed_units,
                        duration,
                        radius,
                        r#type: LoiterType(ltype),
                        ..Default::default()
                    }),
                    _ => Message::Heartbeat(Default::default()),
                }
            },
        )
}

fn plan() -> impl Strategy<Value = PlanSpecification> {
    let ids = ["a", "b", "c", "_done_", "_error_", ""];
    (
        prop::collection::vec((0usize..3, prop::option::of(maneuver_msg())), 0..4),
        prop::collection::vec((0usize..6, 0usize..6), 0..6),
        0usize..6,
    )
        .prop_map(move |(mans, trans, start)| PlanSpecification {
            plan_id: "fuzz".into(),
            start_man_id: ids[start].into(),
            maneuvers: mans
                .into_iter()
                .map(|(i, m)| PlanManeuver {
                    maneuver_id: ids[i].into(),
                    data: m.map(Box::new),
                    ..Default::default()
                })
                .collect(),
            transitions: trans
                .into_iter()
                .map(|(s, d)| PlanTransition {
                    source_man: ids[s].into(),
                    dest_man: ids[d].into(),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_plans_never_panic_and_always_get_a_reply(
        plans in prop::collection::vec((plan(), 0u8..5, any::<u16>(), 0u16..4), 1..6),
    ) {
        let mut v = SimVehicle::new(SimVehicleConfig::new("fuzz", VEHICLE, origin()));
        let mut now = 1_700_000_000.0;
        for _ in 0..60 {
            now += 0.05;
            v.step(now);
        }
        v.drain_outputs();
        for (i, (spec, op, flags, via_db)) in plans.into_iter().enumerate() {
            let rid = i as u16;
            if via_db == 0 {
                let set = PlanDB { r#type: PlanDBType::REQUEST, op: PlanDBOp::SET, request_id: rid, plan_id: "fuzz".into(), arg: Some(Box::new(Message::PlanSpecification(spec.clone()))), info: "".into() };
                v.handle_packet(&packet_to(VEHICLE, set, now), now);
            }
            let arg = if via_db == 0 { None } else { Some(Message::PlanSpecification(spec)) };
            let mut pc = request(PlanControlOp(op), rid, "fuzz", arg);
            pc.flags = imc_ros2::imc::PlanControlFlags(flags);
            v.handle_packet(&packet_to(VEHICLE, pc, now), now);
            let out = v.drain_outputs();
            let n = replies(&out).iter().filter(|r| r.1 == rid && r.0 != PlanControlType::REQUEST).count();
            prop_assert!(n >= 1, "no reply to op {op}");
            for _ in 0..40 {
                now += 0.25;
                v.step(now);
            }
            v.drain_outputs();
        }
    }
}
