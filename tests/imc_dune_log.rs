//! The real DUNE log (lauv-simulator-1 running a two-Goto plan): every packet decodes
//! and re-encodes byte for byte.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use std::collections::BTreeMap;
use std::io::Read;

use imc_ros2::imc::*;

fn log_bytes() -> Vec<u8> {
    let f = std::fs::File::open(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/dune-lauv-simulator-plan/Data.lsf.gz"
    ))
    .unwrap();
    let mut out = Vec::new();
    // DUNE writes one gzip member per flush: read them all.
    flate2::read::MultiGzDecoder::new(f)
        .read_to_end(&mut out)
        .unwrap();
    out
}

#[test]
fn every_packet_round_trips_byte_identically() {
    let data = log_bytes();
    let mut dec = StreamDecoder::new();
    dec.push(&data);
    let mut counts: BTreeMap<u16, usize> = BTreeMap::new();
    let mut typed = 0;
    let mut total = 0;
    while let Some(frame) = dec.next_frame() {
        let bytes = frame.bytes.to_vec();
        let packet = frame
            .decode()
            .unwrap_or_else(|e| panic!("packet {total}: {e}"));
        if !matches!(packet.message, Message::Unknown { .. }) {
            typed += 1;
        }
        assert_eq!(
            packet.to_bytes().unwrap(),
            bytes,
            "packet {total} (id {})",
            packet.message.id()
        );
        *counts.entry(packet.message.id()).or_default() += 1;
        total += 1;
    }
    let stats = dec.stats();
    assert_eq!(total, 60_730);
    assert_eq!(stats.packets, 60_730);
    assert_eq!(stats.bytes, data.len() as u64);
    assert_eq!(
        stats.crc_errors + stats.length_errors + stats.resync_bytes,
        0
    );
    assert_eq!(dec.buffered(), 0);
    assert_eq!(counts.len(), 55);
    assert_eq!(counts[&EstimatedState::ID], 900);
    assert_eq!(counts[&VehicleState::ID], 130);
    assert_eq!(counts[&PlanControlState::ID], 131);
    assert_eq!(counts[&PlanControl::ID], 3);
    assert_eq!(counts[&PlanSpecification::ID], 1);
    assert_eq!(counts[&Heartbeat::ID], 89);
    assert_eq!(counts[&Announce::ID], 10);
    // Every id with a definition came out typed (none fell back to Unknown).
    let known: usize = counts
        .iter()
        .filter(|(id, _)| Message::is_known_id(**id))
        .map(|(_, n)| n)
        .sum();
    assert_eq!(typed, known);
    // 4038 before GpsFix (46) and NavigationUncertainty (900) had definitions.
    assert_eq!(typed, 4038 + 46 + 900);
}

/// DUNE's simulated GPS and navigation filter, as they are in the log: our
/// GpsFix (253) and NavigationUncertainty (354) layouts read sane values.
#[test]
fn gps_fix_and_navigation_uncertainty_content() {
    let data = log_bytes();
    let mut dec = StreamDecoder::new();
    dec.push(&data);
    let (mut fixes, mut uncertainties) = (Vec::new(), Vec::new());
    while let Some(frame) = dec.next_frame() {
        let p = frame.decode().unwrap();
        match p.message {
            Message::GpsFix(g) => fixes.push((p.header, g)),
            Message::NavigationUncertainty(u) => uncertainties.push((p.header, u)),
            _ => {}
        }
    }
    assert_eq!((fixes.len(), uncertainties.len()), (46, 900));
    // The first is the MANUAL_INPUT start position, the others the receiver's.
    assert_eq!(fixes[0].1.r#type, GpsFixType::MANUAL_INPUT);
    for (h, g) in &fixes[1..] {
        assert_eq!(h.src_ent, 59);
        assert_eq!(g.r#type, GpsFixType::STANDALONE);
        assert_eq!(g.validity.bits(), 0x01FF);
        assert!(g.validity.contains(GpsFixValidity::VALID_POS));
        assert_eq!(g.satellites, 8);
        assert!((g.hdop - 0.9).abs() < 1e-6 && (g.hacc - 2.0).abs() < 1e-6);
        assert!((g.lat.to_degrees() - 41.18).abs() < 0.01, "{}", g.lat);
        assert!((g.lon.to_degrees() + 8.70).abs() < 0.01, "{}", g.lon);
        assert!((0.0..86_400.0).contains(&g.utc_time));
    }
    for (h, u) in &uncertainties {
        assert_eq!(h.src_ent, 49, "the navigation entity, as EstimatedState");
        for v in [u.x, u.y, u.psi, u.r, u.u, u.v] {
            assert!(v.is_finite() && (0.0..1.0).contains(&v), "{u:?}");
        }
        assert!(u.x > 0.0 && u.y > 0.0, "{u:?}");
    }
}

#[test]
fn plan_specification_content() {
    let data = log_bytes();
    let mut dec = StreamDecoder::new();
    dec.push(&data);
    let mut spec = None;
    let mut replies = Vec::new();
    while let Some(p) = dec.next_packet() {
        match p.unwrap().message {
            Message::PlanSpecification(s) => spec = Some(s),
            Message::PlanControl(pc) => replies.push(pc),
            _ => {}
        }
    }
    let spec = spec.unwrap();
    assert_eq!(spec.plan_id, "probe_plan");
    assert_eq!(spec.start_man_id, "goto1");
    assert_eq!(spec.maneuvers.len(), 2);
    assert_eq!(spec.maneuvers[1].maneuver_id, "goto2");
    match spec.maneuvers[0].data.as_deref() {
        Some(Message::Goto(g)) => {
            assert!((g.speed - 1.2).abs() < 1e-6);
            assert_eq!(g.z_units, ZUnits::DEPTH);
        }
        other => panic!("expected a Goto, got {other:?}"),
    }
    assert_eq!(spec.transitions.len(), 1);
    assert_eq!(spec.transitions[0].source_man, "goto1");
    assert_eq!(spec.transitions[0].conditions, "ManeuverIsDone");
    assert_eq!(replies.len(), 3);
    assert_eq!(replies[0].r#type, PlanControlType::SUCCESS);
    assert_eq!(replies[0].info, "goto1: executing maneuver");
    assert!(matches!(
        replies[0].arg.as_deref(),
        Some(Message::PlanStatistics(_))
    ));
    assert_eq!(replies[1].r#type, PlanControlType::REQUEST);
    assert_eq!(replies[1].op, PlanControlOp::STOP);
    assert_eq!(replies[2].info, "OK");
}
