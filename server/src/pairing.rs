//! Pairing for `--lan`: every supervisor's browser must enter the short code shown on the
//! operator's page once; it then holds a pairing token of its own. Codes are six digits, drawn
//! afresh after each use and every few minutes; wrong codes from one address back off
//! exponentially.

use std::collections::{HashMap, HashSet};
use std::net::IpAddr;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::auth::{generate_token, tokens_match};

/// How long a code stays valid.
pub const CODE_LIFETIME: Duration = Duration::from_secs(300);
/// Wrong codes an address may try before it must wait.
pub const FREE_ATTEMPTS: u32 = 3;
/// The longest wait after wrong codes.
pub const MAX_BACKOFF: Duration = Duration::from_secs(300);
/// Wrong codes from all addresses together after which the code is replaced at once: the
/// per-address wait alone lets many addresses (IPv6 gives plenty) try the whole million within a
/// code's life; ten guesses in all give one chance in 100,000.
pub const WRONG_CODES_PER_CODE: u32 = 10;

/// Why a pairing attempt failed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PairError {
    /// Not the current code.
    #[error("wrong or expired pairing code")]
    WrongCode,
    /// Too many wrong codes from this address: try again after the wait.
    #[error("too many wrong codes: wait {} s", .0.as_secs().max(1))]
    BackOff(Duration),
}

struct Code {
    digits: String,
    drawn: Instant,
    /// Wrong codes tried against this one, from every address.
    wrong: u32,
}

impl Code {
    fn draw(now: Instant) -> Code {
        Code { digits: draw_code(), drawn: now, wrong: 0 }
    }
}

struct Failures {
    count: u32,
    last: Instant,
}

/// The pairing state of one server run.
pub struct Pairing {
    code: Mutex<Code>,
    paired: Mutex<HashSet<String>>,
    failures: Mutex<HashMap<IpAddr, Failures>>,
    /// Codes replaced because [`WRONG_CODES_PER_CODE`] wrong ones were tried (someone guessing).
    guessed: std::sync::atomic::AtomicU32,
}

fn draw_code() -> String {
    let mut bytes = [0u8; 4];
    getrandom::fill(&mut bytes).expect("the operating system's random source");
    format!("{:06}", u32::from_le_bytes(bytes) % 1_000_000)
}

impl Default for Pairing {
    fn default() -> Self {
        Pairing {
            code: Mutex::new(Code::draw(Instant::now())),
            paired: Mutex::default(),
            failures: Mutex::default(),
            guessed: Default::default(),
        }
    }
}

/// How long `address` must wait after `count` wrong codes.
pub fn backoff(count: u32) -> Duration {
    if count < FREE_ATTEMPTS {
        return Duration::ZERO;
    }
    Duration::from_secs(1u64 << (count - FREE_ATTEMPTS).min(9)).min(MAX_BACKOFF)
}

impl Pairing {
    /// The code to show the operator, and how long it has left; a new one once it expired.
    pub fn current(&self, now: Instant) -> (String, Duration) {
        let mut code = self.code.lock().unwrap_or_else(|e| e.into_inner());
        if now.duration_since(code.drawn) >= CODE_LIFETIME {
            *code = Code::draw(now);
        }
        (code.digits.clone(), CODE_LIFETIME.saturating_sub(now.duration_since(code.drawn)))
    }

