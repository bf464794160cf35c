//! Guards at the edge of a session: the Origin check of the websocket upgrade and the
//! per-connection message rate limit.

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
    fn the_bucket_allows_a_burst_then_the_rate() {
        let start = Instant::now();
        let mut limit = RateLimit::new(10.0, 5.0);
        let allowed = (0..20).filter(|_| limit.allow(start)).count();
        assert_eq!(allowed, 5);
        assert!(limit.allow(start + Duration::from_millis(100)), "one token back after 0.1 s");
        assert!(!limit.allow(start + Duration::from_millis(100)));
    }
}
