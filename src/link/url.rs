//! Link URLs: where a vehicle is and how to talk to it (pure parsing, no IO).
//!
//! # Syntax
//!
//! ```text
//! tcp://HOST:PORT
//! udp://HOST:PORT[?local_port=N][&discovery=PORT|FIRST-LAST|none][&announce=IPV4:PORT]
//! ```
//!
//! * `HOST` is an IPv4 address, a host name, or an IPv6 address in brackets (`[::1]`).
//! * `tcp://` connects to a DUNE TCP server transport (the LAUV BackSeat server is 6006):
//!   raw IMC frames both ways, no handshake, no query parameters.
//! * `udp://` talks to DUNE's UDP transport (6002). Query parameters, in any order, each at
//!   most once:
//!   * `local_port=N` (1-65535): the UDP port we bind and announce. Default: an ephemeral
//!     port chosen once and kept for the life of the link (see [`crate::link::udp`] for why
//!     it must stay fixed).
//!   * `discovery=...`: where our Announce goes on the vehicle host: one port, an inclusive
//!     range `FIRST-LAST` (at most 16 ports), or `none` to send no Announce. Default:
//!     DUNE's discovery ports `30100-30104`.
//!   * `announce=IPV4:PORT`: the address our Announce tells the vehicle to send to
//!     (`imc+udp://IPV4:PORT/`) instead of our own socket's. For a UDP relay
//!     (`imc_tool relay`) between us and DUNE: DUNE sends to the announced address, so
//!     announcing the relay's socket makes the vehicle's datagrams go through the relay.
//!     DUNE also only accepts datagrams from the announced IP, which the relay's are.
//!
//! Example: `udp://127.0.0.1:6002?local_port=6001&discovery=30100-30104`.
//!
//! Parse errors are [`LinkError::InvalidUrl`] naming the [`UrlPart`] that is wrong.

use std::fmt;
use std::net::SocketAddrV4;
use std::str::FromStr;

use crate::link::error::{LinkError, UrlPart};

/// DUNE's discovery ports (Transports.Discovery binds the first free one of these).
pub const DUNE_DISCOVERY_PORTS: PortRange = PortRange {
    first: 30100,
    last: 30104,
};

/// Most ports a `discovery=` range may span (an Announce goes to each, every period).
pub const MAX_DISCOVERY_PORTS: u16 = 16;

/// An inclusive range of UDP ports (`first..=last`, `first <= last`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PortRange {
    /// First port of the range.
    pub first: u16,
    /// Last port of the range (inclusive).
    pub last: u16,
}

impl PortRange {
    /// A range of one port.
    pub fn single(port: u16) -> Self {
        PortRange {
            first: port,
            last: port,
        }
    }

    /// Every port of the range, in order.
    pub fn ports(&self) -> impl Iterator<Item = u16> + use<> {
        self.first..=self.last
    }
}

impl fmt::Display for PortRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.first == self.last {
            write!(f, "{}", self.first)
        } else {
            write!(f, "{}-{}", self.first, self.last)
        }
    }
}

/// A parsed link URL (see the [module docs](self) for the syntax).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum LinkUrl {
    /// `tcp://HOST:PORT`: a DUNE TCP server transport.
    Tcp {
        /// Vehicle host (IP address or name; IPv6 without brackets).
        host: String,
        /// Vehicle TCP port.
        port: u16,
    },
    /// `udp://HOST:PORT?...`: DUNE's UDP transport with discovery.
    Udp {
        /// Vehicle host (IP address or name; IPv6 without brackets).
        host: String,
        /// Vehicle UDP port (DUNE: 6002).
        port: u16,
        /// Our fixed local UDP port, if configured.
        local_port: Option<u16>,
        /// Discovery ports on the vehicle host our Announce goes to (`None`: no Announce).
        discovery: Option<PortRange>,
        /// Address announced instead of our socket's (a relay's), if configured.
        announce: Option<SocketAddrV4>,
    },
}

