//! Connection exhaustion (issue 18): slow-header, idle and numerous sockets, plain and TLS,
//! against a real server on loopback. Each must be closed or capped, and the operator must
//! still connect while they are open.

mod common;

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use common::{Client, healthz, server, server_with};
use pawlink_server::ServerConfig;
use pawlink_server::app::LanConfig;
use pawlink_server::connections::{PER_ADDRESS, REQUEST_TIMEOUT, SESSIONS_PER_ADDRESS};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpSocket, TcpStream};

/// A TCP connection to `server` from the loopback address `127.0.0.<from>`.
async fn connect_from(from: u8, server: SocketAddr) -> TcpStream {
    let socket = TcpSocket::new_v4().unwrap();
    socket.bind(SocketAddr::from(([127, 0, 0, from], 0))).unwrap();
    socket.connect(server).await.expect("connects")
}

/// How long after `since` the server closed `stream` (EOF or reset), if it did by `deadline`.
async fn closed_by(mut stream: TcpStream, since: Instant, deadline: Instant) -> Option<Duration> {
    let mut buffer = [0u8; 4096];
    loop {
        match tokio::time::timeout_at(deadline.into(), stream.read(&mut buffer)).await {
            Err(_) => return None,
            Ok(Ok(0) | Err(_)) => return Some(since.elapsed()),
            Ok(Ok(_)) => {}
        }
    }
}

