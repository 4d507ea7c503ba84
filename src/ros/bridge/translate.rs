//! What the bridge publishes for one IMC packet of its vehicle: the pure
//! translation of a packet into `(topic, message)` pairs, shared by the live
//! node and by offline converters (`imc_tool lsf2bag`), so a bag made from a
//! DUNE log holds exactly what the bridge would have published.
//!
//! No IO, no clock: every stamp is the packet's IMC timestamp.

use std::sync::{Arc, OnceLock};

use serde::Serialize;

use crate::geo::Wgs84;
use crate::imc;
use crate::ros::RosType;
use crate::ros::cdr::{CdrError, to_cdr_bytes};
use crate::ros::imc_mirror::{self, FrameIds, NavQuality, imc_header};
use crate::ros::msg;
use crate::ros::std_types::{NavSatFix, Odometry};
use crate::ros::tf::FrameNames;

/// One message the bridge publishes, with the topic it goes to.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// `imc/estimated_state`.
    EstimatedState(msg::EstimatedState),
    /// `fix`.
    Fix(NavSatFix),
    /// `odom`.
    Odom(Box<Odometry>),
    /// `imc/vehicle_state`.
    VehicleState(msg::VehicleState),
    /// `imc/plan_control_state`.
    PlanControlState(msg::PlanControlState),
    /// `imc/plan_control_reply`: a PlanControl reply (not a request).
    PlanControlReply(msg::PlanControl),
    /// `imc/raw`: the frame itself (only when raw output is on).
    Raw(msg::ImcRaw),
}

fn cdr_of<T: Serialize + RosType>(m: &T) -> Result<(String, Vec<u8>), CdrError> {
    Ok((format!("{}/msg/{}", T::PACKAGE, T::NAME), to_cdr_bytes(m)?))
}

impl Output {
    /// The topic relative to the vehicle's namespace (`/<vehicle>/` + this).
    pub fn topic(&self) -> &'static str {
        match self {
            Output::EstimatedState(_) => "imc/estimated_state",
            Output::Fix(_) => "fix",
            Output::Odom(_) => "odom",
            Output::VehicleState(_) => "imc/vehicle_state",
            Output::PlanControlState(_) => "imc/plan_control_state",
            Output::PlanControlReply(_) => "imc/plan_control_reply",
            Output::Raw(_) => "imc/raw",
        }
    }

    /// The ROS type name (`pkg/msg/Type`) and the CDR sample (encapsulation
    /// header included), as a DDS reader receives it.
    pub fn to_cdr(&self) -> Result<(String, Vec<u8>), CdrError> {
        match self {
            Output::EstimatedState(m) => cdr_of(m),
            Output::Fix(m) => cdr_of(m),
            Output::Odom(m) => cdr_of(m.as_ref()),
            Output::VehicleState(m) => cdr_of(m),
            Output::PlanControlState(m) => cdr_of(m),
            Output::PlanControlReply(m) => cdr_of(m),
            Output::Raw(m) => cdr_of(m),
        }
    }
}

/// The origin of `map` and of the odom frames, shared by every vehicle of a
/// bridge process: set once (configured, or by the first EstimatedState any of
/// them translates), then fixed. Clones share the value.
#[derive(Debug, Clone, Default)]
pub struct SharedOrigin(Arc<OnceLock<Wgs84>>);

impl SharedOrigin {
    /// An origin fixed from the start.
    pub fn fixed(origin: Wgs84) -> SharedOrigin {
        SharedOrigin(Arc::new(OnceLock::from(origin)))
    }

    /// The origin, once known.
    pub fn get(&self) -> Option<Wgs84> {
        self.0.get().copied()
    }

    /// The origin, set to `first` if still unknown.
    pub fn get_or_set(&self, first: Wgs84) -> Wgs84 {
        *self.0.get_or_init(|| first)
    }
}

impl PartialEq for SharedOrigin {
    fn eq(&self, other: &Self) -> bool {
        self.get() == other.get()
    }
}

/// How long a NavigationUncertainty describes the EstimatedStates after it
/// (DUNE sends both at the same rate and stamp), s.
pub const UNCERTAINTY_MAX_AGE_S: f64 = 1.0;
/// How long the last GpsFix describes the position (DUNE sends 1 Hz; some
/// logs 0.2 Hz), s.
pub const GPS_FIX_MAX_AGE_S: f64 = 10.0;