impl LinkUrl {
    /// The vehicle host.
    pub fn host(&self) -> &str {
        match self {
            LinkUrl::Tcp { host, .. } | LinkUrl::Udp { host, .. } => host,
        }
    }

    /// The vehicle port.
    pub fn port(&self) -> u16 {
        match self {
            LinkUrl::Tcp { port, .. } | LinkUrl::Udp { port, .. } => *port,
        }
    }

    /// `"tcp"` or `"udp"`.
    pub fn scheme(&self) -> &'static str {
        match self {
            LinkUrl::Tcp { .. } => "tcp",
            LinkUrl::Udp { .. } => "udp",
        }
    }

    /// `host:port` as a socket address string for the resolver (IPv6 bracketed).
    pub fn authority(&self) -> String {
        format_authority(self.host(), self.port())
    }
}

fn format_authority(host: &str, port: u16) -> String {
    if host.contains(':') {
        format!("[{host}]:{port}")
    } else {
        format!("{host}:{port}")
    }
}

impl fmt::Display for LinkUrl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}://{}", self.scheme(), self.authority())?;
        if let LinkUrl::Udp {
            local_port,
            discovery,
            announce,
            ..
        } = self
        {
            // Only non-default parameters, so Display of a parsed URL parses back equal.
            let mut sep = '?';
            if let Some(p) = local_port {
                write!(f, "{sep}local_port={p}")?;
                sep = '&';
            }
            match discovery {
                Some(range) if *range == DUNE_DISCOVERY_PORTS => {}
                Some(range) => {
                    write!(f, "{sep}discovery={range}")?;
                    sep = '&';
                }
                None => {
                    write!(f, "{sep}discovery=none")?;
                    sep = '&';
                }
            }
            if let Some(a) = announce {
                write!(f, "{sep}announce={a}")?;
            }
        }
        Ok(())
    }
}

impl FromStr for LinkUrl {
    type Err = LinkError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let err = |part: UrlPart, reason: String| LinkError::InvalidUrl {
            url: s.to_owned(),
            part,
            reason,
        };
        let (scheme, rest) = s.split_once("://").ok_or_else(|| {
            err(
                UrlPart::Scheme,
                "missing `://` (expected tcp://HOST:PORT or udp://HOST:PORT)".into(),
            )
        })?;
        let (authority, query) = match rest.split_once('?') {
            Some((a, q)) => (a, Some(q)),
            None => (rest, None),
        };
        let authority = authority.strip_suffix('/').unwrap_or(authority);
        let (host, port) =
            parse_authority(authority).map_err(|(part, reason)| err(part, reason))?;
        match scheme.to_ascii_lowercase().as_str() {
            "tcp" => {
                if query.is_some() {
                    return Err(err(
                        UrlPart::Query,
                        "tcp:// URLs take no query parameters".into(),
                    ));
                }
                Ok(LinkUrl::Tcp { host, port })
            }
            "udp" => {
                let UdpQuery {
                    local_port,
                    discovery,
                    announce,
                } = parse_udp_query(query).map_err(|(part, reason)| err(part, reason))?;
                Ok(LinkUrl::Udp {
                    host,
                    port,
                    local_port,
                    discovery,
                    announce,
                })
            }
            other => Err(err(
                UrlPart::Scheme,
                format!("unknown scheme `{other}` (expected tcp or udp)"),
            )),
        }
    }
}

type PartError = (UrlPart, String);

