//! Reflection: static definitions and the dynamic value tree.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use std::borrow::Cow;

use imc_ros2::imc::registry::{self, FieldDefKind, ImcType, MessageDef};
use imc_ros2::imc::value::{DynMessage, Value};
use imc_ros2::imc::*;

#[test]
fn definitions_cover_the_issue_list_with_correct_ids() {
    let expected = [
        ("EntityState", 1),
        ("EntityInfo", 3),
        ("QueryEntityInfo", 4),
        ("EntityList", 5),
        ("EntityActivationState", 14),
        ("LogBookEntry", 103),
        ("Heartbeat", 150),
        ("Announce", 151),
        ("AnnounceService", 152),
        ("GpsFix", 253),
        ("EstimatedState", 350),
        ("NavigationUncertainty", 354),
        ("DesiredSpeed", 402),
        ("Goto", 450),
        ("Teleoperation", 452),
        ("Loiter", 453),
        ("FollowPath", 457),
        ("PathPoint", 458),
        ("StationKeeping", 461),
        ("FollowTrajectory", 463),
        ("TrajectoryPoint", 464),
        ("StopManeuver", 468),
        ("ManeuverControlState", 470),
        ("VehicleState", 500),
        ("VehicleCommand", 501),
        ("Abort", 550),
        ("PlanSpecification", 551),
        ("PlanManeuver", 552),
        ("PlanTransition", 553),
        ("PlanDB", 556),
        ("PlanDBState", 557),
        ("PlanDBInformation", 558),
        ("PlanControl", 559),
        ("PlanControlState", 560),
        ("PlanVariable", 561),
        ("PlanGeneration", 562),
        ("PlanStatistics", 564),
    ];
    assert_eq!(registry::definitions().len(), expected.len());
    for (name, id) in expected {
        let d = MessageDef::by_name(name).unwrap();
        assert_eq!(d.id, id, "{name}");
        assert_eq!(registry::definition(id).unwrap().name, name);
        assert!(Message::is_known_id(id));
    }
    assert!(registry::definition(9999).is_none());
}

#[test]
fn minimum_payload_sizes_match_the_protocol_tables() {
    // "Payload: N bytes minimum" from the field tables.
    let sizes = [
        ("Announce", 27),
        ("EntityInfo", 9),
        ("EntityState", 4),
        ("EstimatedState", 88),
        ("VehicleState", 31),
        ("PlanControlState", 20),
        ("PlanControl", 12),
        ("PlanSpecification", 18),
        ("PlanDBState", 22),
        ("PlanDBInformation", 18),
        ("Goto", 54),
        ("Loiter", 50),
        ("StationKeeping", 34),
        ("FollowPath", 32),
        ("TrajectoryPoint", 16),
        ("DesiredSpeed", 9),
        ("LogBookEntry", 13),
        ("VehicleCommand", 10),
        ("Heartbeat", 0),
    ];
    for (name, size) in sizes {
        assert_eq!(
            MessageDef::by_name(name).unwrap().min_size(),
            size,
            "{name}"
        );
    }
    // And the encoder agrees for default (all-empty) messages.
    for d in registry::definitions() {
        let m = Message::from_dyn(&default_dyn(d)).unwrap();
        let mut out = Vec::new();
        m.encode_payload(&mut out).unwrap();
        assert_eq!(out.len(), d.min_size(), "{}", d.name);
    }
}

