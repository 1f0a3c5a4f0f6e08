//! The safety filter's quadratic program (docs/method.md §14.3): the point of a
//! polygon nearest a given point, solved exactly.
//!
//! Minimize `‖z − ẑ‖²` over `z ∈ ℝ²` subject to `a_k·z ≤ b_k`, `k = 1…m`. The
//! objective is strictly convex, so the optimum is unique when the polygon is
//! not empty, and the incremental rule of Seidel's algorithm holds: let `z_k`
//! be the optimum under the first `k` constraints; if `z_{k−1}` meets
//! constraint `k` then `z_k = z_{k−1}`, and otherwise `z_k` lies on its line
//! `a_k·z = b_k`. On that line the problem is one-dimensional: the nearest
//! point of an interval (cut by the `k − 1` earlier constraints) to the foot of
//! `ẑ`'s perpendicular. So `m` constraints cost at most `m(m − 1)/2` interval
//! cuts, and far fewer when few constraints bind: the filter's problems have a
//! handful of constraints and rarely more than two active.

/// The half-plane `a·z ≤ b`, with `‖a‖ = 1` (see [`HalfPlane::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfPlane {
    /// Unit normal, pointing out of the half-plane.
    pub a: [f64; 2],
    /// Signed distance of the boundary line from the origin along `a`.
    pub b: f64,
}

/// Slack allowed on a constraint, in the units of `z`: rounding, not geometry.
const TOLERANCE: f64 = 1e-12;

impl HalfPlane {
    /// The empty half-plane: no `z` meets it.
    pub const EMPTY: HalfPlane = HalfPlane {
        a: [1.0, 0.0],
        b: f64::NEG_INFINITY,
    };

    /// `a·z ≤ b`, normalized; `None` when `a = 0` (the constraint is then `0 ≤
    /// b`, and says nothing about `z`; see [`HalfPlane::or_empty`] for `b < 0`).
    pub fn new(a: [f64; 2], b: f64) -> Option<Self> {
        let norm = a[0].hypot(a[1]);
        (norm > 0.0).then(|| Self {
            a: [a[0] / norm, a[1] / norm],
            b: b / norm,
        })
    }

    /// `a·z ≤ b` as [`new`](Self::new) makes it, and for `a = 0` the empty
    /// half-plane when `b < 0` (`0 ≤ b` fails whatever `z`).
    pub fn or_empty(a: [f64; 2], b: f64) -> Option<Self> {
        Self::new(a, b).or((b < 0.0).then_some(Self::EMPTY))
    }

    /// `a·z − b`: positive outside.
    #[inline]
    pub fn excess(&self, z: [f64; 2]) -> f64 {
        self.a[0] * z[0] + self.a[1] * z[1] - self.b
    }
}

