//! UDP links to DUNE's UDP transport: discovery, Announce, Heartbeat, and the fixed
//! return port.
//!
//! # What DUNE needs before it sends anything
//!
//! DUNE's UDP transport (port 6002) talks only to *active dynamic nodes*:
//!
//! 1. Our **Announce** must reach its Discovery task on one of the discovery ports
//!    (30100-30104, the first free one; configurable in the URL with `discovery=`), and its
//!    `services` must contain `imc+udp://IP:PORT/` with the IP our datagrams come from and
//!    the port we listen on. The link sends it to every discovery port on the vehicle host,
//!    at session start and then every `announce_period` (at most 10 s), with a fresh header
//!    timestamp (Discovery drops an Announce whose timestamp repeats).
//! 2. Then we must keep sending: the link sends a **Heartbeat** every `heartbeat_period`
//!    (1 s) to the vehicle port. DUNE evaluates contacts every 5 s, so the first datagram
//!    may take ~5 s; a contact without traffic for 30 s goes inactive.
//! 3. DUNE sends to the **announced port**, not to the source port of our datagrams; the
//!    link sends from the same socket it listens on, so they are the same anyway.
//!
//! # The return port is fixed per IMC address
//!
//! DUNE's node table is insert-only: the *first* Announce it sees from an IMC address fixes
//! that address's service list, and so the port DUNE sends to, for the life of the DUNE
//! process. A client restarted with the same `own_imc_id` but another UDP port is not
//! re-learnt: DUNE keeps sending to the old port. Hence:
//!
//! * give anything that may restart a fixed port (`udp://HOST:6002?local_port=6001`);
//! * without `local_port`, the link binds an ephemeral port once and keeps it for all its
//!   own rebinds, which only helps while the same process lives;
//! * two links with the same `own_imc_id` to one DUNE cannot both work; use distinct ids.
//!
//! # Sessions
//!
//! A UDP "session" is one bound socket. It ends on a socket error or after
//! `silence_timeout` without any packet; the link then rebinds the same port and announces
//! again at once (which is what a restarted DUNE needs), counting a reconnect.

use std::net::IpAddr;

use crate::imc::{Announce, Plaintext, SystemType};

/// The `services` entry that tells DUNE where to send: `imc+udp://IP:PORT/`.
pub fn services_uri(ip: IpAddr, port: u16) -> String {
    match ip {
        IpAddr::V4(v4) => format!("imc+udp://{v4}:{port}/"),
        IpAddr::V6(v6) => format!("imc+udp://[{v6}]:{port}/"),
    }
}

/// Our Announce: a CCU named `own_name`, no owner, position unknown, `services` as given.
pub fn announce(own_name: &str, services: &str) -> Announce {
    Announce {
        sys_name: Plaintext::from(own_name),
        sys_type: SystemType::CCU,
        owner: 0xFFFF,
        lat: 0.0,
        lon: 0.0,
        height: 0.0,
        services: Plaintext::from(services),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::imc::{Header, Packet};

    #[test]
    fn services_uri_forms() {
        assert_eq!(
            services_uri("127.0.0.1".parse().unwrap(), 6001),
            "imc+udp://127.0.0.1:6001/"
        );
        assert_eq!(
            services_uri("::1".parse().unwrap(), 6001),
            "imc+udp://[::1]:6001/"
        );
    }

    #[test]
    fn announce_matches_protocol_test_vector() {
        // imc-protocol.md section 11: Announce "ros2-bridge", services imc+udp://127.0.0.1:6001/.
        let a = announce(
            "ros2-bridge",
            &services_uri("127.0.0.1".parse().unwrap(), 6001),
        );
        let header = Header {
            timestamp: 1_700_000_000.0,
            src: 0x4001,
            src_ent: 0xFF,
            dst: 0xFFFF,
            dst_ent: 0xFF,
        };
        let bytes = Packet::new(header, a).to_bytes().unwrap();
        let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(
            hex,
            "54fe97003f0000000040fc54d9410140ffffffff0b00726f73322d62726964676500ffff00000000000000000000000000000000000000001900696d632b7564703a2f2f3132372e302e302e313a363030312f4e85"
        );
    }
}
