//! `LinkState` and `/diagnostics` messages from the link's state (pure).

use crate::link;
use crate::ros::msg;
use crate::ros::std_types::{DiagnosticStatus, KeyValue, RosHeader};

/// The `link` topic message.
pub fn link_state(
    vehicle: &str,
    bridge_imc_id: u16,
    s: &link::LinkSnapshot,
    header: RosHeader,
) -> msg::LinkState {
    let c = &s.counters;
    msg::LinkState {
        header,
        vehicle: vehicle.to_string(),
        url: s.url.to_string(),
        connected: s.connected,
        up: s.up,
        vehicle_name: s.vehicle_name.clone().unwrap_or_default(),
        vehicle_imc_id: s.vehicle_imc_id.unwrap_or(0xFFFF),
        bridge_imc_id,
        last_rx_age: s.last_rx_age_s.unwrap_or(-1.0),
        rx_packets: c.rx_packets,
        tx_packets: c.tx_packets,
        crc_errors: c.crc_errors,
        resync_bytes: c.resync_bytes,
        reconnects: c.reconnects,
        retries: c.retries,
    }
}

/// Whether the change from `a` to `b` is worth an immediate `link` publication
/// (counters alone are published at the 1 Hz tick).
pub fn significant_change(a: &link::LinkSnapshot, b: &link::LinkSnapshot) -> bool {
    a.connected != b.connected
        || a.up != b.up
        || a.vehicle_imc_id != b.vehicle_imc_id
        || a.vehicle_name != b.vehicle_name
}

/// Extra facts of the bridge shown in its diagnostic status.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BridgeFacts {
    /// The coordinator watchdog is armed.
    pub watchdog_armed: bool,
    /// Why the vehicle was last parked by the watchdog, if it was.
    pub parked: Option<String>,
    /// Requests rejected by validation.
    pub rejected_requests: u64,
}

/// One `/diagnostics` status for the vehicle link: OK when data flows, WARN
/// when connected but silent or parked by the watchdog, ERROR when disconnected.
pub fn diagnostic_status(
    vehicle: &str,
    s: &link::LinkSnapshot,
    facts: &BridgeFacts,
) -> DiagnosticStatus {
    let (level, message) = if !s.connected {
        (
            DiagnosticStatus::ERROR,
            format!(
                "not connected{}",
                s.last_error
                    .as_ref()
                    .map(|e| format!(": {e}"))
                    .unwrap_or_default()
            ),
        )
    } else if !s.up {
        (
            DiagnosticStatus::WARN,
            "connected, no data from the vehicle".to_string(),
        )
    } else if let Some(p) = &facts.parked {
        (DiagnosticStatus::WARN, format!("vehicle parked: {p}"))
    } else {
        (DiagnosticStatus::OK, "link up".to_string())
    };
    let c = &s.counters;
    let kv = |k: &str, v: String| KeyValue {
        key: k.to_string(),
        value: v,
    };
    DiagnosticStatus {
        level,
        name: format!("imc_bridge: {vehicle} link"),
        message,
        hardware_id: match (&s.vehicle_name, s.vehicle_imc_id) {
            (Some(n), Some(id)) => format!("{n} (0x{id:04X})"),
            (None, Some(id)) => format!("0x{id:04X}"),
            (Some(n), None) => n.clone(),
            (None, None) => s.url.to_string(),
        },
        values: vec![
            kv("url", s.url.to_string()),
            kv("connected", s.connected.to_string()),
            kv("up", s.up.to_string()),
            kv(
                "last_rx_age_s",
                s.last_rx_age_s
                    .map(|a| format!("{a:.3}"))
                    .unwrap_or_else(|| "never".into()),
            ),
            kv("rx_packets", c.rx_packets.to_string()),
            kv("tx_packets", c.tx_packets.to_string()),
            kv("crc_errors", c.crc_errors.to_string()),
            kv("resync_bytes", c.resync_bytes.to_string()),
            kv("decode_errors", c.decode_errors.to_string()),
            kv("reconnects", c.reconnects.to_string()),
            kv("retries", c.retries.to_string()),
            kv("requests_failed", c.requests_failed.to_string()),
            kv("rejected_requests", facts.rejected_requests.to_string()),
            kv("watchdog_armed", facts.watchdog_armed.to_string()),
        ],
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn state() -> link::LinkSnapshot {
        link::LinkSnapshot::new("tcp://127.0.0.1:6006".parse().unwrap())
    }

    #[test]
    fn levels_follow_the_link() {
        let f = BridgeFacts::default();
        let mut s = state();
        assert_eq!(
            diagnostic_status("v", &s, &f).level,
            DiagnosticStatus::ERROR
        );
        s.connected = true;
        assert_eq!(diagnostic_status("v", &s, &f).level, DiagnosticStatus::WARN);
        s.up = true;
        assert_eq!(diagnostic_status("v", &s, &f).level, DiagnosticStatus::OK);
        let parked = BridgeFacts {
            parked: Some("coordinator silent".into()),
            ..f
        };
        assert_eq!(
            diagnostic_status("v", &s, &parked).level,
            DiagnosticStatus::WARN
        );
    }

    #[test]
    fn link_state_copies_the_counters() {
        let mut s = state();
        s.counters.rx_packets = 5;
        s.counters.crc_errors = 2;
        s.vehicle_imc_id = Some(0xD1);
        let m = link_state("v", 0x4001, &s, RosHeader::default());
        assert_eq!(
            (
                m.rx_packets,
                m.crc_errors,
                m.vehicle_imc_id,
                m.bridge_imc_id
            ),
            (5, 2, 0xD1, 0x4001)
        );
        assert_eq!(m.last_rx_age, -1.0);
        let mut t = s.clone();
        assert!(!significant_change(&s, &t));
        t.counters.rx_packets = 6;
        assert!(!significant_change(&s, &t));
        t.up = true;
        assert!(significant_change(&s, &t));
    }
}
