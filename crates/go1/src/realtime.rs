//! Real-time scheduling for the 500 Hz loops: the drivers' (on the laptop) and the virtual
//! Go1's. A real Go1 has its own computer for its loop; a virtual one shares the machine with the
//! server and a browser, and the drivers share the caregiver's laptop with the page. On a loaded
//! machine an ordinary thread can be kept off the processor for longer than the 100 ms link
//! deadline: a Chromium that runs as root raises its GPU process to nice -8, and its software
//! rendering kept a nice-0 loop waiting 230 ms on the run queue. `SCHED_FIFO` gives a loop the
//! processor whenever it wakes; each loop sleeps most of its 2 ms period, so it takes little from
//! the rest, and the kernel's real-time throttling keeps a share for everyone else regardless.
//! Without the right to it (no root, no `CAP_SYS_NICE`, an `RLIMIT_RTPRIO` of 0) the loop runs
//! at normal priority, and says so.

use std::io;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc;

use pawlink_robot::Worker;

/// Priority of the loop among real-time threads (1–99; moderate, below the kernel's own).
pub const PRIORITY: i32 = 40;

/// How the loop thread is scheduled, for people.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Scheduling {
    /// `SCHED_FIFO` at [`PRIORITY`].
    RealTime,
    /// Ordinary time sharing: not asked for.
    Normal,
    /// Ordinary time sharing: asked for and refused (no `CAP_SYS_NICE`, an `RLIMIT_RTPRIO` of
    /// 0, or a container without real-time time).
    Refused(String),
}

impl std::fmt::Display for Scheduling {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Scheduling::RealTime => write!(f, "real-time (SCHED_FIFO, priority {PRIORITY})"),
            Scheduling::Normal => f.write_str("normal priority"),
            Scheduling::Refused(why) => write!(
                f,
                "normal priority (real-time scheduling refused: {why}); states may be late on a loaded machine"
            ),
        }
    }
}

/// Move the calling thread to `SCHED_FIFO` at [`PRIORITY`].
pub fn promote_current_thread() -> Scheduling {
    let param = libc::sched_param { sched_priority: PRIORITY };
    // SAFETY: `pthread_self` is always valid for the calling thread, and `param` is a valid
    // `sched_param` that lives across the call.
    let code = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    if code == 0 { Scheduling::RealTime } else { Scheduling::Refused(io::Error::from_raw_os_error(code).to_string()) }
}

/// Start a loop on its own thread, as [`Worker::spawn`] does, under real-time scheduling when
/// `realtime` asks for it; returns the worker and how its thread is scheduled.
pub fn spawn_loop(
    name: &str,
    realtime: bool,
    body: impl FnOnce(&AtomicBool) + Send + 'static,
) -> io::Result<(Worker, Scheduling)> {
    let (scheduled, scheduling) = mpsc::channel();
    let worker = Worker::spawn(name, move |stop| {
        let how = if realtime { promote_current_thread() } else { Scheduling::Normal };
        let _ = scheduled.send(how);
        body(stop);
    })?;
    let how = scheduling.recv().map_err(|_| io::Error::other(format!("the {name} loop did not start")))?;
    Ok((worker, how))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::Ordering;

    /// The policy of the calling thread (`SCHED_OTHER`, `SCHED_FIFO`, …).
    fn policy() -> i32 {
        // SAFETY: `sched_getscheduler(0)` only reads the calling thread's policy.
        unsafe { libc::sched_getscheduler(0) }
    }

    #[test]
    fn a_loop_runs_real_time_when_asked_and_allowed_and_says_so_otherwise() {
        let (seen, policies) = mpsc::channel();
        let (worker, how) = spawn_loop("rt-test", true, move |stop| {
            let _ = seen.send(policy());
            while !stop.load(Ordering::Relaxed) {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        })
        .unwrap();
        let inside = policies.recv().unwrap();
        drop(worker);
        match how {
            Scheduling::RealTime => assert_eq!(inside, libc::SCHED_FIFO, "the loop's thread is SCHED_FIFO"),
            Scheduling::Refused(why) => {
                assert_eq!(inside, libc::SCHED_OTHER, "refused: it runs as before ({why})");
                assert!(!why.is_empty());
            }
            Scheduling::Normal => panic!("asked for real time, it must say whether it got it"),
        }
        let (worker, how) = spawn_loop("rt-test", false, |_| {}).unwrap();
        drop(worker);
        assert_eq!(how, Scheduling::Normal);
        assert_eq!(policy(), libc::SCHED_OTHER, "the caller's own thread is untouched");
    }
}