fn parse_authority(authority: &str) -> Result<(String, u16), PartError> {
    let (host, port) = if let Some(bracketed) = authority.strip_prefix('[') {
        let (host, after) = bracketed
            .split_once(']')
            .ok_or((UrlPart::Host, "unclosed `[` in IPv6 host".to_owned()))?;
        let port = after
            .strip_prefix(':')
            .ok_or((UrlPart::Port, "missing `:PORT` after the host".to_owned()))?;
        if host.parse::<std::net::Ipv6Addr>().is_err() {
            return Err((UrlPart::Host, format!("`{host}` is not an IPv6 address")));
        }
        (host, port)
    } else {
        let (host, port) = authority
            .rsplit_once(':')
            .ok_or((UrlPart::Port, "missing `:PORT` after the host".to_owned()))?;
        if host.is_empty() {
            return Err((UrlPart::Host, "empty host".to_owned()));
        }
        if host.len() > 253 {
            return Err((
                UrlPart::Host,
                "host name longer than 253 characters".to_owned(),
            ));
        }
        let ok = host
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '_');
        if !ok {
            return Err((
                UrlPart::Host,
                format!("`{host}` is not a host name or IPv4 address (IPv6 needs [brackets])"),
            ));
        }
        (host, port)
    };
    let port = parse_port(port).map_err(|reason| (UrlPart::Port, reason))?;
    Ok((host.to_owned(), port))
}

fn parse_port(text: &str) -> Result<u16, String> {
    match text.parse::<u16>() {
        Ok(0) => Err("port 0 is not a vehicle port (expected 1-65535)".to_owned()),
        Ok(p) if text.starts_with('+') => Err(format!("`{text}` is not a port number (got {p})")),
        Ok(p) => Ok(p),
        Err(_) => Err(format!("`{text}` is not a port number 1-65535")),
    }
}

struct UdpQuery {
    local_port: Option<u16>,
    discovery: Option<PortRange>,
    announce: Option<SocketAddrV4>,
}

fn parse_udp_query(query: Option<&str>) -> Result<UdpQuery, PartError> {
    let mut local_port = None;
    let mut discovery = None;
    let mut announce = None;
    for pair in query.unwrap_or("").split('&').filter(|p| !p.is_empty()) {
        let (key, value) = pair
            .split_once('=')
            .ok_or((UrlPart::Query, format!("`{pair}` is not KEY=VALUE")))?;
        match key {
            "local_port" => {
                if local_port.is_some() {
                    return Err((UrlPart::LocalPort, "given twice".to_owned()));
                }
                let p = parse_port(value).map_err(|r| (UrlPart::LocalPort, r))?;
                local_port = Some(p);
            }
            "discovery" => {
                if discovery.is_some() {
                    return Err((UrlPart::Discovery, "given twice".to_owned()));
                }
                discovery = Some(parse_discovery(value).map_err(|r| (UrlPart::Discovery, r))?);
            }
            "announce" => {
                if announce.is_some() {
                    return Err((UrlPart::Announce, "given twice".to_owned()));
                }
                let a = value
                    .parse::<SocketAddrV4>()
                    .ok()
                    .filter(|a| a.port() != 0 && !a.ip().is_unspecified())
                    .ok_or((
                        UrlPart::Announce,
                        format!("`{value}` is not IPV4:PORT (e.g. 127.0.0.1:7002)"),
                    ))?;
                announce = Some(a);
            }
            other => {
                return Err((
                    UrlPart::Query,
                    format!("unknown parameter `{other}` (known: local_port, discovery, announce)"),
                ));
            }
        }
    }
    Ok(UdpQuery {
        local_port,
        discovery: discovery.unwrap_or(Some(DUNE_DISCOVERY_PORTS)),
        announce,
    })
}

fn parse_discovery(value: &str) -> Result<Option<PortRange>, String> {
    if value == "none" {
        return Ok(None);
    }
    let range = match value.split_once('-') {
        Some((a, b)) => PortRange {
            first: parse_port(a)?,
            last: parse_port(b)?,
        },
        None => PortRange::single(parse_port(value)?),
    };
    if range.first > range.last {
        return Err(format!("range `{value}` is empty (first > last)"));
    }
    if range.last - range.first >= MAX_DISCOVERY_PORTS {
        return Err(format!(
            "range `{value}` spans more than {MAX_DISCOVERY_PORTS} ports"
        ));
    }
    Ok(Some(range))
}

