//! A thread that runs until its handle is dropped: the shape every backend's loop has (the
//! simulation, the Go1 drivers, the virtual Go1).

use std::io;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;

/// The handle of a running loop; dropping it asks the loop to stop and waits for it.
#[derive(Debug)]
pub struct Worker {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Worker {
    /// Run `body` on a thread named `name`; `body` should return soon after its flag is set.
    pub fn spawn(name: &str, body: impl FnOnce(&AtomicBool) + Send + 'static) -> io::Result<Worker> {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::Builder::new().name(name.to_owned()).spawn(move || body(&flag))?;
        Ok(Worker { stop, thread: Some(thread) })
    }

    /// Whether the loop is still running.
    pub fn is_running(&self) -> bool {
        self.thread.as_ref().is_some_and(|thread| !thread.is_finished())
    }

    /// Wait for the loop to end by itself (without asking it to).
    pub fn wait(mut self) {
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU32;

    #[test]
    fn dropping_the_handle_stops_and_joins_the_loop() {
        let turns = Arc::new(AtomicU32::new(0));
        let counted = turns.clone();
        let worker = Worker::spawn("test-loop", move |stop| {
            while !stop.load(Ordering::Relaxed) {
                counted.fetch_add(1, Ordering::Relaxed);
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        })
        .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        drop(worker);
        let after = turns.load(Ordering::Relaxed);
        std::thread::sleep(std::time::Duration::from_millis(10));
        assert!(after > 0);
        assert_eq!(turns.load(Ordering::Relaxed), after, "the loop has ended");
    }
}