/// Connections that never send a complete request head — trickling one, sending nothing, or
/// idle after a first request — are closed once they have waited [`REQUEST_TIMEOUT`] for one;
/// meanwhile the operator connects.
#[tokio::test]
async fn slow_idle_and_kept_alive_sockets_are_closed_after_the_request_timeout() {
    let server = server().await;
    let start = Instant::now();
    // Spread over addresses, each under its cap.
    let mut slow = Vec::new();
    for i in 0..100 {
        let mut stream = connect_from(2 + i % 2, server.addr).await;
        stream.write_all(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n").await.unwrap();
        slow.push(stream);
    }
    let mut idle = Vec::new();
    for i in 0..100 {
        idle.push(connect_from(4 + i % 2, server.addr).await);
    }
    let mut kept = connect_from(6, server.addr).await;
    let request = format!("GET /healthz HTTP/1.1\r\nHost: {}\r\n\r\n", server.addr);
    kept.write_all(request.as_bytes()).await.unwrap();
    let mut first = [0u8; 12];
    kept.read_exact(&mut first).await.unwrap();
    assert_eq!(&first, b"HTTP/1.1 200");

    // The trickling ones go on sending a header line a second: it never completes.
    let trickle = tokio::spawn(async move {
        let mut closed = Vec::new();
        for second in 0..30 {
            tokio::time::sleep(Duration::from_secs(1)).await;
            let line = format!("X-Slow-{second}: still coming\r\n");
            let mut open = Vec::new();
            for mut stream in slow.drain(..) {
                match stream.write_all(line.as_bytes()).await {
                    Ok(()) => open.push(stream),
                    Err(_) => closed.push(start.elapsed()),
                }
            }
            slow = open;
            if slow.is_empty() {
                break;
            }
        }
        (closed, slow.len())
    });

    let operator = Client::operator(&server).await;
    assert_eq!(healthz(server.addr).await["status"], "ok");
    drop(operator);

    let deadline = start + REQUEST_TIMEOUT + Duration::from_secs(15);
    let idle_closed = futures_util::future::join_all(idle.into_iter().map(|s| closed_by(s, start, deadline))).await;
    let kept_closed = closed_by(kept, start, deadline).await;
    let (slow_closed, slow_open) = trickle.await.unwrap();
    assert!(idle_closed.iter().all(Option::is_some), "every idle socket closed");
    assert!(kept_closed.is_some(), "the kept-alive connection closed");
    assert_eq!(slow_open, 0, "every trickling socket closed");
    let all: Vec<Duration> = idle_closed.into_iter().flatten().chain(kept_closed).chain(slow_closed).collect();
    let earliest = all.iter().min().unwrap();
    let latest = all.iter().max().unwrap();
    println!("201 sockets closed {:.1}–{:.1} s after they opened", earliest.as_secs_f64(), latest.as_secs_f64());
    assert!(*earliest >= REQUEST_TIMEOUT - Duration::from_millis(500), "none closed early: {earliest:?}");
}

/// Past the cap of one address the quietest of its connections are replaced, and past the cap
/// of all the quietest anywhere: the operator, from another address or the same one, gets in.
#[tokio::test]
async fn over_the_caps_the_quietest_are_replaced_and_the_operator_still_connects() {
    let server = server().await;
    // The server raised this process's descriptor limit at start; the crowd below needs about
    // 800 client and 512 server sockets.
    let limit = pawlink_server::connections::raise_descriptor_limit();
    if limit < 2048 {
        eprintln!("skipped: the descriptor limit is {limit}, under the 2048 this test needs");
        return;
    }
    let start = Instant::now();
    let mut crowd = Vec::new();
    for _ in 0..PER_ADDRESS + 24 {
        crowd.push(connect_from(5, server.addr).await);
    }
    let health = healthz(server.addr).await;
    assert!(health["connections"]["open"].as_u64().unwrap() <= PER_ADDRESS as u64 + 1, "{health}");
    let cap = health["connections"]["cap"].as_u64().unwrap() as usize;
    // Many addresses, each under its own cap, together over the total.
    let per = PER_ADDRESS - 1;
    for from in 6..(6 + (cap / per) as u8 + 2) {
        for _ in 0..per {
            crowd.push(connect_from(from, server.addr).await);
        }
    }
    let opened = crowd.len();
    let health = healthz(server.addr).await;
    assert!(health["connections"]["open"].as_u64().unwrap() as usize <= cap, "{health}");

    let operator = Client::operator(&server).await;
    drop(operator);
    let deadline = Instant::now() + Duration::from_secs(3);
    let closed = futures_util::future::join_all(crowd.into_iter().map(|s| closed_by(s, start, deadline))).await;
    let replaced = closed.iter().filter(|c| c.is_some()).count();
    println!("{opened} sockets opened, {replaced} replaced at once (cap {cap})");
    assert!(replaced >= opened - cap, "{replaced} of {opened} replaced, cap {cap}");
}

/// Viewer sessions are capped below the connections, and the operator is never refused for it.
#[tokio::test]
async fn viewers_over_the_session_cap_are_refused_and_the_operator_is_not() {
    let server = server().await;
    let mut viewers = Vec::new();
    for _ in 0..SESSIONS_PER_ADDRESS {
        viewers.push(Client::viewer(&server).await);
    }
    let (_refused, answer) = Client::hello(&server, "viewer", None).await;
    assert_eq!(answer["type"], "error", "{answer}");
    assert_eq!(answer["code"], "too_many_sessions", "{answer}");
    let _operator = Client::operator(&server).await;
    // The operator's session counts too: two viewers leave to make room for one.
    viewers.truncate(SESSIONS_PER_ADDRESS - 2);
    tokio::time::sleep(Duration::from_millis(300)).await;
    let _welcomed = Client::viewer(&server).await;
}

/// A TLS connection that never starts (or finishes) its handshake is closed after the request
/// timeout too.
#[tokio::test]
async fn idle_tls_sockets_are_closed_after_the_request_timeout() {
    let dir = std::env::temp_dir().join(format!("pawlink-connections-tls-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let config = ServerConfig { lan: Some(LanConfig { tls_dir: dir.clone() }), ..ServerConfig::default() };
    let server = server_with(config).await;
    let start = Instant::now();
    let mut idle = Vec::new();
    for _ in 0..50 {
        idle.push(connect_from(20, server.addr).await);
    }
    let deadline = start + REQUEST_TIMEOUT + Duration::from_secs(15);
    let closed = futures_util::future::join_all(idle.into_iter().map(|s| closed_by(s, start, deadline))).await;
    assert!(closed.iter().all(Option::is_some), "every idle TLS socket closed");
    let earliest = closed.iter().flatten().min().unwrap();
    assert!(*earliest >= REQUEST_TIMEOUT - Duration::from_millis(500), "none closed early: {earliest:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
