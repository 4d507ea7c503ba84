//! The bridge node's declared ROS parameters: every option of the vehicles /
//! bridge file (and the single-vehicle flags), with descriptions and ranges.
//! Request limits, the service wait and the watchdog's timeout and switch may
//! change at run time ([`BridgeLiveParams`]); everything that shaped the node
//! at start-up (link, addresses, topics, publishers) is read-only, with the
//! reason.

use ros2_client::ParameterValue as V;

use super::config::{Limits, NodeSettings, ParkAction};
use crate::ros::params::{ParamSpec, ParamTable, Range};

/// The settings a running bridge reads on every use, so a `set_parameters`
/// takes effect at the next request / watchdog poll.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeLiveParams {
    /// Request limits.
    pub limits: Limits,
    /// Default wait of the `plan_control` service, s.
    pub request_timeout_s: f64,
    /// Watchdog on/off.
    pub watchdog_enabled: bool,
    /// Watchdog timeout, s.
    pub watchdog_timeout_s: f64,
}

impl BridgeLiveParams {
    /// The start-up values.
    pub fn from_settings(s: &NodeSettings) -> BridgeLiveParams {
        BridgeLiveParams {
            limits: s.limits.clone(),
            request_timeout_s: s.request_timeout_s,
            watchdog_enabled: s.watchdog.enabled,
            watchdog_timeout_s: s.watchdog.timeout_s,
        }
    }

    /// Applies one accepted parameter (as [`ParamTable::check`] returned it).
    /// `false` when `name` is not a run-time parameter (nothing changes).
    pub fn apply(&mut self, name: &str, v: &V) -> bool {
        let l = &mut self.limits;
        match (name, v) {
            ("request_timeout_s", V::Double(d)) => self.request_timeout_s = *d,
            ("watchdog.enabled", V::Boolean(b)) => self.watchdog_enabled = *b,
            ("watchdog.timeout_s", V::Double(d)) => self.watchdog_timeout_s = *d,
            ("limits.max_speed_mps", V::Double(d)) => l.max_speed_mps = *d as f32,
            ("limits.max_speed_rpm", V::Double(d)) => l.max_speed_rpm = *d as f32,
            ("limits.max_speed_percent", V::Double(d)) => l.max_speed_percent = *d as f32,
            ("limits.max_depth_m", V::Double(d)) => l.max_depth_m = *d as f32,
            ("limits.max_altitude_m", V::Double(d)) => l.max_altitude_m = *d as f32,
            ("limits.max_radius_m", V::Double(d)) => l.max_radius_m = *d as f32,
            ("limits.max_maneuvers", V::Integer(i)) => l.max_maneuvers = *i as usize,
            ("limits.max_text_len", V::Integer(i)) => l.max_text_len = *i as usize,
            _ => return false,
        }
        true
    }

    /// What in `self` is looser than the start-up values `start` (the operator's
    /// configuration), if anything. At run time a parameter may only tighten the
    /// vehicle's safety envelope: any DDS peer can call `set_parameters` (without
    /// SROS2 nobody is authenticated), so raising a limit, switching the watchdog
    /// off or lengthening its timeout needs a restart with a new configuration.
    pub fn loosens(&self, start: &BridgeLiveParams) -> Option<String> {
        let (l, s) = (&self.limits, &start.limits);
        let limits: [(&str, f64, f64); 8] = [
            (
                "limits.max_speed_mps",
                l.max_speed_mps.into(),
                s.max_speed_mps.into(),
            ),
            (
                "limits.max_speed_rpm",
                l.max_speed_rpm.into(),
                s.max_speed_rpm.into(),
            ),
            (
                "limits.max_speed_percent",
                l.max_speed_percent.into(),
                s.max_speed_percent.into(),
            ),
            (
                "limits.max_depth_m",
                l.max_depth_m.into(),
                s.max_depth_m.into(),
            ),
            (
                "limits.max_altitude_m",
                l.max_altitude_m.into(),
                s.max_altitude_m.into(),
            ),
            (
                "limits.max_radius_m",
                l.max_radius_m.into(),
                s.max_radius_m.into(),
            ),
            (
                "limits.max_maneuvers",
                l.max_maneuvers as f64,
                s.max_maneuvers as f64,
            ),
            (
                "limits.max_text_len",
                l.max_text_len as f64,
                s.max_text_len as f64,
            ),
        ];
        for (name, now, at_start) in limits {
            if now > at_start {
                return Some(format!(
                    "{name} {now} is above its start-up value {at_start}: a running bridge only tightens its limits"
                ));
            }
        }
        if start.watchdog_enabled && !self.watchdog_enabled {
            return Some(
                "watchdog.enabled: the watchdog cannot be switched off while the bridge runs"
                    .into(),
            );
        }
        if self.watchdog_timeout_s > start.watchdog_timeout_s {
            return Some(format!(
                "watchdog.timeout_s {} is above its start-up value {}: a running bridge only shortens it",
                self.watchdog_timeout_s, start.watchdog_timeout_s
            ));
        }
        None
    }
}