impl serde::Serialize for LinkUrl {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> serde::Deserialize<'de> for LinkUrl {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn part_of(s: &str) -> UrlPart {
        match s.parse::<LinkUrl>() {
            Err(LinkError::InvalidUrl { part, .. }) => part,
            other => panic!("{s}: expected InvalidUrl, got {other:?}"),
        }
    }

    #[test]
    fn tcp_url() {
        let url: LinkUrl = "tcp://127.0.0.1:6006".parse().unwrap();
        assert_eq!(
            url,
            LinkUrl::Tcp {
                host: "127.0.0.1".into(),
                port: 6006
            }
        );
        assert_eq!(url.to_string(), "tcp://127.0.0.1:6006");
        assert_eq!(url.authority(), "127.0.0.1:6006");
    }

    #[test]
    fn udp_defaults() {
        let url: LinkUrl = "udp://localhost:6002".parse().unwrap();
        assert_eq!(
            url,
            LinkUrl::Udp {
                host: "localhost".into(),
                port: 6002,
                local_port: None,
                discovery: Some(DUNE_DISCOVERY_PORTS),
                announce: None,
            }
        );
        assert_eq!(url.to_string(), "udp://localhost:6002");
    }

    #[test]
    fn udp_parameters_in_any_order() {
        let a: LinkUrl = "udp://127.0.0.1:6002?local_port=6001&discovery=30100"
            .parse()
            .unwrap();
        let b: LinkUrl = "udp://127.0.0.1:6002/?discovery=30100&local_port=6001"
            .parse()
            .unwrap();
        assert_eq!(a, b);
        assert_eq!(
            a,
            LinkUrl::Udp {
                host: "127.0.0.1".into(),
                port: 6002,
                local_port: Some(6001),
                discovery: Some(PortRange::single(30100)),
                announce: None,
            }
        );
        let none: LinkUrl = "udp://127.0.0.1:6002?discovery=none".parse().unwrap();
        assert!(matches!(
            none,
            LinkUrl::Udp {
                discovery: None,
                ..
            }
        ));
    }

    #[test]
    fn display_round_trips() {
        for s in [
            "tcp://127.0.0.1:6006",
            "tcp://[::1]:6006",
            "udp://127.0.0.1:6002",
            "udp://127.0.0.1:6002?local_port=6001",
            "udp://127.0.0.1:6002?local_port=6001&discovery=40000-40003",
            "udp://127.0.0.1:6002?discovery=none",
            "udp://127.0.0.1:7002?discovery=30100&announce=127.0.0.1:7002",
            "udp://127.0.0.1:7002?local_port=6001&announce=10.77.1.1:7004",
            "udp://127.0.0.1:7002?discovery=none&announce=127.0.0.1:7002",
            "udp://127.0.0.1:7002?announce=127.0.0.1:7002",
        ] {
            let url: LinkUrl = s.parse().unwrap();
            assert_eq!(url.to_string(), s);
            assert_eq!(url.to_string().parse::<LinkUrl>().unwrap(), url);
        }
    }

    #[test]
    fn ipv6_host() {
        let url: LinkUrl = "tcp://[::1]:6006".parse().unwrap();
        assert_eq!(url.host(), "::1");
        assert_eq!(part_of("tcp://[::1:6006"), UrlPart::Host);
        assert_eq!(part_of("tcp://[zz]:6006"), UrlPart::Host);
        assert_eq!(part_of("tcp://[::1]6006"), UrlPart::Port);
    }

    #[test]
    fn errors_name_the_wrong_part() {
        assert_eq!(part_of("127.0.0.1:6006"), UrlPart::Scheme);
        assert_eq!(part_of("http://127.0.0.1:6006"), UrlPart::Scheme);
        assert_eq!(part_of("tcp://:6006"), UrlPart::Host);
        assert_eq!(part_of("tcp://bad host:6006"), UrlPart::Host);
        assert_eq!(part_of("tcp://127.0.0.1"), UrlPart::Port);
        assert_eq!(part_of("tcp://127.0.0.1:"), UrlPart::Port);
        assert_eq!(part_of("tcp://127.0.0.1:0"), UrlPart::Port);
        assert_eq!(part_of("tcp://127.0.0.1:70000"), UrlPart::Port);
        assert_eq!(part_of("tcp://127.0.0.1:+80"), UrlPart::Port);
        assert_eq!(part_of("tcp://127.0.0.1:6006?local_port=1"), UrlPart::Query);
        assert_eq!(part_of("udp://127.0.0.1:6002?foo=1"), UrlPart::Query);
        assert_eq!(part_of("udp://127.0.0.1:6002?local_port"), UrlPart::Query);
        assert_eq!(
            part_of("udp://127.0.0.1:6002?local_port=x"),
            UrlPart::LocalPort
        );
        assert_eq!(
            part_of("udp://127.0.0.1:6002?local_port=1&local_port=2"),
            UrlPart::LocalPort
        );
        assert_eq!(
            part_of("udp://127.0.0.1:6002?discovery=5-4"),
            UrlPart::Discovery
        );
        assert_eq!(
            part_of("udp://127.0.0.1:6002?discovery=30000-30100"),
            UrlPart::Discovery
        );
        assert_eq!(
            part_of("udp://127.0.0.1:6002?discovery=abc"),
            UrlPart::Discovery
        );
        for bad in [
            "x",
            "127.0.0.1",
            "127.0.0.1:0",
            "0.0.0.0:7002",
            "[::1]:7002",
        ] {
            assert_eq!(
                part_of(&format!("udp://127.0.0.1:6002?announce={bad}")),
                UrlPart::Announce,
                "{bad}"
            );
        }
        assert_eq!(
            part_of("udp://127.0.0.1:6002?announce=127.0.0.1:1&announce=127.0.0.1:2"),
            UrlPart::Announce
        );
    }

    #[test]
    fn error_message_is_readable() {
        let e = "udp://127.0.0.1:6002?local_port=99999"
            .parse::<LinkUrl>()
            .unwrap_err();
        let text = e.to_string();
        assert!(text.contains("local_port"), "{text}");
        assert!(text.contains("99999"), "{text}");
    }

    #[test]
    fn arbitrary_text_never_panics() {
        for s in [
            "",
            "://",
            "tcp://",
            "udp://[",
            "udp://]:1",
            "tcp://a:1?",
            "udp://a:1?&&",
        ] {
            let _ = s.parse::<LinkUrl>();
        }
        // `udp://a:1?` and `?&&` have empty queries: accepted, defaults apply.
        assert!("udp://a:1?&&".parse::<LinkUrl>().is_ok());
    }

    proptest::proptest! {
        #[test]
        fn any_text_parses_or_errs_without_panic(s in "\\PC{0,60}") {
            let _ = s.parse::<LinkUrl>();
        }

        #[test]
        fn url_like_text_round_trips(
            scheme in "(tcp|udp)",
            host in "[a-z0-9.-]{1,20}",
            port in 1u16..,
            query in "(\\?local_port=[0-9]{1,6})?(&discovery=[0-9]{1,6}(-[0-9]{1,6})?)?",
        ) {
            let text = format!("{scheme}://{host}:{port}{query}");
            if let Ok(url) = text.parse::<LinkUrl>() {
                proptest::prop_assert_eq!(url.to_string().parse::<LinkUrl>().unwrap(), url);
            }
        }
    }

    #[test]
    fn serde_as_string() {
        let url: LinkUrl = serde_yaml::from_str("udp://127.0.0.1:6002?local_port=6001").unwrap();
        assert_eq!(url.port(), 6002);
        let back = serde_yaml::to_string(&url).unwrap();
        assert!(back.contains("local_port=6001"));
        assert!(serde_yaml::from_str::<LinkUrl>("tcp://x").is_err());
    }
}