    /// Try `code` from `address`: a new pairing token, or why not. A used code is replaced.
    pub fn pair(&self, address: IpAddr, code: &str, now: Instant) -> Result<String, PairError> {
        let mut failures = self.failures.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(f) = failures.get(&address) {
            let wait = backoff(f.count).saturating_sub(now.duration_since(f.last));
            if !wait.is_zero() {
                return Err(PairError::BackOff(wait));
            }
        }
        let (expected, left) = self.current(now);
        let digits: String = code.chars().filter(|c| !c.is_whitespace()).collect();
        if left.is_zero() || !tokens_match(&digits, &expected) {
            let entry = failures.entry(address).or_insert(Failures { count: 0, last: now });
            entry.count += 1;
            entry.last = now;
            let mut code = self.code.lock().unwrap_or_else(|e| e.into_inner());
            code.wrong += 1;
            if code.wrong >= WRONG_CODES_PER_CODE {
                *code = Code::draw(now);
                self.guessed.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
            return Err(PairError::WrongCode);
        }
        failures.remove(&address);
        *self.code.lock().unwrap_or_else(|e| e.into_inner()) = Code::draw(now);
        let token = generate_token();
        self.paired.lock().unwrap_or_else(|e| e.into_inner()).insert(token.clone());
        Ok(token)
    }

    /// How many codes were replaced because too many wrong ones were tried.
    pub fn guessed(&self) -> u32 {
        self.guessed.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Whether `token` was issued by a pairing (compared in constant time with each).
    pub fn is_paired(&self, token: &str) -> bool {
        let paired = self.paired.lock().unwrap_or_else(|e| e.into_inner());
        paired.iter().fold(false, |found, t| found | tokens_match(token, t))
    }
}

/// A `POST /pair` refused: the refusal's kind and detail for the log, and the answer.
pub struct PairRefusal {
    /// `bad_pairing_request`, `bad_pairing_code` or `pairing_backoff`.
    pub kind: &'static str,
    /// For the log.
    pub detail: String,
    /// What the browser is told.
    pub response: axum::response::Response,
}

/// Judge a `POST /pair` with `{"code": "123456"}` from `peer` (JSON only, from the page's own
/// origin, so that another site's form cannot post it): a new pairing token, or a refusal —
/// 400 for anything else, 403 for a wrong code, 429 with `Retry-After` while backing off. The
/// server's and the hub's `/pair` both answer with it.
pub fn judge(
    pairing: &Pairing,
    peer: std::net::SocketAddr,
    headers: &axum::http::HeaderMap,
    body: &[u8],
) -> Result<String, PairRefusal> {
    use axum::http::{StatusCode, header};
    use axum::response::IntoResponse;
    let json = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"));
    if !json || !crate::limits::origin_allowed(headers) {
        return Err(PairRefusal {
            kind: "bad_pairing_request",
            detail: "not JSON from this server's page".into(),
            response: (StatusCode::BAD_REQUEST, "send {\"code\": \"…\"} as application/json from this server's page")
                .into_response(),
        });
    }
    let code = serde_json::from_slice::<serde_json::Value>(body)
        .ok()
        .and_then(|v| v.get("code").and_then(|c| c.as_str()).map(|c| c.chars().take(32).collect::<String>()))
        .unwrap_or_default();
    pairing.pair(peer.ip(), &code, Instant::now()).map_err(|e| match e {
        PairError::WrongCode => PairRefusal {
            kind: "bad_pairing_code",
            detail: "wrong or expired pairing code".into(),
            response: (StatusCode::FORBIDDEN, "wrong or expired pairing code").into_response(),
        },
        PairError::BackOff(wait) => {
            let seconds = wait.as_secs().max(1).to_string();
            PairRefusal {
                kind: "pairing_backoff",
                detail: format!("{seconds} s to wait"),
                response: (
                    StatusCode::TOO_MANY_REQUESTS,
                    [(header::RETRY_AFTER, seconds.clone())],
                    format!("too many wrong codes: wait {seconds} s"),
                )
                    .into_response(),
            }
        }
    })
}

/// `POST /pair` ([`judge`]): `{"token": …}` for the browser to say hello with; every refusal is
/// logged.
pub async fn pair_route(
    axum::extract::State(app): axum::extract::State<std::sync::Arc<crate::AppState>>,
    axum::extract::ConnectInfo(peer): axum::extract::ConnectInfo<std::net::SocketAddr>,
    headers: axum::http::HeaderMap,
    body: String,
) -> axum::response::Response {
    use axum::http::StatusCode;
    use axum::response::IntoResponse;
    let Some(pairing) = app.pairing.as_ref() else {
        return (StatusCode::NOT_FOUND, "this server needs no pairing (it is not in LAN mode)").into_response();
    };
    match judge(pairing, peer, &headers, body.as_bytes()) {
        Ok(token) => {
            tracing::info!(%peer, "a browser paired");
            app.log(
                crate::event_log::Category::Client,
                crate::event_log::Entry { kind: "paired".into(), peer: Some(peer.to_string()), ..Default::default() },
            );
            axum::Json(serde_json::json!({ "token": token })).into_response()
        }
        Err(refusal) => {
            app.refusal(refusal.kind, None, Some(peer), refusal.detail);
            refusal.response
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HOME: IpAddr = IpAddr::V4(std::net::Ipv4Addr::new(127, 0, 0, 2));

    #[test]
    fn the_shown_code_pairs_once_and_is_then_replaced() {
        let pairing = Pairing::default();
        let now = Instant::now();
        let (code, left) = pairing.current(now);
        assert_eq!(code.len(), 6);
        assert!(left > Duration::from_secs(299));
        let token = pairing.pair(HOME, &format!("{} {}", &code[..3], &code[3..]), now).unwrap();
        assert!(pairing.is_paired(&token));
        assert!(!pairing.is_paired("not-a-token"));
        assert_ne!(pairing.current(now).0, code, "a used code is replaced");
        assert_eq!(pairing.pair(HOME, &code, now), Err(PairError::WrongCode));
    }

    #[test]
    fn codes_expire() {
        let pairing = Pairing::default();
        let start = Instant::now();
        let (code, _) = pairing.current(start);
        let later = start + CODE_LIFETIME + Duration::from_secs(1);
        // (A new code may, by a one-in-a-million chance, be the old one again.)
        let (fresh, _) = pairing.current(later);
        assert!(fresh != code || pairing.pair(HOME, &code, later).is_ok());
    }

    #[test]
    fn ten_wrong_codes_in_all_replace_the_code() {
        let pairing = Pairing::default();
        let now = Instant::now();
        let (code, _) = pairing.current(now);
        let wrong = if code == "000000" { "000001" } else { "000000" };
        // Nine addresses, one guess each (none waits): the code stands.
        for i in 0..9u8 {
            assert_eq!(pairing.pair(IpAddr::from([10, 0, 0, i]), wrong, now), Err(PairError::WrongCode));
        }
        assert_eq!(pairing.current(now).0, code);
        assert_eq!(pairing.guessed(), 0);
        assert_eq!(pairing.pair(IpAddr::from([10, 0, 0, 9]), wrong, now), Err(PairError::WrongCode));
        assert_eq!(pairing.guessed(), 1, "the tenth wrong code in all replaces it");
        assert!(pairing.pair(IpAddr::from([10, 0, 1, 1]), &code, now).is_err(), "the old code pairs nobody");
        let (new, _) = pairing.current(now);
        assert!(pairing.pair(IpAddr::from([10, 0, 1, 1]), &new, now).is_ok(), "the new one does");
    }

    #[test]
    fn wrong_codes_back_off_exponentially_per_address() {
        let pairing = Pairing::default();
        let now = Instant::now();
        for _ in 0..FREE_ATTEMPTS {
            assert_eq!(pairing.pair(HOME, "xxxxxx", now), Err(PairError::WrongCode));
        }
        assert_eq!(pairing.pair(HOME, "xxxxxx", now), Err(PairError::BackOff(Duration::from_secs(1))));
        let (code, _) = pairing.current(now);
        // Even the right code waits out the back-off.
        assert!(matches!(pairing.pair(HOME, &code, now), Err(PairError::BackOff(_))));
        let other: IpAddr = "127.0.0.3".parse().unwrap();
        assert!(pairing.pair(other, &code, now).is_ok(), "another address is not held back");
        assert_eq!(backoff(FREE_ATTEMPTS + 1), Duration::from_secs(2));
        assert_eq!(backoff(40), MAX_BACKOFF);
        let after = now + Duration::from_secs(2);
        let (code, _) = pairing.current(after);
        assert!(pairing.pair(HOME, &code, after).is_ok(), "after the wait, the right code pairs");
    }
}
