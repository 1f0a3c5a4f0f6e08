//! The zero-order hold (docs/method.md §9): a sampled-data agent's command is
//! held constant over its control period, with its turn rate limited to what
//! one period can carry out.

use crate::model::unicycle::Twist;

/// The most a command held over one control period may turn the robot, rad.
pub const MAX_TURN_PER_PERIOD: f64 = 0.5;

/// A command as held over one period `P`: its turn rate limited to
/// `±MAX_TURN_PER_PERIOD / P`. A sampled-data loop cannot follow a faster turn
/// (the heading would jump by radians between two ticks and the heading loop
/// alias); the paper's gains ask for hundreds of rad/s in the first instants
/// after a large initial error, which only the continuous-time loop can carry
/// out. At `P = 1 ms` the limit is 500 rad/s.
#[inline]
pub fn held(command: Twist, period: f64) -> Twist {
    let limit = MAX_TURN_PER_PERIOD / period;
    Twist {
        v: command.v,
        omega: command.omega.clamp(-limit, limit),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn held_limits_the_turn_rate_to_half_a_radian_per_period() {
        assert_eq!(MAX_TURN_PER_PERIOD, 0.5);
        let next_up = |x: f64| f64::from_bits(x.to_bits() + 1);
        let next_down = |x: f64| f64::from_bits(x.to_bits() - 1);
        for period in [1e-3, 0.01, 0.02, 0.1, 1.0, 3.0] {
            let limit = 0.5 / period;
            for v in [-1.5, 0.0, 2.0] {
                // Past the limit: exactly ±0.5/P, the speed untouched.
                for omega in [
                    next_up(limit),
                    1.5 * limit,
                    1e9 * limit,
                    f64::MAX,
                    f64::INFINITY,
                ] {
                    for (omega, want) in [(omega, limit), (-omega, -limit)] {
                        let got = held(Twist { v, omega }, period);
                        assert_eq!(
                            (got.v.to_bits(), got.omega.to_bits()),
                            (v.to_bits(), want.to_bits()),
                            "P = {period}, ω = {omega}"
                        );
                    }
                }
                // Up to the limit: bit for bit.
                for omega in [
                    0.0,
                    1e-300,
                    0.3 * limit,
                    0.5 * limit,
                    next_down(limit),
                    limit,
                ] {
                    for omega in [omega, -omega] {
                        let got = held(Twist { v, omega }, period);
                        assert_eq!(
                            (got.v.to_bits(), got.omega.to_bits()),
                            (v.to_bits(), omega.to_bits()),
                            "P = {period}, ω = {omega}"
                        );
                    }
                }
            }
        }
    }
}
