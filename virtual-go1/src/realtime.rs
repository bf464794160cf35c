//! Real-time scheduling for the virtual robot's control loop. A real Go1 has its own computer
//! for its 500 Hz loop; a virtual one shares the machine with the server, a browser and
//! whatever else runs, and on a loaded machine an ordinary thread can be kept off the processor
//! for longer than the driver's 100 ms link deadline. `SCHED_FIFO` gives the loop the processor
//! whenever it wakes; the loop sleeps most of each 2 ms period, so it takes little from the
//! rest, and the kernel's real-time throttling keeps a share for everyone else regardless.

use std::io;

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
