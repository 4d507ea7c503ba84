//! Maneuvers, plans and PlanControl, both directions.
//!
//! IMC -> ROS is total: a maneuver type without a ROS field (FollowPath, ...) is
//! kept as its `maneuver_type` with default fields, and any other `arg` is named
//! in `arg_name`. ROS -> IMC checks structure only (known maneuver types, at most
//! one argument); limits are checked by the bridge's validation before that.

use crate::imc;
use crate::ros::msg;

/// Why a ROS request cannot become an IMC message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RequestError {
    /// A maneuver type the ROS interface does not carry.
    #[error(
        "{field}: unknown maneuver_type {value} (use GOTO=450, LOITER=453, STATION_KEEPING=461)"
    )]
    UnknownManeuver {
        /// Field path.
        field: String,
        /// The value.
        value: u16,
    },
    /// More than one argument.
    #[error("at most one of plan_specification / maneuver may hold one element")]
    TooManyArguments,
    /// A field value out of range, not finite, unknown, or over a limit.
    #[error("{field}: {reason}")]
    Invalid {
        /// Field path, e.g. `plan_specification[0].maneuvers[1].data.goto_maneuver.speed`.
        field: String,
        /// What is wrong.
        reason: String,
    },
}

/// The IMC abbreviation of a ROS maneuver type, if known.
pub fn maneuver_name(maneuver_type: u16) -> Option<&'static str> {
    match maneuver_type {
        msg::Maneuver::GOTO => Some(imc::Goto::NAME),
        msg::Maneuver::LOITER => Some(imc::Loiter::NAME),
        msg::Maneuver::STATION_KEEPING => Some(imc::StationKeeping::NAME),
        _ => None,
    }
}

fn text(p: &imc::Plaintext) -> String {
    p.to_string_lossy().into_owned()
}

/// Both `From` impls between an IMC maneuver and its ROS mirror, from one field list:
/// `copy` fields have the same type on both sides, `convert` fields (enums) go through
/// `into()` each way, and `text` fields are IMC plaintext on one side and a ROS string
/// on the other. One list for both directions keeps the two from drifting apart; the
/// struct literals stay exhaustive, so a field added to either side fails to compile.
macro_rules! mirror_maneuver {
    ($name:ident {
        copy: [$($c:ident),* $(,)?],
        convert: [$($e:ident),* $(,)?],
        text: [$($t:ident),* $(,)?] $(,)?
    }) => {
        impl From<&imc::$name> for msg::$name {
            fn from(m: &imc::$name) -> Self {
                msg::$name {
                    $($c: m.$c,)*
                    $($e: m.$e.into(),)*
                    $($t: text(&m.$t),)*
                }
            }
        }

        impl From<&msg::$name> for imc::$name {
            fn from(m: &msg::$name) -> Self {
                imc::$name {
                    $($c: m.$c,)*
                    $($e: m.$e.into(),)*
                    $($t: m.$t.clone().into(),)*
                }
            }
        }
    };
}

mirror_maneuver!(Goto {
    copy: [timeout, lat, lon, z, speed, roll, pitch, yaw],
    convert: [z_units, speed_units],
    text: [custom],
});