/// Per-vehicle translation state: the odom origin (see [`SharedOrigin`]), the
/// last absolute position, and the vehicle's last NavigationUncertainty and
/// GpsFix (for honest NavSatFix / Odometry, see [`imc_mirror::NavQuality`]).
#[derive(Debug, Clone)]
pub struct Translator {
    name: String,
    names: FrameNames,
    frames: FrameIds,
    odom_origin: SharedOrigin,
    position: Option<Wgs84>,
    uncertainty: Option<(f64, imc::NavigationUncertainty)>,
    gps_fix: Option<(f64, imc::GpsFix)>,
    raw: bool,
}

impl Translator {
    /// A translator for vehicle `name` (ROS-safe), with an optional fixed odom
    /// origin (else its first reference point); `raw` adds an `imc/raw` output
    /// for every packet.
    pub fn new(name: &str, odom_origin: Option<Wgs84>, raw: bool) -> Translator {
        let origin = odom_origin.map(SharedOrigin::fixed).unwrap_or_default();
        Self::sharing(name, origin, FrameNames::default(), raw)
    }

    /// A translator whose odom origin is `origin` (shared with the other
    /// vehicles of the process) and whose frame ids come from `names`.
    pub fn sharing(name: &str, origin: SharedOrigin, names: FrameNames, raw: bool) -> Translator {
        Translator {
            name: name.to_string(),
            frames: FrameIds::named(&names, name),
            names,
            odom_origin: origin,
            position: None,
            uncertainty: None,
            gps_fix: None,
            raw,
        }
    }

    /// The quality of an EstimatedState stamped `ts`.
    fn quality(&self, ts: f64, es: &imc::EstimatedState) -> NavQuality {
        let recent = |t: f64, max: f64| (ts - t).abs() <= max;
        NavQuality {
            uncertainty: self
                .uncertainty
                .as_ref()
                .filter(|(t, _)| recent(*t, UNCERTAINTY_MAX_AGE_S))
                .map(|(_, u)| u.clone()),
            gnss: NavQuality::gnss_from(
                self.gps_fix
                    .as_ref()
                    .filter(|(t, _)| recent(*t, GPS_FIX_MAX_AGE_S))
                    .map(|(_, g)| g),
                es.depth,
            ),
        }
    }

    /// The vehicle's last absolute position (from its last EstimatedState).
    pub fn position(&self) -> Option<Wgs84> {
        self.position
    }

    /// The odom origin in use (None before the first EstimatedState when none
    /// was configured).
    pub fn odom_origin(&self) -> Option<Wgs84> {
        self.odom_origin.get()
    }

    /// The vehicle's frame ids.
    pub fn frames(&self) -> &FrameIds {
        &self.frames
    }

