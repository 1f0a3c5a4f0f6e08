//! An agent's final report, filed with whoever collects the team's reports
//! (the world, or the launcher of `launch --ros2`) and acknowledged.
//!
//! A plain put at the end of a run can be lost: the process closes its session
//! right after, and a link torn down with bytes still queued (QUIC drops a
//! stream's unsent data on close; TCP resets a socket closed with unread
//! input) takes them with it. So the report travels as the payload of a Zenoh
//! query on `report/<robot>`, and the collector's queryable answers once the
//! report is in its inbox: an answered query is a delivered report.
//!
//! - Unanswered within a timeout, the query is sent again, up to [`ATTEMPTS`]
//!   times in all (the collector keeps the last copy; they are identical).
//! - With nobody collecting (no queryable on the key, e.g. robots driven by
//!   ROS 2 with no launcher), or a collector that refuses it, Zenoh ends the
//!   query at once without an answer: [`Filing::Uncollected`], not retried.

use crate::inbox::{Arrival, Topic};
use crate::keys::robot_of;
use anyhow::{Result, anyhow};
use std::sync::mpsc::Sender;
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::query::Queryable;

/// Queries sent in all before a report is given up as lost.
pub const ATTEMPTS: u32 = 3;

/// What became of a filed report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Filing {
    /// A collector acknowledged it, at the given attempt (1-based).
    Acknowledged(u32),
    /// Nobody kept it: no collector on its key, or one that refused it.
    Uncollected,
    /// Every attempt went unanswered within its timeout.
    Lost,
}

/// Files `report` on `key` (a `report/<robot>` key), waiting up to `timeout`
/// for each attempt's acknowledgement.
pub fn file(
    session: &zenoh::Session,
    key: &str,
    report: &[u8],
    timeout: Duration,
) -> Result<Filing> {
    for attempt in 1..=ATTEMPTS {
        let sent = Instant::now();
        let replies = session
            .get(key)
            .payload(report.to_vec())
            .timeout(timeout)
            .wait()
            .map_err(|e| anyhow!("cannot file the report on {key}: {e}"))?;
        // The channel ends with the query: at the first answer's heels, at
        // once when nobody answers for the key, or at the timeout.
        let mut answered = false;
        while let Ok(reply) = replies.recv() {
            answered |= reply.result().is_ok();
        }
        if answered {
            return Ok(Filing::Acknowledged(attempt));
        }
        if sent.elapsed() < timeout / 2 {
            return Ok(Filing::Uncollected);
        }
    }
    Ok(Filing::Lost)
}

/// Collects the reports filed on `key` (`report/*`): each arrives on `to` as
/// [`Topic::Report`] with the robot ending its key, and is acknowledged once
/// it is there. A query without a payload is answered with an error and not
/// passed on.
pub fn collect(session: &zenoh::Session, key: &str, to: &Sender<Arrival>) -> Result<Queryable<()>> {
    let to = to.clone();
    session
        .declare_queryable(key.to_owned())
        .callback(move |query| {
            let Some(payload) = query.payload() else {
                let _ = query.reply_err("a report is the query's payload").wait();
                return;
            };
            let arrival = Arrival {
                topic: Topic::Report,
                robot: robot_of(query.key_expr().as_str()),
                bytes: payload.to_bytes().into_owned(),
                latency: None,
                world: None,
            };
            // Acknowledged only once it is in the inbox; a closed inbox means
            // the collector is shutting down, and the report is not kept.
            if to.send(arrival).is_ok() {
                let _ = query
                    .reply(query.key_expr().clone(), Vec::<u8>::new())
                    .wait();
            }
        })
        .wait()
        .map_err(|e| anyhow!("cannot collect reports on {key}: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session::Network;
    use std::sync::mpsc;

    fn pair() -> (zenoh::Session, zenoh::Session) {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let endpoint = format!("tcp/127.0.0.1:{port}");
        let collector = Network {
            listen: vec![endpoint.clone()],
            ..Network::default()
        }
        .open()
        .unwrap();
        let agent = Network {
            connect: vec![endpoint],
            ..Network::default()
        }
        .open()
        .unwrap();
        (collector, agent)
    }

    /// Robot `robot`'s report, `{}`, filed from `agent`.
    fn filed(agent: &zenoh::Session, robot: usize, timeout: Duration) -> Filing {
        file(
            agent,
            &format!("formation/t/report/{robot}"),
            b"{}",
            timeout,
        )
        .unwrap()
    }

    #[test]
    fn a_filed_report_is_in_the_collectors_inbox_once_acknowledged() {
        let (collector, agent) = pair();
        let (tx, rx) = mpsc::channel();
        let _reports = collect(&collector, "formation/t/report/*", &tx).unwrap();
        // The agent's session learns of the queryable shortly after it opens.
        let deadline = Instant::now() + Duration::from_secs(10);
        let filing = loop {
            let f = filed(&agent, 3, Duration::from_secs(2));
            if f != Filing::Uncollected || Instant::now() > deadline {
                break f;
            }
            std::thread::sleep(Duration::from_millis(50));
        };
        assert_eq!(filing, Filing::Acknowledged(1));
        // In the inbox before the acknowledgement came back: no waiting.
        let a = rx.try_recv().expect("the report is in the inbox");
        assert_eq!(
            (a.topic, a.robot, a.bytes),
            (Topic::Report, Some(3), b"{}".to_vec())
        );
        assert!(rx.try_recv().is_err(), "filed once");
        let _ = agent.close().wait();
        let _ = collector.close().wait();
    }

    #[test]
    fn with_nobody_collecting_a_report_is_uncollected_at_once() {
        let (_collector, agent) = pair();
        let started = Instant::now();
        let filing = filed(&agent, 1, Duration::from_secs(5));
        assert_eq!(filing, Filing::Uncollected);
        assert!(
            started.elapsed() < Duration::from_secs(2),
            "{:?}",
            started.elapsed()
        );
    }

    #[test]
    fn a_report_never_acknowledged_in_time_is_sent_again_then_lost() {
        let (collector, agent) = pair();
        let (tx, rx) = mpsc::channel();
        let _slow = collector
            .declare_queryable("formation/t/report/*")
            .callback(move |query| {
                // Answers, but only after the filer has stopped waiting.
                std::thread::sleep(Duration::from_millis(400));
                let _ = tx.send(());
                let _ = query
                    .reply(query.key_expr().clone(), Vec::<u8>::new())
                    .wait();
            })
            .wait()
            .unwrap();
        let deadline = Instant::now() + Duration::from_secs(10);
        while rx.try_recv().is_err() {
            // Until the collector has seen a query: its queryable is known.
            let _ = filed(&agent, 2, Duration::from_millis(600));
            assert!(Instant::now() < deadline, "the queryable was never reached");
        }
        while rx.recv_timeout(Duration::from_secs(1)).is_ok() {}
        let started = Instant::now();
        let timeout = Duration::from_millis(150);
        let filing = filed(&agent, 2, timeout);
        assert_eq!(filing, Filing::Lost);
        assert!(
            started.elapsed() >= timeout * ATTEMPTS,
            "{:?}",
            started.elapsed()
        );
        let seen = std::iter::from_fn(|| rx.recv_timeout(Duration::from_secs(2)).ok()).count();
        assert_eq!(
            seen, ATTEMPTS as usize,
            "every attempt reached the collector"
        );
    }
}
