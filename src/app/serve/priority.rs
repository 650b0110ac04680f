//! The served sessions' computations run at a lower CPU priority than their input handling and
//! drawing: the explorers' worker threads (`WorkerOptions::thread_start`, set in
//! [`super::SESSION_WORKERS`]) and the shared rayon pool of the chart sweeps lower themselves
//! when they start. Without this, a session's next frame would wait in the same run queue as
//! everybody's chart sweeps and trajectories; with it, frames (and the SSH I/O) go first and
//! the results follow as the cores allow. Each session still keeps at most one job per kind
//! (newest wins), so the backlog never grows.

/// How much nicer the computing threads are than the server's own (session, drawing and SSH)
/// threads; on Linux's scheduler a thread 10 steps nicer gets about a tenth of the share.
pub const BACKGROUND_NICE: i32 = 10;

/// Make the calling thread [`BACKGROUND_NICE`] steps nicer (at most 19; once per thread;
/// Linux only, where the priority of a thread id is the thread's own; elsewhere a no-op).
pub fn lower_this_thread() {
    #[cfg(target_os = "linux")]
    {
        use std::cell::Cell;
        thread_local!(static LOWERED: Cell<bool> = const { Cell::new(false) });
        if !LOWERED.get() {
            LOWERED.set(true);
            // SAFETY: plain syscalls on the calling thread's own id; a failure (a sandbox that
            // forbids it) only leaves the priority as it was.
            unsafe {
                let tid = libc::gettid() as libc::id_t;
                let nice = libc::getpriority(libc::PRIO_PROCESS, tid);
                libc::setpriority(libc::PRIO_PROCESS, tid, (nice + BACKGROUND_NICE).min(19));
            }
        }
    }
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::*;

    fn nice_of_this_thread() -> i32 {
        unsafe { libc::getpriority(libc::PRIO_PROCESS, libc::gettid() as libc::id_t) }
    }

    #[test]
    fn lowers_only_the_calling_thread() {
        let before = nice_of_this_thread();
        let lowered = std::thread::spawn(|| {
            lower_this_thread();
            lower_this_thread();
            nice_of_this_thread()
        })
        .join()
        .unwrap();
        assert_eq!(lowered, (before + BACKGROUND_NICE).min(19));
        assert_eq!(
            nice_of_this_thread(),
            before,
            "the caller's thread is unchanged"
        );
    }
}
