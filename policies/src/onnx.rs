//! ONNX inference through ONNX Runtime (`ort`, loaded at run time from the shared library that
//! `cargo xtask setup` takes from the `onnxruntime` PyPI wheel: nothing is downloaded at build
//! time and telemetry is off).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use ort::environment::Environment;
use ort::session::Session;
use ort::session::builder::GraphOptimizationLevel;
use ort::value::TensorRef;

/// File name of the ONNX Runtime library as the wheel ships it.
pub const ORT_LIBRARY: &str = "libonnxruntime.so.1.32.0";

/// Inference failed or could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum OnnxError {
    /// The ONNX Runtime library is missing or would not load.
    #[error("ONNX Runtime is not available ({0}); run `cargo xtask setup` or set ORT_DYLIB_PATH")]
    Runtime(String),
    /// The model would not load.
    #[error("cannot load the policy {path}: {why}")]
    Model {
        /// Model path.
        path: PathBuf,
        /// Cause.
        why: String,
    },
    /// A run failed.
    #[error("policy inference failed: {0}")]
    Run(String),
}

/// Where to look for the library: `ORT_DYLIB_PATH`, beside the executable, then the checkout's
/// `.cache/native` (where set-up puts it).
pub fn library_candidates() -> Vec<PathBuf> {
    let mut candidates = Vec::new();
    if let Some(path) = std::env::var_os("ORT_DYLIB_PATH") {
        candidates.push(PathBuf::from(path));
    }
    if let Ok(exe) = std::env::current_exe()
        && let Some(dir) = exe.parent()
    {
        candidates.push(dir.join(ORT_LIBRARY));
    }
    candidates.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../.cache/native").join(ORT_LIBRARY));
    candidates
}

fn environment() -> Result<&'static Environment, OnnxError> {
    static ENV: OnceLock<Result<Environment, String>> = OnceLock::new();
    ENV.get_or_init(|| {
        let path =
            library_candidates().into_iter().find(|p| p.exists()).ok_or_else(|| format!("{ORT_LIBRARY} not found"))?;
        ort::init_from(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?
            .with_name("pawlink")
            .with_telemetry(false)
            .build()
            .map_err(|e| e.to_string())
    })
    .as_ref()
    .map_err(|e| OnnxError::Runtime(e.clone()))
}

/// One loaded network: a single input vector in, a single output vector out.
pub struct OnnxModel {
    session: Session,
    input: String,
    output: String,
    input_size: usize,
}

impl OnnxModel {
    /// Load `path`, whose input `input` takes `input_size` floats and whose output is `output`.
    pub fn load(path: &Path, input: &str, output: &str, input_size: usize) -> Result<Self, OnnxError> {
        let env = environment()?;
        let model_error = |e: ort::Error| OnnxError::Model { path: path.into(), why: e.to_string() };
        let session = Session::builder(env)
            .map_err(model_error)?
            .with_optimization_level(GraphOptimizationLevel::Level3)
            .map_err(|e| model_error(e.into()))?
            .with_intra_threads(1)
            .map_err(|e| model_error(e.into()))?
            .commit_from_file(path)
            .map_err(model_error)?;
        let has = |names: Vec<&str>, name: &str| names.contains(&name);
        if !has(session.inputs().iter().map(|i| i.name()).collect(), input) {
            return Err(OnnxError::Model { path: path.into(), why: format!("it has no input named {input}") });
        }
        if !has(session.outputs().iter().map(|o| o.name()).collect(), output) {
            return Err(OnnxError::Model { path: path.into(), why: format!("it has no output named {output}") });
        }
        Ok(OnnxModel { session, input: input.into(), output: output.into(), input_size })
    }

    /// Run the network on one observation.
    pub fn run(&mut self, obs: &[f32]) -> Result<Vec<f32>, OnnxError> {
        if obs.len() != self.input_size {
            return Err(OnnxError::Run(format!(
                "{} observation values for an input of {}",
                obs.len(),
                self.input_size
            )));
        }
        let input =
            TensorRef::from_array_view(([1usize, obs.len()], obs)).map_err(|e| OnnxError::Run(e.to_string()))?;
        let outputs =
            self.session.run(ort::inputs![self.input.as_str() => input]).map_err(|e| OnnxError::Run(e.to_string()))?;
        let (_, values) =
            outputs[self.output.as_str()].try_extract_tensor::<f32>().map_err(|e| OnnxError::Run(e.to_string()))?;
        Ok(values.to_vec())
    }
}
