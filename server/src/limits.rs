//! Guards at the edge of a session: the Origin check of the websocket upgrade, the
//! per-connection message rate limit, and the bounds on what a refused request may write.

use std::borrow::Cow;
use std::collections::HashMap;
use std::net::IpAddr;
use std::time::Instant;

use axum::http::{HeaderMap, header};

/// Whether a websocket upgrade may proceed: a browser's `Origin` must name the same host and
/// port the request was sent to (another page must not drive the robot through the user's
/// browser); a request without `Origin` (a non-browser client) passes and still needs its token.
pub fn origin_allowed(headers: &HeaderMap) -> bool {
    let Some(origin) = headers.get(header::ORIGIN) else { return true };
    let (Ok(origin), Some(Ok(host))) = (origin.to_str(), headers.get(header::HOST).map(|h| h.to_str())) else {
        return false;
    };
    let authority = origin.strip_prefix("http://").or_else(|| origin.strip_prefix("https://"));
    authority.is_some_and(|a| a.eq_ignore_ascii_case(host))
}

/// Whether a request's `Host` names this server as it is reached: `localhost` or an IP address,
/// with the server's `port` (a browser leaves out 80 and 443). Any other name is refused: a web
/// page whose own name is later made to resolve to this machine (DNS rebinding) sends its own
/// name, and must not get the robot's page, stream or history. These are also the names the
/// LAN mode's certificate holds.
pub fn host_allowed(host: Option<&str>, port: u16) -> bool {
    let Some(host) = host else { return false };
    let (name, given_port) = match host.rsplit_once(':') {
        // An IPv6 address without a port ("[::1]") has colons too: only a bracketed one can carry one.
        Some((name, p)) if !name.contains(':') || name.ends_with(']') => (name, p.parse::<u16>().ok()),
        _ => (host, None),
    };
    let port_ok = match given_port {
        Some(p) => p == port,
        None if host.ends_with(']') || !host.contains(':') => port == 80 || port == 443,
        None => false,
    };
    let bare = name.strip_prefix('[').and_then(|n| n.strip_suffix(']')).unwrap_or(name);
    port_ok && (name.eq_ignore_ascii_case("localhost") || bare.parse::<IpAddr>().is_ok())
}

/// A token bucket: `rate` messages a second on average, bursts up to `burst`.
#[derive(Debug, Clone)]
pub struct RateLimit {
    rate: f64,
    burst: f64,
    tokens: f64,
    last: Instant,
}

/// Messages a second a client may send on average.
pub const MESSAGES_PER_SECOND: f64 = 20.0;
/// Messages a client may send at once.
pub const MESSAGE_BURST: f64 = 40.0;

impl Default for RateLimit {
    fn default() -> Self {
        RateLimit::new(MESSAGES_PER_SECOND, MESSAGE_BURST)
    }
}

impl RateLimit {
    /// A full bucket.
    pub fn new(rate: f64, burst: f64) -> Self {
        RateLimit { rate, burst, tokens: burst, last: Instant::now() }
    }

    /// Take one message's token at `now`; `false` when the client is over its rate.
    pub fn allow(&mut self, now: Instant) -> bool {
        let elapsed = now.saturating_duration_since(self.last).as_secs_f64();
        self.last = now;
        self.tokens = (self.tokens + elapsed * self.rate).min(self.burst);
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            false
        }
    }
}

/// Bytes of a refusal's detail kept in the event log and on standard error.
pub const DETAIL_BYTES: usize = 200;
/// Bytes of a close frame's reason (the websocket protocol allows 123).
pub const CLOSE_REASON_BYTES: usize = 123;

/// `text` cut to at most `max_bytes` bytes on a character boundary, ending in "…" when cut.
pub fn clip(text: &str, max_bytes: usize) -> Cow<'_, str> {
    if text.len() <= max_bytes {
        return Cow::Borrowed(text);
    }
    let ellipsis = "…";
    let mut end = max_bytes.saturating_sub(ellipsis.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    Cow::Owned(format!("{}{ellipsis}", &text[..end]))
}

/// Refusal rows one address may write: a second's worth on average, and at once.
const ROWS_PER_ADDRESS: (f64, f64) = (2.0, 20.0);
/// Refusal rows all addresses together may write.
const ROWS_OVERALL: (f64, f64) = (20.0, 200.0);
/// Addresses remembered; beyond this the table starts afresh (the overall bucket still holds).
const ADDRESSES: usize = 4096;

