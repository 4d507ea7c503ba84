//! [`LinkConfig`]: everything a link needs, with defaults in one place.

use std::time::Duration;

use crate::link::error::LinkError;
use crate::link::url::LinkUrl;

/// First IMC address of the CCU range (DUNE treats top nibble 4 or 5 as a CCU).
pub const CCU_FIRST: u16 = 0x4000;
/// Last IMC address of the CCU range.
pub const CCU_LAST: u16 = 0x5FFF;
/// Longest system name we accept for ourselves.
pub const MAX_NAME_LEN: usize = 64;
/// Longest Announce period (DUNE and Neptus re-announce every 10 s).
pub const MAX_ANNOUNCE_PERIOD: Duration = Duration::from_secs(10);

/// Configuration of one link (build it with [`LinkConfig::new`], then adjust fields).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkConfig {
    /// Where the vehicle is.
    pub url: LinkUrl,
    /// Our IMC address, in the CCU range 0x4000-0x5FFF (avoid 0x4000 if Neptus may run).
    pub own_imc_id: u16,
    /// Our system name (in our Announce).
    pub own_name: String,
    /// Our entity id in `src_ent` (default 0xFF, "unknown/any").
    pub own_entity: u8,
    /// The vehicle's IMC address, if known (otherwise learned; see [`crate::link::identity`]).
    pub vehicle_imc_id: Option<u16>,
    /// The vehicle's system name, if known (otherwise learned).
    pub vehicle_name: Option<String>,
    /// The link is up while a packet arrived within this (default 3 s).
    pub rx_timeout: Duration,
    /// Heartbeat period (default 1 s, like Neptus).
    pub heartbeat_period: Duration,
    /// Announce period for UDP links (default 10 s, at most 10 s).
    pub announce_period: Duration,
    /// First reconnect delay (default 250 ms).
    pub backoff_min: Duration,
    /// Longest reconnect delay (default 10 s).
    pub backoff_max: Duration,
    /// Give up a TCP connect after this (default 5 s).
    pub connect_timeout: Duration,
    /// Give up a socket write after this and end the session (default 5 s, like DUNE).
    pub write_timeout: Duration,
    /// End the session and reconnect (TCP) or rebind and re-announce (UDP) after this long
    /// without any packet (default 10 s; DUNE sends several messages per second).
    pub silence_timeout: Duration,
    /// Resend an unanswered request after this (default 1 s).
    pub request_retry_period: Duration,
    /// Report a request as failed if not acknowledged within this (default 10 s).
    pub request_deadline: Duration,
    /// Packets buffered per subscriber before a slow one starts losing them (default 1024).
    pub packet_capacity: usize,
    /// Longest interval between two state publications while counters move (default 250 ms).
    pub state_period: Duration,
}

impl LinkConfig {
    /// A configuration with the defaults listed on each field.
    pub fn new(url: LinkUrl, own_imc_id: u16, own_name: impl Into<String>) -> Self {
        LinkConfig {
            url,
            own_imc_id,
            own_name: own_name.into(),
            own_entity: 0xFF,
            vehicle_imc_id: None,
            vehicle_name: None,
            rx_timeout: Duration::from_secs(3),
            heartbeat_period: Duration::from_secs(1),
            announce_period: Duration::from_secs(10),
            backoff_min: Duration::from_millis(250),
            backoff_max: Duration::from_secs(10),
            connect_timeout: Duration::from_secs(5),
            write_timeout: Duration::from_secs(5),
            silence_timeout: Duration::from_secs(10),
            request_retry_period: Duration::from_secs(1),
            request_deadline: Duration::from_secs(10),
            packet_capacity: 1024,
            state_period: Duration::from_millis(250),
        }
    }

