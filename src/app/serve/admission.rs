//! Connections before they run an explorer, counted as OpenSSH's `MaxStartups` counts them:
//! at most [`MAX_UNAUTHENTICATED`] not logged in (at most [`MAX_UNAUTHENTICATED_PER_ADDRESS`]
//! from one address), each for at most [`LOGIN_GRACE`]; at most [`MAX_IDLE_AUTHENTICATED`]
//! logged in without an explorer, each for at most [`SESSION_START_GRACE`]. A new connection
//! beyond a cap closes the *oldest* one not logged in (of its own address when that address is
//! at its cap): whoever holds sockets open without logging in only ever holds a bounded number
//! of descriptors, and a new client still gets its turn at once. Also: the descriptor limit
//! raised at start, and log lines about floods at most once per interval ([`RateLog`]).

use super::limits::{
    LOGIN_GRACE, MAX_IDLE_AUTHENTICATED, MAX_UNAUTHENTICATED, MAX_UNAUTHENTICATED_PER_ADDRESS,
    SESSION_START_GRACE,
};
use std::collections::{BTreeMap, HashMap};
use std::net::IpAddr;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::Notify;

/// Where a connection is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Version exchange and authentication.
    Unauthenticated,
    /// Logged in, no explorer yet.
    Authenticated,
    /// Its explorer runs (counted by `--max-sessions`, not here).
    Session,
}

/// One connection's entry in the [`Admission`] counts.
#[derive(Debug)]
struct Entry {
    addr: IpAddr,
    phase: Phase,
    since: Instant,
    kill: Arc<Notify>,
}

#[derive(Debug, Default)]
struct Counts {
    /// Connections by id (ids grow: the first of a phase is the oldest).
    conns: BTreeMap<u64, Entry>,
    unauthenticated: usize,
    per_address: HashMap<IpAddr, usize>,
    authenticated: usize,
}

impl Counts {
    fn leave_phase(&mut self, e_addr: IpAddr, phase: Phase) {
        match phase {
            Phase::Unauthenticated => {
                self.unauthenticated -= 1;
                if let Some(n) = self.per_address.get_mut(&e_addr) {
                    *n -= 1;
                    if *n == 0 {
                        self.per_address.remove(&e_addr);
                    }
                }
            }
            Phase::Authenticated => self.authenticated -= 1,
            Phase::Session => {}
        }
    }

    /// Close the oldest unauthenticated connection (of `addr` when given).
    fn evict_oldest(&mut self, addr: Option<IpAddr>) -> bool {
        let victim = self
            .conns
            .iter()
            .find(|(_, e)| e.phase == Phase::Unauthenticated && addr.is_none_or(|a| a == e.addr))
            .map(|(&id, _)| id);
        match victim.and_then(|id| self.conns.remove(&id)) {
            Some(e) => {
                self.leave_phase(e.addr, e.phase);
                e.kill.notify_one();
                true
            }
            None => false,
        }
    }
}

/// The counts of all connections not yet running an explorer.
#[derive(Debug, Default)]
pub struct Admission {
    counts: Mutex<Counts>,
}

/// What [`Admission::admit`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Admitted {
    /// An older connection not logged in was closed to make room.
    pub evicted: bool,
}

impl Admission {
    /// Count a new connection `id` from `addr` (closed through `kill` when evicted), closing
    /// the oldest one not logged in when a cap is reached.
    pub fn admit(&self, id: u64, addr: IpAddr, kill: Arc<Notify>) -> Admitted {
        let mut c = self.counts.lock().expect("admission");
        let mut evicted = false;
        if c.per_address.get(&addr).copied().unwrap_or(0) >= MAX_UNAUTHENTICATED_PER_ADDRESS {
            evicted |= c.evict_oldest(Some(addr));
        }
        if c.unauthenticated >= MAX_UNAUTHENTICATED {
            evicted |= c.evict_oldest(None);
        }
        c.unauthenticated += 1;
        *c.per_address.entry(addr).or_insert(0) += 1;
        c.conns.insert(
            id,
            Entry {
                addr,
                phase: Phase::Unauthenticated,
                since: Instant::now(),
                kill,
            },
        );
        Admitted { evicted }
    }