/// The point nearest `nominal` in the intersection of `constraints`, `None`
/// when the intersection is empty. `nominal` itself, bit for bit, when it meets
/// every constraint.
///
/// ```
/// use formation::control::safety::qp::{HalfPlane, nearest};
/// // z₁ ≤ 1 and z₂ ≤ 1 from (3, 2): the corner (1, 1).
/// let box_corner = [HalfPlane::new([1.0, 0.0], 1.0).unwrap(), HalfPlane::new([0.0, 1.0], 1.0).unwrap()];
/// assert_eq!(nearest([3.0, 2.0], &box_corner), Some([1.0, 1.0]));
/// // z₁ ≤ −1 and −z₁ ≤ 0 cannot both hold.
/// let empty = [HalfPlane::new([1.0, 0.0], -1.0).unwrap(), HalfPlane::new([-1.0, 0.0], 0.0).unwrap()];
/// assert_eq!(nearest([0.0, 0.0], &empty), None);
/// ```
pub fn nearest(nominal: [f64; 2], constraints: &[HalfPlane]) -> Option<[f64; 2]> {
    let mut z = nominal;
    for (k, c) in constraints.iter().enumerate() {
        if c.excess(z) <= TOLERANCE {
            continue;
        }
        if c.b == f64::NEG_INFINITY {
            return None;
        }
        // The foot of the perpendicular from the nominal point to line k, and
        // the line's direction.
        let e = c.excess(nominal);
        let foot = [nominal[0] - e * c.a[0], nominal[1] - e * c.a[1]];
        let along = [-c.a[1], c.a[0]];
        // The interval [low, high] of t with foot + t·along meeting every
        // earlier constraint.
        let (mut low, mut high) = (f64::NEG_INFINITY, f64::INFINITY);
        for earlier in &constraints[..k] {
            let slope = earlier.a[0] * along[0] + earlier.a[1] * along[1];
            let room = -earlier.excess(foot);
            if slope.abs() <= f64::EPSILON {
                // Parallel: the whole line is in, or out.
                if room < -TOLERANCE {
                    return None;
                }
            } else if slope > 0.0 {
                high = high.min(room / slope);
            } else {
                low = low.max(room / slope);
            }
        }
        if low > high + TOLERANCE {
            return None;
        }
        let t = 0.0f64.clamp(low.min(high), high.max(low));
        z = [foot[0] + t * along[0], foot[1] + t * along[1]];
    }
    Some(z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plane(a: [f64; 2], b: f64) -> HalfPlane {
        HalfPlane::new(a, b).unwrap()
    }

    /// One violated constraint: the orthogonal projection, by hand.
    #[test]
    fn one_constraint_is_the_projection() {
        // z₁ + z₂ ≤ 1 from (2, 2): foot (0.5, 0.5).
        let z = nearest([2.0, 2.0], &[plane([1.0, 1.0], 1.0)]).unwrap();
        assert!((z[0] - 0.5).abs() < 1e-15 && (z[1] - 0.5).abs() < 1e-15);
    }

    /// A constraint met at the nominal point leaves it, bit for bit.
    #[test]
    fn a_feasible_nominal_is_returned_unchanged() {
        let nominal = [0.1234567, -7.654321];
        let planes = [plane([1.0, 0.0], 1.0), plane([0.3, -0.2], 5.0)];
        assert_eq!(nearest(nominal, &planes), Some(nominal));
    }

    /// The projection onto the second line violates the first: the optimum is
    /// the vertex, found on the second line's interval.
    #[test]
    fn the_vertex_when_two_bind() {
        // z₂ ≤ 0 and z₁ − z₂ ≤ −1 (i.e. z₁ ≤ z₂ − 1) from (0, 1): projecting
        // onto the second gives (−0.5, 0.5), above z₂ = 0; the answer is the
        // vertex (−1, 0).
        let z = nearest(
            [0.0, 1.0],
            &[plane([0.0, 1.0], 0.0), plane([1.0, -1.0], -1.0)],
        )
        .unwrap();
        assert!((z[0] + 1.0).abs() < 1e-15 && z[1].abs() < 1e-15, "{z:?}");
    }

    /// Parallel constraints facing each other with a gap leave one line.
    #[test]
    fn parallel_slab() {
        // 1 ≤ z₁ ≤ 2 from (0, 3): (1, 3).
        let z = nearest(
            [0.0, 3.0],
            &[plane([1.0, 0.0], 2.0), plane([-1.0, 0.0], -1.0)],
        )
        .unwrap();
        assert!((z[0] - 1.0).abs() < 1e-15 && (z[1] - 3.0).abs() < 1e-15);
        assert_eq!(
            nearest(
                [0.0, 3.0],
                &[plane([1.0, 0.0], 1.0), plane([-1.0, 0.0], -2.0)]
            ),
            None
        );
    }

    #[test]
    fn a_zero_normal_is_no_constraint_or_none_at_all() {
        assert_eq!(HalfPlane::new([0.0, 0.0], 1.0), None);
        assert_eq!(HalfPlane::or_empty([0.0, 0.0], 1.0), None);
        let empty = HalfPlane::or_empty([0.0, 0.0], -1.0).unwrap();
        assert_eq!(nearest([0.0, 0.0], &[empty]), None);
        assert_eq!(nearest([3.0, -2.0], &[plane([1.0, 0.0], 1.0), empty]), None);
    }
}