    /// Check every field; [`LinkError::InvalidConfig`] names the first bad one.
    pub fn validate(&self) -> Result<(), LinkError> {
        let bad =
            |field: &'static str, reason: String| Err(LinkError::InvalidConfig { field, reason });
        if !(CCU_FIRST..=CCU_LAST).contains(&self.own_imc_id) {
            return bad(
                "own_imc_id",
                format!(
                    "0x{:04X} is outside the CCU range 0x{CCU_FIRST:04X}-0x{CCU_LAST:04X}",
                    self.own_imc_id
                ),
            );
        }
        if self.own_name.is_empty() || self.own_name.len() > MAX_NAME_LEN {
            return bad("own_name", format!("must be 1-{MAX_NAME_LEN} bytes"));
        }
        if !self.own_name.chars().all(|c| c.is_ascii_graphic()) {
            return bad("own_name", "must be printable ASCII without spaces".into());
        }
        if let Some(id) = self.vehicle_imc_id
            && (id == self.own_imc_id || id == 0 || id >= 0xFFF0)
        {
            return bad(
                "vehicle_imc_id",
                format!("0x{id:04X} is ours, the announce address or a broadcast/null address"),
            );
        }
        let periods = [
            ("rx_timeout", self.rx_timeout),
            ("heartbeat_period", self.heartbeat_period),
            ("announce_period", self.announce_period),
            ("backoff_min", self.backoff_min),
            ("connect_timeout", self.connect_timeout),
            ("write_timeout", self.write_timeout),
            ("silence_timeout", self.silence_timeout),
            ("request_retry_period", self.request_retry_period),
            ("request_deadline", self.request_deadline),
            ("state_period", self.state_period),
        ];
        for (field, value) in periods {
            if value.is_zero() {
                return bad(field, "must be longer than zero".into());
            }
            if value > Duration::from_secs(24 * 3600) {
                return bad(field, "must be at most a day".into());
            }
        }
        if self.announce_period > MAX_ANNOUNCE_PERIOD {
            return bad(
                "announce_period",
                "must be at most 10 s (DUNE contact refresh)".into(),
            );
        }
        if self.backoff_max < self.backoff_min {
            return bad("backoff_max", "must be at least backoff_min".into());
        }
        if self.packet_capacity == 0 || self.packet_capacity > 1 << 16 {
            return bad("packet_capacity", "must be 1-65536".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn config() -> LinkConfig {
        LinkConfig::new(
            "tcp://127.0.0.1:6006".parse().unwrap(),
            0x4001,
            "ros2-bridge",
        )
    }

    fn field_of(c: &LinkConfig) -> &'static str {
        match c.validate() {
            Err(LinkError::InvalidConfig { field, .. }) => field,
            other => panic!("expected InvalidConfig, got {other:?}"),
        }
    }

    #[test]
    fn defaults_are_valid() {
        let c = config();
        c.validate().unwrap();
        assert_eq!(c.rx_timeout, Duration::from_secs(3));
        assert_eq!(c.heartbeat_period, Duration::from_secs(1));
        assert_eq!(c.announce_period, Duration::from_secs(10));
    }

    #[test]
    fn bad_fields_are_named() {
        let mut c = config();
        c.own_imc_id = 0x00D1;
        assert_eq!(field_of(&c), "own_imc_id");
        c.own_imc_id = 0x6000;
        assert_eq!(field_of(&c), "own_imc_id");
        let mut c = config();
        c.own_name = "has space".into();
        assert_eq!(field_of(&c), "own_name");
        let mut c = config();
        c.vehicle_imc_id = Some(0x4001);
        assert_eq!(field_of(&c), "vehicle_imc_id");
        let mut c = config();
        c.rx_timeout = Duration::ZERO;
        assert_eq!(field_of(&c), "rx_timeout");
        let mut c = config();
        c.announce_period = Duration::from_secs(11);
        assert_eq!(field_of(&c), "announce_period");
        let mut c = config();
        c.backoff_max = Duration::from_millis(1);
        assert_eq!(field_of(&c), "backoff_max");
        let mut c = config();
        c.packet_capacity = 0;
        assert_eq!(field_of(&c), "packet_capacity");
    }
}
