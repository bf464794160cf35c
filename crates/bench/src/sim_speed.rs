//! Simulation speed: the real-time factor the server's paced simulation keeps, and how fast the
//! simulated Go1 steps when unpaced while a server runs beside it.

use std::time::Instant;

use pawlink_robot::RobotCommand;
use pawlink_sim::{PhysicsParams, SimulatedGo1};

use crate::Row;
use crate::client::Client;

const PACED_SECONDS: f64 = 10.0;
const FREE_STEPS: usize = 100_000;

/// Measure both figures.
pub async fn measure() -> Result<Vec<Row>, String> {
    let config = pawlink_server::ServerConfig { bind: "127.0.0.1:0".parse().unwrap(), ..Default::default() };
    let server = pawlink::serve(config, &pawlink::BackendConfig::default()).await.map_err(|e| e.to_string())?;
    let addr = server.addr.to_string();
    let mut op = Client::connect(&addr, "operator", Some(&server.tokens.operator)).await?;
    op.command("STAND").await?;

    let first = op.next_of("state").await?;
    let wall = Instant::now();
    let t0 = first["t"].as_f64().ok_or("no t")?;
    let last = op.until(|_| wall.elapsed().as_secs_f64() >= PACED_SECONDS).await?;
    let paced = (last["t"].as_f64().ok_or("no t")? - t0) / wall.elapsed().as_secs_f64();

    let free = tokio::task::spawn_blocking(|| {
        let mut robot = SimulatedGo1::new(PhysicsParams::default()).map_err(|e| e.to_string())?;
        robot.apply(RobotCommand::StandUp);
        let start = Instant::now();
        for _ in 0..FREE_STEPS {
            robot.step();
        }
        Ok::<f64, String>(robot.time() / start.elapsed().as_secs_f64())
    })
    .await
    .map_err(|e| e.to_string())??;
    drop(server);
    Ok(vec![
        Row {
            name: "simulation real-time factor, server running (paced)".into(),
            figure: format!("{paced:.3}×"),
            notes: format!("robot time / wall time over {PACED_SECONDS} s, operator connected, standing"),
        },
        Row {
            name: "simulation real-time factor, unpaced, server running beside it".into(),
            figure: format!("{free:.0}×"),
            notes: format!("{FREE_STEPS} steps of 2 ms: physics + controller, stand-up then stand"),
        },
    ])
}
