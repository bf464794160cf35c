//! Command latency: from the server receiving a command frame to the robot backend applying the
//! robot command it caused, as the backend reports it in the state stream.

use crate::Row;
use crate::client::Client;

const SAMPLES: usize = 200;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let rank = (p / 100.0 * (sorted.len() - 1) as f64).round() as usize;
    sorted[rank]
}

/// Measure p50 and p99 over alternating walk commands.
pub async fn measure() -> Result<Vec<Row>, String> {
    let config = pawlink_server::ServerConfig { bind: "127.0.0.1:0".parse().unwrap(), ..Default::default() };
    let server = pawlink::serve(config, &pawlink::BackendConfig::default()).await.map_err(|e| e.to_string())?;
    let mut op = Client::connect(&server.addr.to_string(), "operator", Some(&server.tokens.operator)).await?;
    op.command("STAND").await?;
    op.until(|s| s["mode"] == "standing").await?;
    let mut samples = Vec::with_capacity(SAMPLES);
    let mut previous = None;
    for i in 0..SAMPLES {
        let command = if i % 2 == 0 { "TURN_LEFT" } else { "TURN_RIGHT" };
        let ack = op.command(command).await?;
        if ack["status"] != "accepted" {
            return Err(format!("{command} rejected: {ack}"));
        }
        // The next states carry the backend's figure for this command once it has applied it.
        let state = op.until(|s| s["command_latency_ms"].as_f64().is_some_and(|v| Some(v) != previous)).await?;
        let ms = state["command_latency_ms"].as_f64().ok_or("no latency")?;
        previous = Some(ms);
        samples.push(ms);
        tokio::time::sleep(std::time::Duration::from_millis(40)).await;
    }
    samples.sort_by(f64::total_cmp);
    Ok(vec![Row {
        name: "command latency, server receives → applied to the robot backend".into(),
        figure: format!("p50 {:.2} ms, p99 {:.2} ms", percentile(&samples, 50.0), percentile(&samples, 99.0)),
        notes: format!("{SAMPLES} turn commands over loopback, simulated Go1 (500 Hz loop, 2 ms sleeps)"),
    }])
}
