//! `/robot/description.urdf` and `/robot/files/…`: the built-in model by default; a description
//! folder's URDF and meshes when one is given, and nothing outside that folder.

mod common;

use std::io::{Read, Write};

use pawlink_server::ServerConfig;

/// `GET path` over HTTP/1.0: (status line, headers and body).
fn get(addr: std::net::SocketAddr, path: &str) -> (String, String) {
    let mut http = std::net::TcpStream::connect(addr).unwrap();
    write!(http, "GET {path} HTTP/1.0\r\nHost: {addr}\r\n\r\n").unwrap();
    let mut answer = String::new();
    http.read_to_string(&mut answer).unwrap();
    let status = answer.lines().next().unwrap_or_default().to_owned();
    (status, answer)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_built_in_model_is_served_without_a_description_folder() {
    let server = common::server().await;
    let addr = server.addr;
    let (urdf, files) =
        tokio::task::spawn_blocking(move || (get(addr, "/robot/description.urdf"), get(addr, "/robot/files/go1.urdf")))
            .await
            .unwrap();
    assert!(urdf.0.contains(" 200 "), "{}", urdf.0);
    assert!(urdf.1.contains(r#"<robot name="go1">"#));
    assert!(files.0.contains(" 404 "), "no folder, no files: {}", files.0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_description_folder_serves_its_urdf_and_meshes_and_nothing_else() {
    let dir = std::env::temp_dir().join(format!("pawlink-description-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("urdf")).unwrap();
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(dir.join("urdf/dog.urdf"), r#"<robot name="dog"><link name="a"/></robot>"#).unwrap();
    std::fs::write(dir.join("meshes/leg.stl"), b"solid leg\nendsolid leg\n").unwrap();
    std::fs::write(dir.join("../pawlink-secret.txt"), b"secret").unwrap();
    let config = ServerConfig { robot_description: Some(dir.clone()), ..ServerConfig::default() };
    let server = common::server_with(config).await;
    let addr = server.addr;
    let answers = tokio::task::spawn_blocking(move || {
        [
            "/robot/description.urdf",
            "/robot/files/meshes/leg.stl",
            "/robot/files/../pawlink-secret.txt",
            "/robot/files/%2e%2e/pawlink-secret.txt",
            "/robot/files/meshes/absent.stl",
            "/robot/files//etc/passwd",
        ]
        .map(|p| get(addr, p))
    })
    .await
    .unwrap();
    assert!(answers[0].0.contains(" 200 ") && answers[0].1.contains(r#"<robot name="dog">"#), "{}", answers[0].1);
    assert!(answers[0].1.to_ascii_lowercase().contains("x-robot-files-base: urdf/"), "{}", answers[0].1);
    assert!(answers[1].0.contains(" 200 ") && answers[1].1.contains("model/stl"), "{}", answers[1].1);
    for (status, body) in &answers[2..] {
        assert!(status.contains(" 404 "), "{status}");
        assert!(!body.contains("secret"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
    let _ = std::fs::remove_file(std::env::temp_dir().join("pawlink-secret.txt"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_folder_without_a_urdf_stops_the_server_from_starting() {
    let dir = std::env::temp_dir().join(format!("pawlink-empty-description-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let config = ServerConfig { robot_description: Some(dir.clone()), ..ServerConfig::default() };
    let error = pawlink::serve(config, &pawlink::BackendConfig::default()).await.err().expect("refused").to_string();
    assert!(error.contains("no .urdf file"), "{error}");
    std::fs::remove_dir_all(&dir).unwrap();
}
