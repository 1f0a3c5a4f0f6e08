//! Sampled-data robot agents (docs/method.md §9): one agent per robot, each owning only
//! its local state and talking to the others only through encoded messages.
//!
//! - [`LeaderAgent`] tracks the reference robot (docs/method.md §3) and broadcasts its pose,
//!   rate and speed `(ξ_0, ξ̇_0, v_0)`.
//! - [`FollowerAgent`] runs its share of the distributed estimator (docs/method.md §6, eqs.
//!   15–18) from the messages it last heard — one Jacobi sweep of the exact solve
//!   per control period — then its formation reference (§7) and its controller
//!   (§8), and publishes `{id, seq, stamp, ξ_i, v̂_i, ξ̇_i, hops}`.
//! - [`message`] is the versioned binary codec of those messages, and
//!   [`plausibility`] what an agent believes of them (docs/method.md §16.1).
//! - A [`Transport`] carries them over a middleware; the simulator's network
//!   ([`crate::transport::network::SimNetwork`]) routes what the agents publish,
//!   each message decoded once for all its receivers, and hands it to
//!   [`FollowerAgent::accept`].
//! - [`stability`] computes their discrete stability margins at a period.
//! - [`Recovery`] is what they do about a cut (docs/method.md §15).
//!
//! Every per-robot law is the library's own pure function
//! ([`crate::estimation::estimator::pose_rate`], [`crate::control::tracking::Controller::control`], …),
//! the same code as in the continuous-time closed loop.

mod follower;
mod leader;
pub mod message;
pub mod plausibility;
mod recovery;
mod safety;
mod source;
pub mod stability;

pub use follower::{AgentStats, FollowerAgent, FollowerConfig};
pub use leader::LeaderAgent;
pub use recovery::Recovery;
pub use safety::SafetyStage;

use crate::model::unicycle::{Pose, Twist};
use crate::transport::Transport;

/// One control period of a follower over a transport: drain the inbox, hand each message to the agent, tick, publish.
///
/// `surroundings` are the poses it senses of the robots around it, for its
/// safety filter (ignored without one).
///
/// `inbox` is a reusable buffer: it is cleared, filled by
/// [`Transport::drain`], and left holding this tick's messages. `out` receives
/// the agent's message, which is then published. Returns the command to hold
/// until the next tick.
pub fn follower_tick(
    agent: &mut FollowerAgent,
    transport: &mut dyn Transport,
    now: f64,
    pose: Pose,
    surroundings: &[Pose],
    inbox: &mut Vec<Vec<u8>>,
    out: &mut Vec<u8>,
) -> Twist {
    inbox.clear();
    transport.drain(inbox);
    for bytes in inbox.iter() {
        agent.receive(bytes, now);
    }
    let command = agent.tick(now, pose, surroundings, out);
    transport.publish(out);
    command
}

/// The same for the leader (it receives nothing).
///
/// It ticks with its sensed pose and the reference robot's pose and
/// `(v_r, ω_r)`, and publishes its broadcast. Returns the command to hold until
/// the next tick.
#[allow(clippy::too_many_arguments)]
pub fn leader_tick(
    agent: &mut LeaderAgent,
    transport: &mut dyn Transport,
    now: f64,
    pose: Pose,
    reference: Pose,
    reference_twist: Twist,
    surroundings: &[Pose],
    out: &mut Vec<u8>,
) -> Twist {
    let command = agent.tick(now, pose, reference, reference_twist, surroundings, out);
    transport.publish(out);
    command
}

#[cfg(test)]
mod tests {
    use super::message::{Message, NO_PATH};
    use super::*;
    use crate::control::formation_reference::HeadingRule;
    use crate::control::shunting::Shunting;
    use crate::control::tracking::{Controller, Gains};
    use crate::estimation::estimator::{LeaderEstimate, SpeedGains};
    use crate::model::body::Body;

    /// A loopback: what is published is what the next drain returns.
    #[derive(Default)]
    struct Loopback {
        queue: Vec<Vec<u8>>,
        published: Vec<Vec<u8>>,
    }

    impl Transport for Loopback {
        fn publish(&mut self, message: &[u8]) {
            self.published.push(message.to_vec());
        }

        fn drain(&mut self, inbox: &mut Vec<Vec<u8>>) {
            inbox.append(&mut self.queue);
        }
    }

    #[test]
    fn ticks_drain_receive_and_publish() {
        let gains = Gains {
            k1: 2.0,
            k2: 3.0,
            k3: 5.0,
        };
        let mut leader = LeaderAgent::new(
            Controller::Bioinspired(gains),
            Shunting::default(),
            Body::UNICYCLE,
            0.1,
        );
        let config = FollowerConfig {
            id: 0,
            followers: 1,
            offset: [-2.0, 0.0],
            controller: Controller::Bioinspired(gains),
            shunting: Shunting::default(),
            xi: [1.0; 3],
            speed: SpeedGains {
                alpha: 20.0,
                beta: 5.0,
                sign_width: 0.0,
            },
            heading: HeadingRule::Leader,
            neighbours: vec![],
            leader_weight: 1.0,
            body: Body::UNICYCLE,
            period: 0.1,
            timeout: 0.5,
            recovery: None,
        };
        let mut follower = FollowerAgent::new(config, LeaderEstimate::default());
        let (mut to_leader, mut to_follower) = (Loopback::default(), Loopback::default());
        // Left over from elsewhere: must not be handed to the agent.
        let mut inbox = vec![vec![0u8; 3]];
        let mut out = Vec::new();
        for k in 0..3u32 {
            let t = f64::from(k) * 0.1;
            let pose = Pose::new(t, 0.0, 0.0);
            let reference = Pose::new(t, 0.1, 0.0);
            let twist = Twist { v: 1.0, omega: 0.0 };
            let c0 = leader_tick(
                &mut leader,
                &mut to_leader,
                t,
                pose,
                reference,
                twist,
                &[],
                &mut out,
            );
            assert_eq!(to_leader.published.last(), Some(&out));
            to_follower.queue.append(&mut to_leader.published);
            let c1 = follower_tick(
                &mut follower,
                &mut to_follower,
                t,
                Pose::new(t - 2.0, 0.0, 0.0),
                &[],
                &mut inbox,
                &mut out,
            );
            assert!(c0.v.is_finite() && c1.v.is_finite());
            assert_eq!(inbox.len(), 1, "this tick's leader message");
            assert!(to_follower.queue.is_empty());
            assert_eq!(to_follower.published.last(), Some(&out));
            match Message::decode(&out) {
                Ok(Message::Follower(m)) => assert_eq!((m.id, m.seq, m.hops), (1, k + 1, 0)),
                other => panic!("{other:?}"),
            }
        }
        let stats = follower.stats();
        assert_eq!((stats.received, stats.undecodable), (3, 0));
        assert!(follower.has_path());
        assert_ne!(NO_PATH, 0);
    }
}
