//! Everything the viewer reads from outside — state logs, URDF documents, mesh files — under
//! random and mutated input (proptest, a bounded run in CI): errors, never panics.

use pawlink_viz::mesh_files::load;
use pawlink_viz::model::RobotModel;
use pawlink_viz::timeline::parse_state_log;
use proptest::prelude::*;

const STATE: &str = r#"{"type":"state","t":1.0,"mode":"standing","motion":null,"speed":0.2,"base":{"pos":[0,0,0.3],"quat":[1,0,0,0],"rpy":[0,0,0],"vel":[0,0,0],"gyro":[0,0,0]},"joints":{"q":[0,0,0,0,0,0,0,0,0,0,0,0],"dq":[0,0,0,0,0,0,0,0,0,0,0,0],"tau":[0,0,0,0,0,0,0,0,0,0,0,0]},"foot_force":[1,2,3,4],"feet":[{"pos_body":[0,0,0],"height":0},{"pos_body":[0,0,0],"height":0},{"pos_body":[0,0,0],"height":0},{"pos_body":[0,0,0],"height":0}],"gesture":null,"operator_connected":true,"robot":"sim","command_latency_ms":null,"health":{}}"#;

fn mutate(base: &[u8], at: usize, byte: u8, cut: bool) -> Vec<u8> {
    let mut bytes = base.to_vec();
    let at = at % bytes.len().max(1);
    if cut {
        bytes.truncate(at);
    } else if let Some(b) = bytes.get_mut(at) {
        *b = byte;
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

    #[test]
    fn state_logs_never_panic(at in any::<usize>(), byte in any::<u8>(), cut in any::<bool>(), lines in 1usize..4) {
        let log = vec![STATE; lines].join("\n");
        if let Ok(text) = String::from_utf8(mutate(log.as_bytes(), at, byte, cut)) {
            let _ = parse_state_log(&text);
        }
    }

    #[test]
    fn urdf_documents_never_panic(at in any::<usize>(), byte in any::<u8>(), cut in any::<bool>()) {
        if let Ok(text) = String::from_utf8(mutate(pawlink_viz::BUILT_IN_URDF.as_bytes(), at, byte, cut)) {
            let _ = RobotModel::from_urdf(&text);
        }
    }

    #[test]
    fn mesh_files_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600), kind in 0usize..3) {
        let name = ["part.stl", "part.obj", "part.dae"][kind];
        let _ = load(name, &bytes);
    }

    #[test]
    fn text_meshes_never_panic(text in "(v|f|vertex|solid|facet|<p>|<float_array>|<triangles|[0-9 ./-]){0,60}") {
        for name in ["part.stl", "part.obj", "part.dae"] {
            let _ = load(name, text.as_bytes());
        }
    }
}