fn default_dyn(d: &'static MessageDef) -> DynMessage {
    DynMessage {
        id: d.id,
        name: Some(Cow::Borrowed(d.name)),
        fields: d
            .fields
            .iter()
            .map(|f| {
                let v = match f.imc_type {
                    ImcType::UInt8 => Value::U8(0),
                    ImcType::UInt16 => Value::U16(0),
                    ImcType::UInt32 => Value::U32(0),
                    ImcType::Int8 => Value::I8(0),
                    ImcType::Int16 => Value::I16(0),
                    ImcType::Int32 => Value::I32(0),
                    ImcType::Int64 => Value::I64(0),
                    ImcType::Fp32 => Value::F32(0.0),
                    ImcType::Fp64 => Value::F64(0.0),
                    ImcType::Plaintext => Value::Plaintext(Plaintext::new()),
                    ImcType::Rawdata => Value::Rawdata(Vec::new()),
                    ImcType::Message => Value::Message(None),
                    ImcType::MessageList => Value::MessageList(Vec::new()),
                };
                (Cow::Borrowed(f.name), v)
            })
            .collect(),
        raw: None,
    }
}

#[test]
fn field_metadata() {
    let pc = MessageDef::by_name("PlanControl").unwrap();
    let names: Vec<_> = pc.fields.iter().map(|f| f.name).collect();
    assert_eq!(
        names,
        [
            "type",
            "op",
            "request_id",
            "plan_id",
            "flags",
            "arg",
            "info"
        ]
    );
    let ty = pc.field("type").unwrap();
    assert_eq!(ty.imc_type, ImcType::UInt8);
    let FieldDefKind::Enum(values) = ty.kind else {
        panic!("{:?}", ty.kind)
    };
    assert!(values.contains(&(3, "IN_PROGRESS")));
    let FieldDefKind::Bitfield(bits) = pc.field("flags").unwrap().kind else {
        panic!()
    };
    assert_eq!(bits, &[(1, "CALIBRATE"), (2, "IGNORE_ERRORS")]);
    assert_eq!(pc.field("request_id").unwrap().kind, FieldDefKind::Plain);
    assert_eq!(pc.field("arg").unwrap().imc_type, ImcType::Message);

    let es = MessageDef::by_name("EstimatedState").unwrap();
    assert_eq!(es.field("lat").unwrap().unit, Some("rad"));
    assert_eq!(es.field("u").unwrap().unit, Some("m/s"));
    assert_eq!(es.field("lat").unwrap().imc_type.name(), "fp64_t");

    let spec = MessageDef::by_name("PlanSpecification").unwrap();
    assert_eq!(
        spec.field("maneuvers").unwrap().message_type,
        Some("PlanManeuver")
    );
    assert_eq!(spec.field("start_actions").unwrap().message_type, None);
    let vs = MessageDef::by_name("VehicleState").unwrap();
    let FieldDefKind::Bitfield(loops) = vs.field("control_loops").unwrap().kind else {
        panic!()
    };
    assert!(loops.contains(&(0x8000_0000, "NO_OVERRIDE")));
    assert_eq!(
        ImcType::from_name("message-list"),
        Some(ImcType::MessageList)
    );
}

#[test]
fn enum_and_bitfield_names() {
    assert_eq!(
        PlanControlType::from_name("SUCCESS"),
        Some(PlanControlType::SUCCESS)
    );
    assert_eq!(PlanControlType::SUCCESS.name(), Some("SUCCESS"));
    assert_eq!(PlanControlType::from_name("success"), None);
    assert_eq!(format!("{:?}", VehicleStateOpMode::MANEUVER), "MANEUVER");
    assert_eq!(
        CLoopsMask::from_name("DEPTH|YAW"),
        Some(CLoopsMask::DEPTH | CLoopsMask::YAW)
    );
    assert_eq!(CLoopsMask::ALL.name(), Some("ALL"));
    assert_eq!(format!("{:?}", CLoopsMask::NONE), "NONE");
    assert_eq!(format!("{:?}", PlanStatisticsProperties(0)), "BASIC");
    assert!(VehicleStateFlags(0x81).contains(VehicleStateFlags::MANEUVER_DONE));
    assert_eq!(VehicleStateFlags(0x81).flag_names(), ["MANEUVER_DONE"]);
}