mirror_maneuver!(Loiter {
    copy: [
        timeout, lat, lon, z, duration, speed, radius, length, bearing
    ],
    convert: [z_units, speed_units, r#type, direction],
    text: [custom],
});

mirror_maneuver!(StationKeeping {
    copy: [lat, lon, z, radius, duration, speed],
    convert: [z_units, speed_units],
    text: [custom],
});

impl From<&imc::Message> for msg::Maneuver {
    /// Goto, Loiter and StationKeeping are carried; any other message keeps only
    /// its id in `maneuver_type`.
    fn from(m: &imc::Message) -> Self {
        match m {
            imc::Message::Goto(g) => msg::Maneuver::goto(g.into()),
            imc::Message::Loiter(l) => msg::Maneuver::loiter(l.into()),
            imc::Message::StationKeeping(s) => msg::Maneuver::station_keeping(s.into()),
            other => msg::Maneuver {
                maneuver_type: other.id(),
                ..Default::default()
            },
        }
    }
}

impl TryFrom<&msg::Maneuver> for imc::Message {
    type Error = RequestError;

    fn try_from(m: &msg::Maneuver) -> Result<Self, RequestError> {
        match m.maneuver_type {
            msg::Maneuver::GOTO => Ok(imc::Message::Goto((&m.goto_maneuver).into())),
            msg::Maneuver::LOITER => Ok(imc::Message::Loiter((&m.loiter).into())),
            msg::Maneuver::STATION_KEEPING => {
                Ok(imc::Message::StationKeeping((&m.station_keeping).into()))
            }
            value => Err(RequestError::UnknownManeuver {
                field: "maneuver_type".into(),
                value,
            }),
        }
    }
}

impl From<&imc::PlanSpecification> for msg::PlanSpecification {
    fn from(m: &imc::PlanSpecification) -> Self {
        msg::PlanSpecification {
            plan_id: text(&m.plan_id),
            description: text(&m.description),
            start_man_id: text(&m.start_man_id),
            maneuvers: m
                .maneuvers
                .iter()
                .map(|pm| msg::PlanManeuver {
                    maneuver_id: text(&pm.maneuver_id),
                    data: pm
                        .data
                        .as_deref()
                        .map(msg::Maneuver::from)
                        .unwrap_or_default(),
                })
                .collect(),
            transitions: m
                .transitions
                .iter()
                .map(|t| msg::PlanTransition {
                    source_man: text(&t.source_man),
                    dest_man: text(&t.dest_man),
                    conditions: text(&t.conditions),
                })
                .collect(),
        }
    }
}

impl TryFrom<&msg::PlanSpecification> for imc::PlanSpecification {
    type Error = RequestError;

    fn try_from(m: &msg::PlanSpecification) -> Result<Self, RequestError> {
        let maneuvers = m
            .maneuvers
            .iter()
            .enumerate()
            .map(|(i, pm)| {
                let data = imc::Message::try_from(&pm.data).map_err(|e| match e {
                    RequestError::UnknownManeuver { value, .. } => RequestError::UnknownManeuver {
                        field: format!("maneuvers[{i}].data.maneuver_type"),
                        value,
                    },
                    other => other,
                })?;
                Ok(imc::PlanManeuver {
                    maneuver_id: pm.maneuver_id.clone().into(),
                    data: Some(Box::new(data)),
                    start_actions: Vec::new(),
                    end_actions: Vec::new(),
                })
            })
            .collect::<Result<Vec<_>, RequestError>>()?;
        Ok(imc::PlanSpecification {
            plan_id: m.plan_id.clone().into(),
            description: m.description.clone().into(),
            vnamespace: imc::Plaintext::new(),
            variables: Vec::new(),
            start_man_id: m.start_man_id.clone().into(),
            maneuvers,
            transitions: m
                .transitions
                .iter()
                .map(|t| imc::PlanTransition {
                    source_man: t.source_man.clone().into(),
                    dest_man: t.dest_man.clone().into(),
                    conditions: t.conditions.clone().into(),
                    actions: Vec::new(),
                })
                .collect(),
            start_actions: Vec::new(),
            end_actions: Vec::new(),
        })
    }
}

impl From<&imc::PlanControl> for msg::PlanControl {
    /// `arg` becomes `plan_specification` or `maneuver` when it is one of those,
    /// and is always named in `arg_name` (empty when null).
    fn from(m: &imc::PlanControl) -> Self {
        let arg = m.arg.as_deref();
        let (plan_specification, maneuver) = match arg {
            Some(imc::Message::PlanSpecification(ps)) => (vec![ps.into()], vec![]),
            Some(
                a @ (imc::Message::Goto(_)
                | imc::Message::Loiter(_)
                | imc::Message::StationKeeping(_)),
            ) => (vec![], vec![a.into()]),
            _ => (vec![], vec![]),
        };
        msg::PlanControl {
            header: Default::default(),
            r#type: m.r#type.into(),
            op: m.op.into(),
            request_id: m.request_id,
            plan_id: text(&m.plan_id),
            flags: m.flags.into(),
            plan_specification,
            maneuver,
            arg_name: arg
                .map(|a| {
                    a.name()
                        .map(str::to_string)
                        .unwrap_or_else(|| format!("#{}", a.id()))
                })
                .unwrap_or_default(),
            info: text(&m.info),
            // Who asked is the bridge's knowledge, not the vehicle's (set by its routing).
            client: String::new(),
            client_guid: String::new(),
        }
    }
}

impl TryFrom<&msg::PlanControl> for imc::PlanControl {
    type Error = RequestError;

    fn try_from(m: &msg::PlanControl) -> Result<Self, RequestError> {
        let arg = match (m.plan_specification.as_slice(), m.maneuver.as_slice()) {
            ([], []) => None,
            ([ps], []) => Some(imc::Message::PlanSpecification(
                ps.try_into()
                    .map_err(|e| prefix_field(e, "plan_specification[0]."))?,
            )),
            ([], [man]) => {
                Some(imc::Message::try_from(man).map_err(|e| prefix_field(e, "maneuver[0]."))?)
            }
            _ => return Err(RequestError::TooManyArguments),
        };
        Ok(imc::PlanControl {
            r#type: m.r#type.into(),
            op: m.op.into(),
            request_id: m.request_id,
            plan_id: m.plan_id.clone().into(),
            flags: m.flags.into(),
            arg: arg.map(Box::new),
            info: m.info.clone().into(),
        })
    }
}

fn prefix_field(e: RequestError, prefix: &str) -> RequestError {
    match e {
        RequestError::UnknownManeuver { field, value } => RequestError::UnknownManeuver {
            field: format!("{prefix}{field}"),
            value,
        },
        RequestError::Invalid { field, reason } => RequestError::Invalid {
            field: format!("{prefix}{field}"),
            reason,
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn spec() -> msg::PlanSpecification {
        msg::PlanSpecification {
            plan_id: "p".into(),
            description: "d".into(),
            start_man_id: "a".into(),
            maneuvers: vec![
                msg::PlanManeuver {
                    maneuver_id: "a".into(),
                    data: msg::Maneuver::goto(msg::Goto {
                        lat: 0.7,
                        lon: -0.15,
                        speed: 1.2,
                        custom: "k=v".into(),
                        ..Default::default()
                    }),
                },
                msg::PlanManeuver {
                    maneuver_id: "b".into(),
                    data: msg::Maneuver::loiter(msg::Loiter {
                        radius: 20.0,
                        r#type: 1,
                        ..Default::default()
                    }),
                },
                msg::PlanManeuver {
                    maneuver_id: "c".into(),
                    data: msg::Maneuver::station_keeping(msg::StationKeeping {
                        radius: 10.0,
                        ..Default::default()
                    }),
                },
            ],
            transitions: vec![msg::PlanTransition {
                source_man: "a".into(),
                dest_man: "b".into(),
                conditions: "ManeuverIsDone".into(),
            }],
        }
    }

    #[test]
    fn plan_control_round_trips_through_imc() {
        let ros = msg::PlanControl {
            r#type: 0,
            op: 0,
            request_id: 9,
            plan_id: "p".into(),
            flags: 2,
            plan_specification: vec![spec()],
            arg_name: "PlanSpecification".into(),
            info: "i".into(),
            ..Default::default()
        };
        let imc_pc = imc::PlanControl::try_from(&ros).unwrap();
        assert_eq!(
            imc_pc.arg.as_ref().unwrap().id(),
            imc::PlanSpecification::ID
        );
        // The IMC form survives the wire.
        let bytes = imc::Packet::new(imc::Header::default(), imc_pc.clone())
            .to_bytes()
            .unwrap();
        let (pkt, _) = imc::decode_packet(&bytes).unwrap();
        let imc::Message::PlanControl(back) = pkt.message else {
            panic!("not a PlanControl")
        };
        assert_eq!(back, imc_pc);
        assert_eq!(msg::PlanControl::from(&back), ros);
    }

    #[test]
    fn single_maneuver_argument() {
        let ros = msg::PlanControl {
            maneuver: vec![msg::Maneuver::station_keeping(msg::StationKeeping {
                radius: 5.0,
                ..Default::default()
            })],
            ..Default::default()
        };
        let pc = imc::PlanControl::try_from(&ros).unwrap();
        assert!(
            matches!(pc.arg.as_deref(), Some(imc::Message::StationKeeping(s)) if s.radius == 5.0)
        );
        assert_eq!(msg::PlanControl::from(&pc).arg_name, "StationKeeping");
    }

    #[test]
    fn bad_structure_is_rejected() {
        let two = msg::PlanControl {
            plan_specification: vec![spec()],
            maneuver: vec![msg::Maneuver::default()],
            ..Default::default()
        };
        assert_eq!(
            imc::PlanControl::try_from(&two),
            Err(RequestError::TooManyArguments)
        );
        let unknown = msg::PlanControl {
            maneuver: vec![msg::Maneuver {
                maneuver_type: 457,
                ..Default::default()
            }],
            ..Default::default()
        };
        assert_eq!(
            imc::PlanControl::try_from(&unknown),
            Err(RequestError::UnknownManeuver {
                field: "maneuver[0].maneuver_type".into(),
                value: 457
            })
        );
        let mut s = spec();
        s.maneuvers[1].data.maneuver_type = 1;
        let nested = msg::PlanControl {
            plan_specification: vec![s],
            ..Default::default()
        };
        assert!(matches!(
            imc::PlanControl::try_from(&nested),
            Err(RequestError::UnknownManeuver { field, value: 1 })
                if field == "plan_specification[0].maneuvers[1].data.maneuver_type"
        ));
    }

    #[test]
    fn replies_name_an_unrepresented_argument() {
        let reply = imc::PlanControl {
            r#type: imc::PlanControlType::SUCCESS,
            arg: Some(Box::new(imc::Message::PlanStatistics(Default::default()))),
            info: "plan loaded".into(),
            ..Default::default()
        };
        let r = msg::PlanControl::from(&reply);
        assert_eq!(
            (r.r#type, r.arg_name.as_str(), r.info.as_str()),
            (1, "PlanStatistics", "plan loaded")
        );
        assert!(r.plan_specification.is_empty() && r.maneuver.is_empty());
        let fp = imc::Message::FollowPath(Default::default());
        assert_eq!(msg::Maneuver::from(&fp).maneuver_type, imc::FollowPath::ID);
    }
}
