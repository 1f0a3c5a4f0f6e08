//! The initial poses of a generated swarm: at the formation points, or
//! jittered from them.

use crate::model::unicycle::Pose;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Each follower at its formation point of the leader's pose: position
/// `p_0 + R(θ_0)·o_i`, heading `θ_0`.
pub fn formation_poses(leader: Pose, offsets: &[[f64; 2]]) -> Vec<Pose> {
    offsets
        .iter()
        .map(|&o| {
            let [x, y] = leader.body_to_world(o);
            Pose::new(x, y, leader.theta)
        })
        .collect()
}

/// Adds independent uniform noise to each pose: in `[−position, position)` to
/// `x` and `y`, in `[−heading, heading)` to `θ`. For each pose in order, three
/// numbers `u` are drawn, for `x`, `y`, `θ` in that order, from
/// `ChaCha8Rng::seed_from_u64(seed)` on stream 1, each `rng.random::<f64>()` in
/// `[0, 1)`; the noise is `bound·(2u − 1)`. Numbers are drawn whether a bound is
/// zero or not.
pub fn jitter(poses: &mut [Pose], position: f64, heading: f64, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    let mut noise = |bound: f64| bound * (2.0 * rng.random::<f64>() - 1.0);
    for p in poses {
        p.x += noise(position);
        p.y += noise(position);
        p.theta += noise(heading);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::swarm::{Shape, offsets};
    use std::f64::consts::PI;

    #[test]
    fn formation_poses_carry_the_offsets_in_the_leader_frame() {
        let leader = Pose::new(1.0, 2.0, PI / 2.0);
        let poses = formation_poses(leader, &[[-1.0, 0.0], [0.0, 1.0]]);
        // Behind a leader heading north is south; its left is west.
        assert!((poses[0].x - 1.0).abs() < 1e-12 && (poses[0].y - 1.0).abs() < 1e-12);
        assert!((poses[1].x - 0.0).abs() < 1e-12 && (poses[1].y - 2.0).abs() < 1e-12);
        assert!(poses.iter().all(|p| p.theta == PI / 2.0));
    }

    #[test]
    fn jitter_is_reproducible_bounded_and_seeded() {
        let base = formation_poses(Pose::default(), &offsets(Shape::Line, 50, 1.0));
        let jittered = |seed| {
            let mut p = base.clone();
            jitter(&mut p, 0.5, 0.1, seed);
            p
        };
        let a = jittered(7);
        assert_eq!(a, jittered(7));
        assert_ne!(a, jittered(8));
        for (p, q) in a.iter().zip(&base) {
            assert!((p.x - q.x).abs() <= 0.5 && (p.y - q.y).abs() <= 0.5);
            assert!((p.theta - q.theta).abs() <= 0.1);
            assert!(p != q);
        }
        // The draw order: x, y, θ of each pose in turn.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        rng.set_stream(1);
        let mut u = || 2.0 * rng.random::<f64>() - 1.0;
        let (dx, dy, dth) = (0.5 * u(), 0.5 * u(), 0.1 * u());
        assert_eq!(a[0].x, base[0].x + dx);
        assert_eq!(a[0].y, base[0].y + dy);
        assert_eq!(a[0].theta, base[0].theta + dth);
    }
}