/// Which refused requests get a row of their own in the event log, so that a flood of them
/// cannot fill the disk: a bucket per address and one for all; the others are only counted.
#[derive(Debug)]
pub struct RefusalRows {
    per_address: HashMap<IpAddr, RateLimit>,
    overall: RateLimit,
}

impl Default for RefusalRows {
    fn default() -> Self {
        RefusalRows { per_address: HashMap::new(), overall: RateLimit::new(ROWS_OVERALL.0, ROWS_OVERALL.1) }
    }
}

impl RefusalRows {
    /// Whether a refusal from `peer` at `now` is written (`false`: count it only).
    pub fn allow(&mut self, peer: Option<IpAddr>, now: Instant) -> bool {
        if let Some(ip) = peer {
            if self.per_address.len() >= ADDRESSES && !self.per_address.contains_key(&ip) {
                self.per_address.clear();
            }
            let bucket =
                self.per_address.entry(ip).or_insert_with(|| RateLimit::new(ROWS_PER_ADDRESS.0, ROWS_PER_ADDRESS.1));
            if !bucket.allow(now) {
                return false;
            }
        }
        self.overall.allow(now)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn headers(origin: Option<&str>, host: &str) -> HeaderMap {
        let mut h = HeaderMap::new();
        h.insert(header::HOST, host.parse().unwrap());
        if let Some(o) = origin {
            h.insert(header::ORIGIN, o.parse().unwrap());
        }
        h
    }

    #[test]
    fn only_the_pages_own_origin_may_upgrade() {
        assert!(origin_allowed(&headers(Some("http://127.0.0.1:8080"), "127.0.0.1:8080")));
        assert!(origin_allowed(&headers(Some("https://127.0.0.2:8443"), "127.0.0.2:8443")));
        assert!(origin_allowed(&headers(None, "127.0.0.1:8080")), "non-browser clients send no Origin");
        assert!(!origin_allowed(&headers(Some("http://evil.example"), "127.0.0.1:8080")));
        assert!(!origin_allowed(&headers(Some("http://127.0.0.1:9999"), "127.0.0.1:8080")));
        assert!(!origin_allowed(&headers(Some("null"), "127.0.0.1:8080")));
    }

    #[test]
    fn only_localhost_and_ip_addresses_with_the_port_are_served() {
        for host in ["127.0.0.1:8080", "localhost:8080", "LOCALHOST:8080", "[::1]:8080", "192.168.1.20:8080"] {
            assert!(host_allowed(Some(host), 8080), "{host}");
        }
        for host in [
            "evil.example:8080",
            "127.0.0.1:9999",
            "127.0.0.1",
            "localhost",
            "localhost.evil.example:8080",
            "",
            "[::1]",
            "::1",
        ] {
            assert!(!host_allowed(Some(host), 8080), "{host}");
        }
        assert!(!host_allowed(None, 8080), "no Host at all");
        assert!(host_allowed(Some("127.0.0.1"), 80) && host_allowed(Some("[::1]"), 443), "default ports left out");
    }

    #[test]
    fn clipping_keeps_short_text_and_cuts_on_a_character_boundary() {
        assert_eq!(clip("short", 10), "short");
        let accents = "é".repeat(100);
        let cut = clip(&accents, 11);
        assert!(cut.len() <= 11 && cut.ends_with('…'), "{cut}");
        assert_eq!(clip(&"x".repeat(65_000), DETAIL_BYTES).len(), DETAIL_BYTES);
    }

    #[test]
    fn refusal_rows_are_bounded_per_address_and_overall() {
        let mut rows = RefusalRows::default();
        let now = Instant::now();
        let one: IpAddr = "127.0.0.1".parse().unwrap();
        let written = (0..200).filter(|_| rows.allow(Some(one), now)).count();
        assert_eq!(written, 20, "one address: its burst, then nothing at the same instant");
        let others = (0..1000u32).filter(|i| rows.allow(Some(IpAddr::from(i.to_be_bytes())), now)).count();
        assert_eq!(others, 180, "all addresses together: the overall burst");
        let later = now + std::time::Duration::from_secs(1);
        assert!(rows.allow(Some(one), later), "the address's bucket refills");
    }

    #[test]
    fn the_bucket_allows_a_burst_then_the_rate() {
        let start = Instant::now();
        let mut limit = RateLimit::new(10.0, 5.0);
        let allowed = (0..20).filter(|_| limit.allow(start)).count();
        assert_eq!(allowed, 5);
        assert!(limit.allow(start + Duration::from_millis(100)), "one token back after 0.1 s");
        assert!(!limit.allow(start + Duration::from_millis(100)));
    }
}