#[test]
fn to_dyn_and_back() {
    let pc = PlanControl {
        r#type: PlanControlType::REQUEST,
        op: PlanControlOp::START,
        request_id: 42,
        plan_id: "p1".into(),
        flags: PlanControlFlags::CALIBRATE,
        arg: Some(Box::new(
            Goto {
                lat: 0.7,
                speed: 1.2,
                ..Default::default()
            }
            .into(),
        )),
        info: "".into(),
    };
    let m: Message = pc.into();
    let d = m.to_dyn();
    assert_eq!(d.name.as_deref(), Some("PlanControl"));
    assert_eq!(d.get("request_id"), Some(&Value::U16(42)));
    assert_eq!(d.get("type"), Some(&Value::U8(0)));
    let Some(Value::Message(Some(arg))) = d.get("arg") else {
        panic!("{d:?}")
    };
    assert_eq!(arg.get("lat"), Some(&Value::F64(0.7)));
    assert_eq!(Message::from_dyn(&d).unwrap(), m);

    let unknown = Message::Unknown {
        id: 1234,
        payload: vec![9, 8],
    };
    let d = unknown.to_dyn();
    assert_eq!(d.raw.as_deref(), Some(&[9u8, 8][..]));
    assert_eq!(Message::from_dyn(&d).unwrap(), unknown);
}

#[test]
fn from_dyn_converts_numbers_and_names() {
    let mut d = Message::from(PlanControl::default()).to_dyn();
    for (name, v) in d.fields.iter_mut() {
        match name.as_ref() {
            "request_id" => *v = Value::I64(7),
            "type" => *v = Value::Plaintext("FAILURE".into()),
            "flags" => *v = Value::Plaintext("CALIBRATE|IGNORE_ERRORS".into()),
            _ => {}
        }
    }
    let Message::PlanControl(pc) = Message::from_dyn(&d).unwrap() else {
        panic!()
    };
    assert_eq!(pc.request_id, 7);
    assert_eq!(pc.r#type, PlanControlType::FAILURE);
    assert_eq!(pc.flags.bits(), 3);
}

#[test]
fn from_dyn_errors_name_the_field() {
    let base = Message::from(PlanControl::default()).to_dyn();

    let mut d = base.clone();
    d.fields[2].1 = Value::I32(70_000);
    assert_eq!(
        Message::from_dyn(&d),
        Err(FromDynError::WrongType {
            message: "PlanControl",
            field: "request_id",
            expected: ImcType::UInt16
        })
    );

    let mut d = base.clone();
    d.fields.retain(|(n, _)| n != "info");
    assert_eq!(
        Message::from_dyn(&d),
        Err(FromDynError::MissingField {
            message: "PlanControl",
            field: "info"
        })
    );

    let mut d = base.clone();
    d.fields.push((Cow::Borrowed("bogus"), Value::U8(1)));
    assert_eq!(
        Message::from_dyn(&d),
        Err(FromDynError::UnexpectedField {
            message: "PlanControl",
            field: "bogus".into()
        })
    );

    // A Goto where PlanSpecification.maneuvers wants PlanManeuver.
    let mut spec = Message::from(PlanSpecification::default()).to_dyn();
    for (n, v) in spec.fields.iter_mut() {
        if n == "maneuvers" {
            *v = Value::MessageList(vec![Message::from(Goto::default()).to_dyn()]);
        }
    }
    assert_eq!(
        Message::from_dyn(&spec),
        Err(FromDynError::WrongElementType {
            message: "PlanSpecification",
            field: "maneuvers",
            expected: "PlanManeuver",
            found: Goto::ID
        })
    );

    // Errors deep inside nested messages keep the innermost names.
    let mut goto = Message::from(Goto::default()).to_dyn();
    goto.fields[0].1 = Value::F64(1.0);
    let mut pc = base;
    pc.fields[5].1 = Value::Message(Some(Box::new(goto)));
    assert_eq!(
        Message::from_dyn(&pc),
        Err(FromDynError::WrongType {
            message: "Goto",
            field: "timeout",
            expected: ImcType::UInt16
        })
    );
}