impl BridgeLiveParams {
    /// The live values after the accepted `set_parameters` of a whole batch (the
    /// table checked each type and range), with the watchdog timeout to set; `Err`
    /// refuses the batch - all of it - when one change is not a run-time parameter,
    /// or the result loosens the start-up configuration `settings`
    /// ([`BridgeLiveParams::loosens`]) or breaks a cross-check (nothing changes
    /// then).
    pub fn changed(
        &self,
        batch: &[(String, V)],
        settings: &NodeSettings,
    ) -> Result<(BridgeLiveParams, std::time::Duration), String> {
        let mut live = self.clone();
        for (name, value) in batch {
            if !live.apply(name, value) {
                return Err(format!("{name} cannot change while the bridge runs"));
            }
        }
        if let Some(why) = live.loosens(&BridgeLiveParams::from_settings(settings)) {
            return Err(why);
        }
        if live.limits.max_speed_mps < settings.watchdog.speed_mps {
            return Err(format!(
                "limits.max_speed_mps {} would be below watchdog.speed_mps {}",
                live.limits.max_speed_mps, settings.watchdog.speed_mps
            ));
        }
        let timeout = std::time::Duration::try_from_secs_f64(live.watchdog_timeout_s)
            .map_err(|e| format!("watchdog.timeout_s: {e}"))?;
        Ok((live, timeout))
    }
}

const AT_START: &str = "fixed when the node starts (restart the bridge to change it)";

fn f(from: f64, to: f64) -> Range {
    Range::Float { from, to }
}