    /// Connection `id` logged in; false (and nothing changed) when [`MAX_IDLE_AUTHENTICATED`]
    /// logged-in connections are already waiting without an explorer.
    pub fn authenticated(&self, id: u64) -> bool {
        let mut c = self.counts.lock().expect("admission");
        let Some(phase) = c.conns.get(&id).map(|e| e.phase) else {
            return false;
        };
        if phase != Phase::Unauthenticated {
            return true;
        }
        if c.authenticated >= MAX_IDLE_AUTHENTICATED {
            return false;
        }
        let addr = c.conns[&id].addr;
        c.leave_phase(addr, Phase::Unauthenticated);
        c.authenticated += 1;
        let e = c.conns.get_mut(&id).expect("entry");
        e.phase = Phase::Authenticated;
        e.since = Instant::now();
        true
    }

    /// Connection `id` started its explorer.
    pub fn session(&self, id: u64) {
        let mut c = self.counts.lock().expect("admission");
        if let Some(e) = c.conns.get(&id) {
            let (addr, phase) = (e.addr, e.phase);
            c.leave_phase(addr, phase);
            c.conns.get_mut(&id).expect("entry").phase = Phase::Session;
        }
    }

    /// Connection `id` closed.
    pub fn release(&self, id: u64) {
        let mut c = self.counts.lock().expect("admission");
        if let Some(e) = c.conns.remove(&id) {
            c.leave_phase(e.addr, e.phase);
        }
    }

    /// Connection `id`'s phase and how long it has been in it (None once released/evicted).
    pub fn phase(&self, id: u64) -> Option<(Phase, Duration)> {
        let c = self.counts.lock().expect("admission");
        c.conns.get(&id).map(|e| (e.phase, e.since.elapsed()))
    }

    /// (not logged in, logged in without an explorer).
    pub fn waiting(&self) -> (usize, usize) {
        let c = self.counts.lock().expect("admission");
        (c.unauthenticated, c.authenticated)
    }

    /// Resolves when connection `id` has overstayed its phase's grace ([`LOGIN_GRACE`] not
    /// logged in, [`SESSION_START_GRACE`] logged in without an explorer), with the reason;
    /// never once its explorer runs.
    pub async fn overstayed(&self, id: u64) -> &'static str {
        loop {
            let (grace, why) = match self.phase(id) {
                Some((Phase::Unauthenticated, t)) => (
                    LOGIN_GRACE.saturating_sub(t),
                    "not logged in within the login grace time",
                ),
                Some((Phase::Authenticated, t)) => (
                    SESSION_START_GRACE.saturating_sub(t),
                    "no explorer started within the session start grace time",
                ),
                Some((Phase::Session, _)) | None => return std::future::pending().await,
            };
            if grace.is_zero() {
                return why;
            }
            tokio::time::sleep(grace).await;
        }
    }
}

/// A log line repeated by a flood (accept errors, evictions) printed at most once per
/// interval, with the number of times it happened since the last one printed.
#[derive(Debug)]
pub struct RateLog {
    interval: Duration,
    state: Mutex<(Option<Instant>, u64)>,
}

impl RateLog {
    /// At most one line per `interval`.
    pub const fn new(interval: Duration) -> Self {
        Self {
            interval,
            state: Mutex::new((None, 0)),
        }
    }

    /// Count one occurrence; Some(occurrences since the last line) when a line is due now.
    pub fn hit(&self) -> Option<u64> {
        let mut s = self.state.lock().expect("rate log");
        s.1 += 1;
        let due = s.0.is_none_or(|t| t.elapsed() >= self.interval);
        if due {
            let n = s.1;
            *s = (Some(Instant::now()), 0);
            Some(n)
        } else {
            None
        }
    }
}

