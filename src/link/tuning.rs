//! [`LinkTuning`]: the timing knobs of [`LinkConfig`] as a serde section (seconds as
//! numbers), for configuration files that embed a `link:` block. Every key is optional;
//! unknown keys are errors. A commented example: `config/link_tuning.example.yaml`.

use std::time::Duration;

use serde::Deserialize;

use crate::link::config::LinkConfig;
use crate::link::error::LinkError;

/// Optional overrides of [`LinkConfig`]'s timing and buffer fields.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct LinkTuning {
    /// [`LinkConfig::own_entity`].
    pub own_entity: Option<u8>,
    /// [`LinkConfig::rx_timeout`], seconds.
    pub rx_timeout_s: Option<f64>,
    /// [`LinkConfig::heartbeat_period`], seconds.
    pub heartbeat_period_s: Option<f64>,
    /// [`LinkConfig::announce_period`], seconds.
    pub announce_period_s: Option<f64>,
    /// [`LinkConfig::backoff_min`], seconds.
    pub backoff_min_s: Option<f64>,
    /// [`LinkConfig::backoff_max`], seconds.
    pub backoff_max_s: Option<f64>,
    /// [`LinkConfig::connect_timeout`], seconds.
    pub connect_timeout_s: Option<f64>,
    /// [`LinkConfig::write_timeout`], seconds.
    pub write_timeout_s: Option<f64>,
    /// [`LinkConfig::silence_timeout`], seconds.
    pub silence_timeout_s: Option<f64>,
    /// [`LinkConfig::request_retry_period`], seconds.
    pub request_retry_period_s: Option<f64>,
    /// [`LinkConfig::request_deadline`], seconds.
    pub request_deadline_s: Option<f64>,
    /// [`LinkConfig::packet_capacity`], packets.
    pub packet_capacity: Option<usize>,
    /// [`LinkConfig::state_period`], seconds.
    pub state_period_s: Option<f64>,
}

fn seconds(field: &'static str, value: f64) -> Result<Duration, LinkError> {
    Duration::try_from_secs_f64(value).map_err(|_| LinkError::InvalidConfig {
        field,
        reason: format!("{value} is not a duration in seconds (finite, >= 0)"),
    })
}

impl LinkTuning {
    /// Apply the overrides given to `config`, then validate it. On error `config` is left
    /// unchanged.
    pub fn apply(&self, config: &mut LinkConfig) -> Result<(), LinkError> {
        let mut c = config.clone();
        let durations: [(&'static str, Option<f64>, &mut Duration); 11] = [
            ("rx_timeout_s", self.rx_timeout_s, &mut c.rx_timeout),
            (
                "heartbeat_period_s",
                self.heartbeat_period_s,
                &mut c.heartbeat_period,
            ),
            (
                "announce_period_s",
                self.announce_period_s,
                &mut c.announce_period,
            ),
            ("backoff_min_s", self.backoff_min_s, &mut c.backoff_min),
            ("backoff_max_s", self.backoff_max_s, &mut c.backoff_max),
            (
                "connect_timeout_s",
                self.connect_timeout_s,
                &mut c.connect_timeout,
            ),
            (
                "write_timeout_s",
                self.write_timeout_s,
                &mut c.write_timeout,
            ),
            (
                "silence_timeout_s",
                self.silence_timeout_s,
                &mut c.silence_timeout,
            ),
            (
                "request_retry_period_s",
                self.request_retry_period_s,
                &mut c.request_retry_period,
            ),
            (
                "request_deadline_s",
                self.request_deadline_s,
                &mut c.request_deadline,
            ),
            ("state_period_s", self.state_period_s, &mut c.state_period),
        ];
        for (field, value, slot) in durations {
            if let Some(v) = value {
                *slot = seconds(field, v)?;
            }
        }
        if let Some(e) = self.own_entity {
            c.own_entity = e;
        }
        if let Some(n) = self.packet_capacity {
            c.packet_capacity = n;
        }
        c.validate()?;
        *config = c;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn base() -> LinkConfig {
        LinkConfig::new(
            "tcp://127.0.0.1:6006".parse().unwrap(),
            0x4001,
            "ros2-bridge",
        )
    }

    #[test]
    fn example_file_parses_and_applies() {
        let text = include_str!("../../config/link_tuning.example.yaml");
        let tuning: LinkTuning = serde_yaml::from_str(text).unwrap();
        let mut c = base();
        tuning.apply(&mut c).unwrap();
        assert_eq!(c.rx_timeout, Duration::from_secs(3));
        assert_eq!(c.request_deadline, Duration::from_secs(10));
        assert_eq!(c.backoff_min, Duration::from_millis(250));
    }

    #[test]
    fn overrides_apply_and_bad_values_change_nothing() {
        let t: LinkTuning = serde_yaml::from_str("rx_timeout_s: 1.5\npacket_capacity: 16").unwrap();
        let mut c = base();
        t.apply(&mut c).unwrap();
        assert_eq!(c.rx_timeout, Duration::from_millis(1500));
        assert_eq!(c.packet_capacity, 16);
        let before = c.clone();
        for bad in [
            "heartbeat_period_s: -1",
            "announce_period_s: 60",
            "rx_timeout_s: .nan",
        ] {
            let t: LinkTuning = serde_yaml::from_str(bad).unwrap();
            assert!(
                matches!(t.apply(&mut c), Err(LinkError::InvalidConfig { .. })),
                "{bad}"
            );
            assert_eq!(c, before);
        }
        assert!(serde_yaml::from_str::<LinkTuning>("rx_timeout: 3").is_err());
    }
}