/// The declared parameters of the bridge node configured by `s`.
pub fn table(s: &NodeSettings) -> ParamTable {
    let l = &s.limits;
    let w = &s.watchdog;
    let d = |x: f32| V::Double(f64::from(x));
    let link = &s.link;
    let secs = |x: std::time::Duration| V::Double(x.as_secs_f64());
    let mut specs = vec![
        ParamSpec::fixed(
            "link",
            "IMC link URL of the vehicle (tcp://host:port or udp://host:port)",
            V::String(link.url.to_string()),
            AT_START,
        ),
        ParamSpec::fixed(
            "imc_id",
            "the bridge's own IMC address on this link (CCU range 0x4000-0x5FFF)",
            V::Integer(i64::from(link.own_imc_id)),
            AT_START,
        ),
        ParamSpec::fixed(
            "vehicle_imc_id",
            "the vehicle's IMC address as configured (-1: learnt from its packets)",
            V::Integer(link.vehicle_imc_id.map_or(-1, i64::from)),
            AT_START,
        ),
        ParamSpec::fixed(
            "system_name",
            "the bridge's IMC system name on this link",
            V::String(link.own_name.clone()),
            AT_START,
        ),
        ParamSpec::fixed(
            "publish_raw",
            "publish every IMC frame on imc/raw",
            V::Boolean(s.publish_raw),
            "the imc/raw publisher exists or not from start-up",
        ),
        ParamSpec::dynamic(
            "request_timeout_s",
            "default wait of the plan_control service for the vehicle's final reply, s",
            V::Double(s.request_timeout_s),
            f(0.001, 3600.0),
        ),
        ParamSpec::dynamic(
            "limits.max_speed_mps",
            "largest speed a request may ask, m/s",
            d(l.max_speed_mps),
            f(0.0, 100.0),
        ),
        ParamSpec::dynamic(
            "limits.max_speed_rpm",
            "largest speed a request may ask, RPM",
            d(l.max_speed_rpm),
            f(0.0, 100_000.0),
        ),
        ParamSpec::dynamic(
            "limits.max_speed_percent",
            "largest speed a request may ask, %",
            d(l.max_speed_percent),
            f(0.0, 100.0),
        ),
        ParamSpec::dynamic(
            "limits.max_depth_m",
            "deepest z a request may ask (Z_UNITS_DEPTH), m",
            d(l.max_depth_m),
            f(0.0, 12_000.0),
        ),
        ParamSpec::dynamic(
            "limits.max_altitude_m",
            "largest z a request may ask (Z_UNITS_ALTITUDE), m",
            d(l.max_altitude_m),
            f(0.0, 12_000.0),
        ),
        ParamSpec::dynamic(
            "limits.max_radius_m",
            "largest loiter / station-keeping radius a request may ask, m",
            d(l.max_radius_m),
            f(0.0, 1.0e6),
        ),
        ParamSpec::dynamic(
            "limits.max_maneuvers",
            "most maneuvers in one plan",
            V::Integer(l.max_maneuvers as i64),
            Range::Integer {
                from: 1,
                to: 100_000,
            },
        ),
        ParamSpec::dynamic(
            "limits.max_text_len",
            "longest id or text field of a request, bytes",
            V::Integer(l.max_text_len as i64),
            Range::Integer {
                from: 1,
                to: 65_535,
            },
        ),
        ParamSpec::dynamic(
            "watchdog.enabled",
            "park the vehicle when the coordinator falls silent during a mission",
            V::Boolean(w.enabled),
            Range::None,
        ),
        ParamSpec::dynamic(
            "watchdog.timeout_s",
            "park after this long without the coordinator's status, s",
            V::Double(w.timeout_s),
            f(0.1, 3600.0),
        ),
        ParamSpec::fixed(
            "watchdog.action",
            "what parking does: station_keeping or stop",
            V::String(
                match w.action {
                    ParkAction::StationKeeping => "station_keeping",
                    ParkAction::Stop => "stop",
                }
                .into(),
            ),
            AT_START,
        ),
        ParamSpec::fixed(
            "watchdog.radius_m",
            "station-keeping radius when parking, m",
            d(w.radius_m),
            AT_START,
        ),
        ParamSpec::fixed(
            "watchdog.speed_mps",
            "station-keeping speed when parking, m/s",
            d(w.speed_mps),
            AT_START,
        ),
        ParamSpec::fixed(
            "watchdog.status_topic",
            "the coordinator's status topic the watchdog listens to",
            V::String(w.status_topic.clone()),
            "the subscription is created at start-up",
        ),
        ParamSpec::fixed(
            "link.rx_timeout_s",
            "link: silence after which the link counts as down, s",
            secs(link.rx_timeout),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.heartbeat_period_s",
            "link: Heartbeat period, s",
            secs(link.heartbeat_period),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.announce_period_s",
            "link: Announce period, s",
            secs(link.announce_period),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.backoff_min_s",
            "link: first reconnection delay, s",
            secs(link.backoff_min),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.backoff_max_s",
            "link: longest reconnection delay, s",
            secs(link.backoff_max),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.connect_timeout_s",
            "link: TCP connect timeout, s",
            secs(link.connect_timeout),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.write_timeout_s",
            "link: write timeout, s",
            secs(link.write_timeout),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.silence_timeout_s",
            "link: reconnect after this long without a packet, s",
            secs(link.silence_timeout),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.request_retry_period_s",
            "link: request retransmission period, s",
            secs(link.request_retry_period),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.request_deadline_s",
            "link: give up a request after this long, s",
            secs(link.request_deadline),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.packet_capacity",
            "link: queued packets per direction",
            V::Integer(link.packet_capacity as i64),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.state_period_s",
            "link: period of the link state report, s",
            secs(link.state_period),
            AT_START,
        ),
        ParamSpec::fixed(
            "link.own_entity",
            "link: the bridge's IMC entity id",
            V::Integer(i64::from(link.own_entity)),
            AT_START,
        ),
    ];
    if let Some(o) = s.odom_origin {
        let (lat, lon, h) = (o.lat_deg(), o.lon_deg(), o.height);
        specs.push(ParamSpec::fixed(
            "odom_origin.lat_deg",
            "latitude of the odom frame origin, deg",
            V::Double(lat),
            AT_START,
        ));
        specs.push(ParamSpec::fixed(
            "odom_origin.lon_deg",
            "longitude of the odom frame origin, deg",
            V::Double(lon),
            AT_START,
        ));
        specs.push(ParamSpec::fixed(
            "odom_origin.height_m",
            "height of the odom frame origin above the ellipsoid, m",
            V::Double(h),
            AT_START,
        ));
    }
    ParamTable::new(specs)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::ros::bridge::config::{BridgeDefaults, BridgeVehicle};

    fn settings() -> NodeSettings {
        BridgeDefaults::default()
            .node_settings(&BridgeVehicle {
                name: "lauv_1".into(),
                link: "tcp://127.0.0.1:6006".into(),
                bridge_imc_id: 0x4001,
                vehicle_imc_id: None,
                limits: None,
                publish_raw: None,
                fence: None,
            })
            .unwrap()
    }

    #[test]
    fn a_change_is_checked_against_the_start_and_the_park_speed() {
        let s = settings();
        let start = BridgeLiveParams::from_settings(&s);
        let (live, timeout) = start
            .changed(&[("watchdog.timeout_s".into(), V::Double(2.5))], &s)
            .unwrap();
        assert_eq!(timeout, std::time::Duration::from_millis(2500));
        assert_eq!(live.watchdog_timeout_s, 2.5);
        assert_eq!(live.limits, start.limits);
        // Read-only, looser than at start, or below the park speed: refused.
        let e = start
            .changed(&[("link".into(), V::String("x".into()))], &s)
            .unwrap_err();
        assert!(e.contains("cannot change"), "{e}");
        let e = start
            .changed(&[("limits.max_speed_mps".into(), V::Double(100.0))], &s)
            .unwrap_err();
        assert!(e.contains("start-up value"), "{e}");
        let below = f64::from(s.watchdog.speed_mps) / 2.0;
        let e = start
            .changed(&[("limits.max_speed_mps".into(), V::Double(below))], &s)
            .unwrap_err();
        assert!(e.contains("below watchdog.speed_mps"), "{e}");
    }

    #[test]
    fn a_running_bridge_only_tightens_its_safety_settings() {
        let s = settings();
        let start = BridgeLiveParams::from_settings(&s);
        let mut tighter = start.clone();
        assert!(tighter.apply("limits.max_speed_mps", &V::Double(1.0)));
        assert!(tighter.apply("watchdog.timeout_s", &V::Double(2.0)));
        assert_eq!(tighter.loosens(&start), None);
        let mut faster = start.clone();
        assert!(faster.apply("limits.max_speed_mps", &V::Double(100.0)));
        assert!(
            faster
                .loosens(&start)
                .unwrap()
                .contains("limits.max_speed_mps")
        );
        let mut off = start.clone();
        assert!(off.apply("watchdog.enabled", &V::Boolean(false)));
        assert!(off.loosens(&start).unwrap().contains("watchdog.enabled"));
        let mut slow = start.clone();
        assert!(slow.apply("watchdog.timeout_s", &V::Double(3600.0)));
        assert!(slow.loosens(&start).unwrap().contains("watchdog.timeout_s"));
    }

    #[test]
    fn every_dynamic_parameter_applies_and_every_fixed_one_refuses() {
        let s = settings();
        let t = table(&s);
        let mut live = BridgeLiveParams::from_settings(&s);
        for name in t.names() {
            let spec = t.spec(&name).unwrap();
            if spec.read_only.is_some() {
                assert!(t.check(&name, &spec.value).is_err(), "{name} must refuse");
                assert!(
                    !live.apply(&name, &spec.value),
                    "{name} is no run-time parameter"
                );
            } else {
                let v = t.check(&name, &spec.value).unwrap();
                assert!(live.apply(&name, &v), "{name} must apply");
            }
        }
        assert_eq!(
            live,
            BridgeLiveParams::from_settings(&s),
            "applying the current values changes nothing"
        );
        let v = t.check("watchdog.timeout_s", &V::Double(2.5)).unwrap();
        assert!(live.apply("watchdog.timeout_s", &v));
        assert_eq!(live.watchdog_timeout_s, 2.5);
        let v = t.check("limits.max_depth_m", &V::Integer(20)).unwrap();
        assert!(live.apply("limits.max_depth_m", &v));
        assert_eq!(live.limits.max_depth_m, 20.0);
    }

    #[test]
    fn values_mirror_the_settings() {
        let t = table(&settings());
        let g = t.get(&["link".into(), "imc_id".into(), "watchdog.timeout_s".into()]);
        assert_eq!(g[0].string_value, "tcp://127.0.0.1:6006");
        assert_eq!(g[1].int_value, 0x4001);
        assert_eq!(g[2].double_value, 5.0);
        assert!(t.names().len() >= 30);
    }
}