    /// What the bridge publishes for `pkt`. Once the vehicle's IMC address is
    /// known (`vehicle_imc_id`), packets of other systems are not the
    /// vehicle's state (DUNE's TCP server forwards them too) and give nothing.
    /// A frame whose payload cannot be re-encoded gives no `imc/raw`.
    pub fn translate(&mut self, pkt: &imc::Packet, vehicle_imc_id: Option<u16>) -> Vec<Output> {
        if vehicle_imc_id.is_some_and(|v| v != pkt.header.src) {
            return Vec::new();
        }
        let ts = pkt.header.timestamp;
        let mut out = Vec::new();
        if self.raw {
            let mut payload = Vec::new();
            if pkt.message.encode_payload(&mut payload).is_ok() {
                let h = &pkt.header;
                out.push(Output::Raw(msg::ImcRaw {
                    header: imc_header(ts, ""),
                    mgid: pkt.message.id(),
                    timestamp: ts,
                    src: h.src,
                    src_ent: h.src_ent,
                    dst: h.dst,
                    dst_ent: h.dst_ent,
                    payload,
                }));
            }
        }
        match &pkt.message {
            imc::Message::EstimatedState(es) => {
                let mut m = msg::EstimatedState::from(es);
                m.header = imc_header(ts, &self.names.ned(&self.name));
                self.position = Some(imc_mirror::wgs84_position(es));
                let origin =
                    self.odom_origin
                        .get_or_set(Wgs84::new(es.lat, es.lon, f64::from(es.height)));
                let quality = self.quality(ts, es);
                out.push(Output::EstimatedState(m));
                out.push(Output::Fix(imc_mirror::nav_sat_fix(
                    es,
                    imc_header(ts, &self.frames.base_link),
                    &quality,
                )));
                out.push(Output::Odom(Box::new(imc_mirror::odometry(
                    es,
                    origin,
                    &self.frames,
                    imc_header(ts, ""),
                    &quality,
                ))));
            }
            imc::Message::NavigationUncertainty(u) => {
                self.uncertainty = Some((ts, u.clone()));
            }
            imc::Message::GpsFix(g) => {
                self.gps_fix = Some((ts, g.clone()));
            }
            imc::Message::VehicleState(vs) => {
                let mut m = msg::VehicleState::from(vs);
                m.header = imc_header(ts, "");
                out.push(Output::VehicleState(m));
            }
            imc::Message::PlanControlState(pcs) => {
                let mut m = msg::PlanControlState::from(pcs);
                m.header = imc_header(ts, "");
                out.push(Output::PlanControlState(m));
            }
            imc::Message::PlanControl(pc) if pc.r#type != imc::PlanControlType::REQUEST => {
                let mut m = msg::PlanControl::from(pc);
                m.header = imc_header(ts, "");
                out.push(Output::PlanControlReply(m));
            }
            _ => {}
        }
        out
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn packet(src: u16, ts: f64, m: impl Into<imc::Message>) -> imc::Packet {
        imc::Packet::new(
            imc::Header {
                timestamp: ts,
                src,
                src_ent: 49,
                dst: 0xFFFF,
                dst_ent: 0xFF,
            },
            m,
        )
    }

    fn state(x: f32) -> imc::EstimatedState {
        imc::EstimatedState {
            lat: 41.185_f64.to_radians(),
            lon: (-8.706_f64).to_radians(),
            x,
            ..Default::default()
        }
    }

    #[test]
    fn estimated_state_gives_three_topics_stamped_with_the_imc_time() {
        let mut t = Translator::new("lauv_1", None, false);
        let out = t.translate(&packet(0xD1, 1.5e9 + 0.25, state(10.0)), Some(0xD1));
        let topics: Vec<_> = out.iter().map(Output::topic).collect();
        assert_eq!(topics, ["imc/estimated_state", "fix", "odom"]);
        let Output::EstimatedState(es) = &out[0] else {
            panic!("{out:?}")
        };
        assert_eq!(es.header.frame_id, "lauv_1/ned");
        assert_eq!(es.header.stamp.sec, 1_500_000_000);
        assert_eq!(es.header.stamp.nanosec, 250_000_000);
        let Output::Odom(o) = &out[2] else { panic!() };
        assert_eq!(o.header.frame_id, "lauv_1/odom");
        assert!((o.pose.pose.position.y - 10.0).abs() < 1e-9);
        assert_eq!(t.position(), Some(imc_mirror::wgs84_position(&state(10.0))));
        let (ty, bytes) = out[1].to_cdr().unwrap();
        assert_eq!(ty, "sensor_msgs/msg/NavSatFix");
        assert_eq!(bytes[..4], crate::ros::cdr::CDR_LE_HEADER);
    }

    #[test]
    fn other_systems_and_requests_give_nothing_raw_gives_every_frame() {
        let mut t = Translator::new("v", None, true);
        assert!(
            t.translate(&packet(0x4001, 1.0, state(0.0)), Some(0xD1))
                .is_empty()
        );
        let request = imc::PlanControl {
            r#type: imc::PlanControlType::REQUEST,
            ..Default::default()
        };
        let out = t.translate(&packet(0xD1, 1.0, request), Some(0xD1));
        assert_eq!(
            out.iter().map(Output::topic).collect::<Vec<_>>(),
            ["imc/raw"]
        );
        let reply = imc::PlanControl {
            r#type: imc::PlanControlType::SUCCESS,
            ..Default::default()
        };
        let out = t.translate(&packet(0xD1, 1.0, reply), None);
        assert_eq!(
            out.iter().map(Output::topic).collect::<Vec<_>>(),
            ["imc/raw", "imc/plan_control_reply"]
        );
        let Output::Raw(r) = &out[0] else { panic!() };
        assert_eq!((r.mgid, r.src, r.src_ent), (559, 0xD1, 49));
    }

