//! A run's clock on one machine, for processes that tick on their own clock
//! (agents with ROS 2 poses, simulated robot drivers): docs/method.md §18.
//!
//! Every process of a team is given the same start, a UNIX time; run time is
//! `t = rate · (UNIX time − start)`. The UNIX time is read **once**, when the
//! clock is made, and paired with the monotonic clock; from then on only the
//! monotonic clock is read, so a step of the system clock (an NTP correction)
//! during the run does not make the run's time jump. What the processes
//! assume of each other's clocks — that their system clocks agree to well
//! within one control period, as NTP or PTP keep them on a LAN — is stated in
//! docs/method.md §18, with what happens when they do not.

use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// One process's view of the run's time.
#[derive(Debug, Clone, Copy)]
pub struct RunClock {
    /// The monotonic instant at which run time is 0 (may be in the past or
    /// the future of the clock's making).
    zero: Instant,
    /// The UNIX time of `zero`, ns (signed: `zero` may be before the epoch
    /// only in theory, but the arithmetic stays honest).
    zero_unix_ns: i128,
    /// Run seconds per wall-clock second.
    rate: f64,
}

/// Nanoseconds since the UNIX epoch now, by the system clock.
fn unix_ns_now() -> i128 {
    match SystemTime::now().duration_since(UNIX_EPOCH) {
        Ok(d) => d.as_nanos() as i128,
        Err(e) => -(e.duration().as_nanos() as i128),
    }
}

impl RunClock {
    /// The clock of a run that starts at `start_unix_ns` (ns since the UNIX
    /// epoch) and runs `rate` times faster than the wall clock.
    pub fn new(start_unix_ns: i128, rate: f64) -> Self {
        let now = Instant::now();
        let ahead = start_unix_ns - unix_ns_now();
        let magnitude = Duration::from_nanos(ahead.unsigned_abs().min(u64::MAX as u128) as u64);
        let zero = if ahead >= 0 {
            now + magnitude
        } else {
            now.checked_sub(magnitude).unwrap_or(now)
        };
        Self {
            zero,
            zero_unix_ns: start_unix_ns,
            rate,
        }
    }

    /// Run time now, s (negative before the start).
    pub fn now(&self) -> f64 {
        let now = Instant::now();
        let seconds = match now.checked_duration_since(self.zero) {
            Some(d) => d.as_secs_f64(),
            None => -self.zero.duration_since(now).as_secs_f64(),
        };
        self.rate * seconds
    }

    /// The instant run time reaches `t`.
    pub fn instant(&self, t: f64) -> Instant {
        let wall = Duration::from_secs_f64((t / self.rate).abs().min(1e9));
        if t >= 0.0 {
            self.zero + wall
        } else {
            self.zero.checked_sub(wall).unwrap_or(self.zero)
        }
    }

    /// The UNIX time, ns, at run time `t`: what a message sent at `t` is
    /// stamped with on the wire.
    pub fn unix_ns(&self, t: f64) -> i128 {
        self.zero_unix_ns + (t / self.rate * 1e9).round() as i128
    }

    /// The run time at UNIX time `unix_ns`.
    pub fn at_unix_ns(&self, unix_ns: i128) -> f64 {
        self.rate * (unix_ns - self.zero_unix_ns) as f64 * 1e-9
    }

    /// Run seconds per wall second.
    pub fn rate(&self) -> f64 {
        self.rate
    }
}

/// The ticks of an agent on its own clock: `t_k = k·P` from the start, each
/// taken once, none twice, and those that passed while the process could not
/// run (it was descheduled, or a tick took longer than a period) skipped and
/// counted, never caught up in a burst.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    period: f64,
    next: u64,
    missed: u64,
}

impl Schedule {
    /// Ticks every `period` s from 0.
    pub fn new(period: f64) -> Self {
        Self {
            period,
            next: 0,
            missed: 0,
        }
    }

    /// The time of the next tick, s.
    pub fn next_time(&self) -> f64 {
        self.next as f64 * self.period
    }

    /// The tick to take at run time `now` (at or after [`next_time`](Self::next_time)):
    /// the latest `t_k ≤ now`. The ticks between the scheduled one and it are
    /// missed. Returns `t_k`.
    pub fn take(&mut self, now: f64) -> f64 {
        let due = (now / self.period + 1e-9).floor().max(0.0) as u64;
        let k = due.max(self.next);
        self.missed += k - self.next;
        self.next = k + 1;
        k as f64 * self.period
    }

    /// Ticks skipped so far.
    pub fn missed(&self) -> u64 {
        self.missed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_time_runs_at_the_rate_from_the_start() {
        let start = unix_ns_now() + 2_000_000_000;
        let clock = RunClock::new(start, 4.0);
        let t = clock.now();
        // Two wall seconds before the start at 4× : −8 s of run time.
        assert!((t + 8.0).abs() < 0.05, "{t}");
        assert_eq!(clock.unix_ns(8.0), start + 2_000_000_000);
        assert_eq!(clock.at_unix_ns(start + 500_000_000), 2.0);
        let wait = clock
            .instant(-7.9)
            .saturating_duration_since(Instant::now());
        assert!(wait < Duration::from_millis(60), "{wait:?}");
    }

    #[test]
    fn a_late_wake_skips_the_ticks_it_missed_and_counts_them() {
        let mut s = Schedule::new(0.1);
        assert_eq!(s.take(0.0), 0.0);
        assert_eq!(s.next_time(), 0.1);
        // Woken a little late for t = 0.1: that tick, nothing missed.
        assert!((s.take(0.13) - 0.1).abs() < 1e-12);
        assert_eq!(s.missed(), 0);
        // Woken at 0.55: 0.2, 0.3 and 0.4 were missed; it ticks at 0.5.
        assert!((s.take(0.55) - 0.5).abs() < 1e-12);
        assert_eq!(s.missed(), 3);
        assert!((s.next_time() - 0.6).abs() < 1e-12);
        // A time a hair under a tick (k·P computed in floating point) counts
        // as that tick: 0.3, with 0.1 and 0.2 missed.
        let mut s = Schedule::new(0.1);
        s.take(0.0);
        assert!((s.take(0.3 - 1e-12) - 0.3).abs() < 1e-12);
        assert_eq!(s.missed(), 2);
    }
}
