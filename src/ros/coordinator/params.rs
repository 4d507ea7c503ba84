//! The coordinator node's declared ROS parameters: every option its flags set,
//! with descriptions and ranges. The loop rate, the request and telemetry
//! timeouts and the trail length may change at run time
//! ([`CoordinatorLiveParams`]: the loop reads them every tick); the rest shaped
//! the process at start-up (the mission file, the headless driver, the frames,
//! the DDS domain) and is read-only, with the reason.

use std::sync::{Arc, Mutex, PoisonError};

use ros2_client::{Node, ParameterValue as V};

use super::node::CoordinatorOptions;
use crate::ros::param_services::{self, ApplyHook};
use crate::ros::params::{ParamSpec, ParamTable, Range};

/// Why a start-up option is read-only.
pub const AT_START: &str = "fixed when the coordinator starts (restart it to change it)";

/// The settings the running loop reads on every tick, so a `set_parameters`
/// takes effect at the next one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinatorLiveParams {
    /// Control loop and status rate, Hz.
    pub rate_hz: f64,
    /// A request not answered within this long is failed, s.
    pub reply_timeout: f64,
    /// Telemetry older than this counts as link down, s.
    pub telemetry_timeout: f64,
    /// Trail length on `/formation/markers`, s.
    pub trail_s: f64,
}

impl CoordinatorLiveParams {
    /// The start-up values.
    pub fn from_options(o: &CoordinatorOptions) -> CoordinatorLiveParams {
        CoordinatorLiveParams {
            rate_hz: o.rate_hz,
            reply_timeout: o.core.reply_timeout,
            telemetry_timeout: o.core.telemetry_timeout,
            trail_s: o.trail_s,
        }
    }

    /// Applies one accepted parameter (as [`ParamTable::check`] returned it).
    /// `false` when `name` is not a run-time parameter (nothing changes).
    pub fn apply(&mut self, name: &str, v: &V) -> bool {
        match (name, v) {
            ("rate", V::Double(d)) => self.rate_hz = *d,
            ("reply_timeout", V::Double(d)) => self.reply_timeout = *d,
            ("telemetry_timeout", V::Double(d)) => self.telemetry_timeout = *d,
            ("trail", V::Double(d)) => self.trail_s = *d,
            _ => return false,
        }
        true
    }

    /// Applies a whole accepted batch, or nothing: `Err` names the first
    /// parameter that cannot change at run time.
    pub fn apply_all(&self, batch: &[(String, V)]) -> Result<CoordinatorLiveParams, String> {
        let mut next = *self;
        for (name, v) in batch {
            if !next.apply(name, v) {
                return Err(format!("{name} cannot change while the coordinator runs"));
            }
        }
        Ok(next)
    }
}

/// A read-only parameter mirroring a start-up flag (the executable declares
/// those that [`CoordinatorOptions`] does not hold, e.g. `--summary`).
pub fn startup(name: &str, description: &str, value: V) -> ParamSpec {
    ParamSpec::fixed(name, description, value, AT_START)
}

/// The declared parameters: the run-time ones from `o`, then `o.startup_params`.
pub fn table(o: &CoordinatorOptions) -> ParamTable {
    let f = |from, to| Range::Float { from, to };
    let mut specs = vec![
        ParamSpec::dynamic(
            "rate",
            "control loop and /formation/status rate, Hz (the bridges' watchdog heartbeat)",
            V::Double(o.rate_hz),
            f(1.0, 100.0),
        ),
        ParamSpec::dynamic(
            "reply_timeout",
            "a request not answered within this long is failed, s",
            V::Double(o.core.reply_timeout),
            f(1.0, 3600.0),
        ),
        ParamSpec::dynamic(
            "telemetry_timeout",
            "a member whose telemetry is older than this counts as link down, s",
            V::Double(o.core.telemetry_timeout),
            f(0.1, 600.0),
        ),
        ParamSpec::dynamic(
            "trail",
            "length of the vehicles' trails on /formation/markers, s",
            V::Double(o.trail_s),
            f(1.0, 86_400.0),
        ),
        startup(
            "frame_prefix",
            "prepended to the TF frame ids (map, formation) and to /map_origin",
            V::String(o.frame_prefix.clone()),
        ),
    ];
    specs.extend(o.startup_params.iter().cloned());
    ParamTable::new(specs)
}

/// Declares the parameters of `node` (created with
/// `start_parameter_services(false)`) and serves them; the returned
/// [`CoordinatorLiveParams`] is what accepted sets change, for the loop to read.
pub fn spawn(
    node: &mut Node,
    o: &CoordinatorOptions,
) -> Result<Arc<Mutex<CoordinatorLiveParams>>, String> {
    let live = Arc::new(Mutex::new(CoordinatorLiveParams::from_options(o)));
    let hook_live = live.clone();
    let apply: ApplyHook = Arc::new(move |batch| {
        let mut l = hook_live.lock().unwrap_or_else(PoisonError::into_inner);
        *l = l.apply_all(batch)?;
        for (name, v) in batch {
            tracing::info!("formation_coordinator: parameter {name} set to {v:?}");
        }
        Ok(())
    });
    // The service tasks live as long as the runtime, as the node's other loops.
    drop(param_services::spawn(
        node,
        Arc::new(Mutex::new(table(o))),
        apply,
    )?);
    Ok(live)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn opts() -> CoordinatorOptions {
        CoordinatorOptions {
            startup_params: vec![startup(
                "mission",
                "mission file",
                V::String("m.yaml".into()),
            )],
            ..CoordinatorOptions::default()
        }
    }

    #[test]
    fn every_dynamic_parameter_applies_and_every_fixed_one_refuses() {
        let o = opts();
        let t = table(&o);
        let live = CoordinatorLiveParams::from_options(&o);
        assert!(t.names().contains(&"mission".to_string()));
        for name in t.names() {
            let spec = t.spec(&name).unwrap();
            if spec.read_only.is_some() {
                let e = t.check(&name, &spec.value).unwrap_err();
                assert!(e.contains("restart"), "{name}: {e}");
                assert!(
                    live.apply_all(&[(name.clone(), spec.value.clone())])
                        .is_err()
                );
            } else {
                let v = t.check(&name, &spec.value).unwrap();
                assert_eq!(live.apply_all(&[(name.clone(), v)]), Ok(live), "{name}");
            }
        }
    }

    #[test]
    fn a_batch_applies_whole_or_not_at_all() {
        let live = CoordinatorLiveParams::from_options(&opts());
        let next = live
            .apply_all(&[
                ("rate".into(), V::Double(5.0)),
                ("reply_timeout".into(), V::Double(12.0)),
            ])
            .unwrap();
        assert_eq!((next.rate_hz, next.reply_timeout), (5.0, 12.0));
        let e = live
            .apply_all(&[
                ("rate".into(), V::Double(5.0)),
                ("mission".into(), V::String("x".into())),
            ])
            .unwrap_err();
        assert!(e.contains("mission"), "{e}");
        assert_eq!(live.rate_hz, 10.0);
    }

    #[test]
    fn ranges_guard_the_heartbeat() {
        let t = table(&opts());
        assert!(t.check("rate", &V::Double(0.1)).is_err());
        assert!(t.check("rate", &V::Double(500.0)).is_err());
        assert_eq!(t.check("rate", &V::Integer(5)), Ok(V::Double(5.0)));
        assert!(t.check("telemetry_timeout", &V::Double(-1.0)).is_err());
    }
}
