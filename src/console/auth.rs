//! Who may command through the console. On loopback (the default) anyone on the
//! machine may, as with every other ROS tool on it; on any other address an
//! access token is required - given, or generated and printed at start-up -
//! and checked on every API request and on the WebSocket.

use std::net::SocketAddr;

use rand::RngCore;

/// The access rule of a running console.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Access {
    /// Loopback without a token: no check.
    Open,
    /// Every request must present this token.
    Token(String),
}

/// Errors of the access set-up.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AccessError {
    /// A token too short to be secret.
    #[error("the access token must have at least {MIN_TOKEN_LEN} characters")]
    TooShort,
    /// A token with characters that do not fit a URL or a header.
    #[error("the access token may only hold letters, digits, '-' and '_'")]
    BadChars,
}

/// Shortest token accepted.
pub const MIN_TOKEN_LEN: usize = 16;

/// A new random token: 32 hex digits (128 bits from the OS generator).
pub fn generate_token() -> String {
    let mut b = [0u8; 16];
    rand::rngs::OsRng.fill_bytes(&mut b);
    b.iter().map(|x| format!("{x:02x}")).collect()
}

impl Access {
    /// The rule for a server bound to `addr` with an optional `token`: a given
    /// token is always enforced; without one, loopback is open and any other
    /// address gets a generated token (returned so it can be printed).
    pub fn for_bind(addr: SocketAddr, token: Option<String>) -> Result<Access, AccessError> {
        match token {
            Some(t) => {
                if t.len() < MIN_TOKEN_LEN {
                    return Err(AccessError::TooShort);
                }
                if !t
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
                {
                    return Err(AccessError::BadChars);
                }
                Ok(Access::Token(t))
            }
            None if addr.ip().is_loopback() => Ok(Access::Open),
            None => Ok(Access::Token(generate_token())),
        }
    }

    /// Whether a request presenting `presented` (from the `Authorization:
    /// Bearer` header or the `token` query parameter) may go on.
    pub fn allows(&self, presented: Option<&str>) -> bool {
        match self {
            Access::Open => true,
            Access::Token(t) => {
                presented.is_some_and(|p| constant_time_eq(p.as_bytes(), t.as_bytes()))
            }
        }
    }

    /// The token, if one is required.
    pub fn token(&self) -> Option<&str> {
        match self {
            Access::Open => None,
            Access::Token(t) => Some(t),
        }
    }
}

/// Compares without an early exit, so the time taken tells nothing about how
/// much of a guessed token was right.
fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// The token of a request: `Authorization: Bearer T`, else `?token=T`.
pub fn presented_token<'a>(
    authorization: Option<&'a str>,
    query: Option<&'a str>,
) -> Option<&'a str> {
    if let Some(t) = authorization.and_then(|h| h.strip_prefix("Bearer ")) {
        return Some(t.trim());
    }
    query?.split('&').find_map(|kv| kv.strip_prefix("token="))
}

/// Whether a request may come from a page other than the console's own.
///
/// Without a token ([`Access::Open`], loopback) anything that can make the
/// operator's browser send a request could command the team: a page of any other
/// site (cross-site `fetch`/form posts, WebSocket) or a DNS-rebound name. So a
/// request is taken only when its `Host` is a loopback name or address (`127.x`,
/// `localhost`, `[::1]`, with any port) and, when the browser says where the page
/// came from (`Origin`), that origin is `http://<the same Host>`. With a token the
/// token proves the client, and only the `Origin` rule applies.
pub fn same_origin(access: &Access, host: Option<&str>, origin: Option<&str>) -> bool {
    if let Some(origin) = origin {
        let Some(host) = host else {
            return false;
        };
        if !origin.eq_ignore_ascii_case(&format!("http://{host}")) {
            return false;
        }
    }
    match access {
        Access::Token(_) => true,
        Access::Open => host.is_some_and(is_loopback_host),
    }
}

/// `127.x.y.z[:port]`, `localhost[:port]` or `[::1][:port]`.
fn is_loopback_host(host: &str) -> bool {
    let name = if let Some(rest) = host.strip_prefix('[') {
        match rest.split_once(']') {
            Some((inside, port)) if port.is_empty() || port.starts_with(':') => inside,
            _ => return false,
        }
    } else {
        host.split(':').next().unwrap_or("")
    };
    if name.eq_ignore_ascii_case("localhost") {
        return true;
    }
    name.parse::<std::net::IpAddr>()
        .is_ok_and(|ip| ip.is_loopback())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn loopback_is_open_anything_else_needs_a_token() {
        let lo: SocketAddr = "127.0.0.1:8080".parse().unwrap();
        let any: SocketAddr = "0.0.0.0:8080".parse().unwrap();
        assert_eq!(Access::for_bind(lo, None).unwrap(), Access::Open);
        let a = Access::for_bind(any, None).unwrap();
        let t = a.token().unwrap().to_owned();
        assert_eq!(t.len(), 32);
        assert!(a.allows(Some(&t)));
        assert!(!a.allows(None));
        assert!(!a.allows(Some("wrong")));
        assert!(!a.allows(Some(&t[..31])));
        // Two generated tokens differ.
        assert_ne!(generate_token(), generate_token());
        // A given token is enforced on loopback as well.
        let g = Access::for_bind(lo, Some("0123456789abcdef".into())).unwrap();
        assert!(!g.allows(None) && g.allows(Some("0123456789abcdef")));
        assert_eq!(
            Access::for_bind(lo, Some("short".into())),
            Err(AccessError::TooShort)
        );
        assert_eq!(
            Access::for_bind(lo, Some("0123456789abcdef&x=1".into())),
            Err(AccessError::BadChars)
        );
    }

    #[test]
    fn token_from_header_or_query() {
        assert_eq!(presented_token(Some("Bearer abc"), None), Some("abc"));
        assert_eq!(presented_token(None, Some("a=1&token=xyz")), Some("xyz"));
        assert_eq!(presented_token(Some("Basic abc"), Some("b=2")), None);
    }

    #[test]
    fn only_the_consoles_own_page_on_a_loopback_host_is_taken_without_a_token() {
        let open = Access::Open;
        assert!(same_origin(&open, Some("127.0.0.1:8080"), None));
        assert!(same_origin(
            &open,
            Some("localhost:8080"),
            Some("http://localhost:8080")
        ));
        assert!(same_origin(
            &open,
            Some("[::1]:8080"),
            Some("http://[::1]:8080")
        ));
        // Another site's page, a rebound name, a missing Host.
        assert!(!same_origin(
            &open,
            Some("127.0.0.1:8080"),
            Some("http://evil.example")
        ));
        assert!(!same_origin(&open, Some("evil.example:8080"), None));
        assert!(!same_origin(&open, Some("127.0.0.1.evil.example"), None));
        assert!(!same_origin(&open, None, None));
        assert!(!same_origin(&open, None, Some("http://127.0.0.1:8080")));
        // With a token any Host, but still no foreign page.
        let token = Access::Token("0123456789abcdef".into());
        assert!(same_origin(&token, Some("10.0.0.5:8080"), None));
        assert!(!same_origin(
            &token,
            Some("10.0.0.5:8080"),
            Some("http://evil.example")
        ));
    }
}