/// Raise this process's soft descriptor limit to its hard limit; (soft, hard) after.
pub fn raise_nofile_limit() -> std::io::Result<(u64, u64)> {
    // SAFETY: getrlimit / setrlimit on a local struct.
    unsafe {
        let mut r = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        if libc::getrlimit(libc::RLIMIT_NOFILE, &mut r) != 0 {
            return Err(std::io::Error::last_os_error());
        }
        if r.rlim_cur < r.rlim_max {
            let want = libc::rlimit {
                rlim_cur: r.rlim_max,
                rlim_max: r.rlim_max,
            };
            if libc::setrlimit(libc::RLIMIT_NOFILE, &want) == 0 {
                r = want;
            }
        }
        Ok((r.rlim_cur, r.rlim_max))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ip(last: u8) -> IpAddr {
        IpAddr::from([10, 0, 0, last])
    }

    #[test]
    fn a_full_address_evicts_its_own_oldest_and_logins_move_on() {
        let a = Admission::default();
        let kills: Vec<Arc<Notify>> = (0..=MAX_UNAUTHENTICATED_PER_ADDRESS)
            .map(|_| Arc::new(Notify::new()))
            .collect();
        for (i, k) in kills
            .iter()
            .enumerate()
            .take(MAX_UNAUTHENTICATED_PER_ADDRESS)
        {
            assert!(!a.admit(i as u64, ip(1), k.clone()).evicted);
        }
        // Another address is not affected by the first one's cap.
        assert!(!a.admit(100, ip(2), Arc::new(Notify::new())).evicted);
        let n = MAX_UNAUTHENTICATED_PER_ADDRESS as u64;
        assert!(a.admit(n, ip(1), kills[n as usize].clone()).evicted);
        // The oldest of address 1 (id 0) is gone, the newest is counted.
        assert!(a.phase(0).is_none());
        assert_eq!(a.phase(n).map(|p| p.0), Some(Phase::Unauthenticated));
        assert_eq!(a.waiting(), (MAX_UNAUTHENTICATED_PER_ADDRESS + 1, 0));
        assert!(a.authenticated(n));
        assert_eq!(a.waiting(), (MAX_UNAUTHENTICATED_PER_ADDRESS, 1));
        a.session(n);
        assert_eq!(a.waiting(), (MAX_UNAUTHENTICATED_PER_ADDRESS, 0));
        a.release(n);
        a.release(100);
        for i in 1..n {
            a.release(i);
        }
        assert_eq!(a.waiting(), (0, 0));
    }

    #[test]
    fn the_global_cap_evicts_the_oldest_of_any_address() {
        let a = Admission::default();
        let mut id = 0;
        for k in 0..MAX_UNAUTHENTICATED {
            a.admit(id, ip((k % 250) as u8), Arc::new(Notify::new()));
            id += 1;
        }
        assert_eq!(a.waiting().0, MAX_UNAUTHENTICATED);
        assert!(a.admit(id, ip(251), Arc::new(Notify::new())).evicted);
        assert_eq!(a.waiting().0, MAX_UNAUTHENTICATED);
        assert!(a.phase(0).is_none());
    }

    #[test]
    fn logged_in_without_a_session_is_capped() {
        let a = Admission::default();
        let addr = |id: u64| IpAddr::from([10, 1, (id / 200) as u8, (id % 200) as u8]);
        for id in 0..MAX_IDLE_AUTHENTICATED as u64 {
            a.admit(id, addr(id), Arc::new(Notify::new()));
            assert!(a.authenticated(id));
        }
        let last = MAX_IDLE_AUTHENTICATED as u64;
        a.admit(last, addr(last), Arc::new(Notify::new()));
        assert!(!a.authenticated(last));
        assert_eq!(a.phase(last).map(|p| p.0), Some(Phase::Unauthenticated));
        a.session(0);
        assert!(a.authenticated(MAX_IDLE_AUTHENTICATED as u64));
    }

    #[test]
    fn rate_log_prints_once_per_interval_with_the_count() {
        let r = RateLog::new(Duration::from_secs(3600));
        assert_eq!(r.hit(), Some(1));
        for _ in 0..99 {
            assert_eq!(r.hit(), None);
        }
        let r = RateLog::new(Duration::ZERO);
        assert_eq!(r.hit(), Some(1));
        assert_eq!(r.hit(), Some(1));
    }

    #[test]
    fn the_descriptor_limit_is_raised_to_the_hard_limit() {
        let (soft, hard) = raise_nofile_limit().unwrap();
        assert_eq!(soft, hard);
    }
}