    #[test]
    fn the_odom_origin_is_the_first_reference_point() {
        let mut t = Translator::new("v", None, false);
        assert_eq!(t.odom_origin(), None);
        t.translate(&packet(1, 1.0, state(0.0)), None);
        let mut moved = state(0.0);
        moved.lat += 1e-4;
        t.translate(&packet(1, 2.0, moved), None);
        assert_eq!(t.odom_origin().unwrap().lat, 41.185_f64.to_radians());
    }

    #[test]
    fn uncertainty_and_gps_fix_make_the_fix_honest() {
        let mut t = Translator::new("v", None, false);
        let fix_of = |out: &[Output]| {
            out.iter()
                .find_map(|o| match o {
                    Output::Fix(f) => Some(f.clone()),
                    _ => None,
                })
                .unwrap()
        };
        let f = fix_of(&t.translate(&packet(1, 10.0, state(0.0)), None));
        assert_eq!(
            f.position_covariance_type,
            NavSatFix::COVARIANCE_TYPE_UNKNOWN
        );
        assert_eq!(
            f.status.status,
            crate::ros::std_types::NavSatStatus::STATUS_NO_FIX
        );
        let u = imc::NavigationUncertainty {
            x: 1.0,
            y: 2.0,
            z: 3.0,
            ..Default::default()
        };
        t.translate(&packet(1, 10.5, u), None);
        let gps = imc::GpsFix {
            validity: imc::GpsFixValidity::VALID_POS,
            r#type: imc::GpsFixType::SIMULATION,
            ..Default::default()
        };
        t.translate(&packet(1, 10.5, gps), None);
        let out = t.translate(&packet(1, 10.5, state(0.0)), None);
        let f = fix_of(&out);
        assert_eq!(
            f.position_covariance_type,
            NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN
        );
        assert_eq!(f.position_covariance[0], 2.0);
        assert_eq!(
            f.status.status,
            crate::ros::std_types::NavSatStatus::STATUS_FIX
        );
        let Some(Output::Odom(o)) = out.get(2) else {
            panic!("{out:?}")
        };
        assert_eq!(o.pose.covariance[7], 1.0);
        // Submerged: dead-reckoned. Much later: the old uncertainty no longer counts.
        let mut deep = state(0.0);
        deep.depth = 5.0;
        let f = fix_of(&t.translate(&packet(1, 11.0, deep), None));
        assert_eq!(
            f.status.status,
            crate::ros::std_types::NavSatStatus::STATUS_NO_FIX
        );
        let f = fix_of(&t.translate(&packet(1, 30.0, state(0.0)), None));
        assert_eq!(
            f.position_covariance_type,
            NavSatFix::COVARIANCE_TYPE_UNKNOWN
        );
        assert_eq!(
            f.status.status,
            crate::ros::std_types::NavSatStatus::STATUS_NO_FIX
        );
    }

    #[test]
    fn vehicles_of_one_process_share_the_first_origin() {
        let shared = SharedOrigin::default();
        let names = FrameNames::new("team_a/");
        let mut a = Translator::sharing("a", shared.clone(), names.clone(), false);
        let mut b = Translator::sharing("b", shared.clone(), names, false);
        a.translate(&packet(1, 1.0, state(0.0)), None);
        let mut other = state(0.0);
        other.lat += 1e-4;
        let out = b.translate(&packet(2, 1.0, other), None);
        assert_eq!(b.odom_origin(), a.odom_origin());
        assert_eq!(shared.get(), a.odom_origin());
        let Some(Output::Odom(o)) = out.get(2) else {
            panic!("{out:?}")
        };
        assert_eq!(o.header.frame_id, "team_a/b/odom");
        assert!(o.pose.pose.position.y > 600.0, "{:?}", o.pose.pose.position);
    }
}
