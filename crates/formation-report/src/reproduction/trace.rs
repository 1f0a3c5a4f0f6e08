//! What the reproduction keeps of a run, sample by sample: both totals of the
//! formation error, and each follower's estimation error and commands.

use formation::dynamics::closed_loop::Snapshot;
use formation::metrics::formation_error::formation_error;
use formation::model::angle::wrap;
use formation::model::unicycle::Heading;
use formation::sim::simulation::Recorder;

/// A run's output rows, reduced to what the claims measure.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Times of the rows, s.
    pub t: Vec<f64>,
    /// `E(t)` against the formation points (docs/method.md §10).
    pub e: Vec<f64>,
    /// The paper's literal `E(t)` (Sect. 5): each follower's distance to the
    /// *leader*, `√(Σ_i (x_i − x_0)² + (y_i − y_0)² + wrap(θ_i − θ_0)²)`.
    pub e_paper: Vec<f64>,
    /// By row: the leader's distance to the reference robot `‖p_0 − p_r‖`, m.
    pub leader_error: Vec<f64>,
    /// By follower (0-based), by row: `ρ_i`, its distance to its formation
    /// point, m.
    pub position: Vec<Vec<f64>>,
    /// By follower, by row: `‖(x̂_i, ŷ_i) − (x_0, y_0)‖`, m.
    pub estimate: Vec<Vec<f64>>,
    /// By follower, by row: the commanded speed `v_i`, m/s.
    pub v: Vec<Vec<f64>>,
    /// By follower, by row: the commanded turn rate `ω_i`, rad/s.
    pub omega: Vec<Vec<f64>>,
    /// The followers' offsets `o_i`, m.
    offsets: Vec<[f64; 2]>,
}

impl Recorder for Trace {
    fn record(&mut self, s: &Snapshot, total: f64) -> std::io::Result<()> {
        let n = s.followers();
        if self.estimate.len() != n {
            self.position = vec![Vec::new(); n];
            self.estimate = vec![Vec::new(); n];
            self.v = vec![Vec::new(); n];
            self.omega = vec![Vec::new(); n];
        }
        let leader = s.leader_pose();
        let heading = Heading::of(leader.theta);
        let mut paper = 0.0;
        for i in 0..n {
            let p = s.follower_pose(i);
            let (dx, dy) = (p.x - leader.x, p.y - leader.y);
            paper += dx * dx + dy * dy + wrap(p.theta - leader.theta).powi(2);
            let offset = self.offsets.get(i).copied().unwrap_or_default();
            let (rho, _) = formation_error(&p, &leader, heading, offset);
            self.position[i].push(rho);
            let estimate = s.estimate(i).pose;
            self.estimate[i].push((estimate.x - leader.x).hypot(estimate.y - leader.y));
            self.v[i].push(s.commands.followers[i].v);
            self.omega[i].push(s.commands.followers[i].omega);
        }
        let reference = s.reference_pose();
        self.leader_error
            .push((leader.x - reference.x).hypot(leader.y - reference.y));
        self.t.push(s.t);
        self.e.push(total);
        self.e_paper.push(paper.sqrt());
        Ok(())
    }
}

impl Trace {
    /// An empty trace of followers with `offsets`.
    pub fn new(offsets: Vec<[f64; 2]>) -> Self {
        Self {
            offsets,
            ..Self::default()
        }
    }

    /// The row at time `t` (the first at or after it), `None` past the end.
    pub fn row_at(&self, t: f64) -> Option<usize> {
        self.t.iter().position(|&s| s >= t - 1e-9)
    }

    /// `series` at time `t` (the first row at or after it).
    pub fn at(&self, series: &[f64], t: f64) -> Option<f64> {
        self.row_at(t).and_then(|k| series.get(k).copied())
    }

    /// `∫ series dt` over `[from, to]` by the trapezoidal rule over the rows.
    pub fn integral(&self, series: &[f64], from: f64, to: f64) -> f64 {
        let mut sum = 0.0;
        for k in 1..self.t.len().min(series.len()) {
            let (a, b) = (self.t[k - 1], self.t[k]);
            if a >= from - 1e-9 && b <= to + 1e-9 {
                sum += 0.5 * (series[k - 1] + series[k]) * (b - a);
            }
        }
        sum
    }

    /// The first row time after which `series` stays below `tolerance` to the
    /// end; `None` if its last row is not below it.
    pub fn settles(&self, series: &[f64], tolerance: f64) -> Option<f64> {
        let last_above = series.iter().rposition(|&x| x >= tolerance || x.is_nan());
        match last_above {
            None => self.t.first().copied(),
            Some(k) if k + 1 < series.len() => self.t.get(k + 1).copied(),
            Some(_) => None,
        }
    }

    /// The largest value of `series` over rows with `t ≥ from`.
    pub fn max_from(&self, series: &[f64], from: f64) -> f64 {
        self.t
            .iter()
            .zip(series)
            .filter(|(t, _)| **t >= from - 1e-9)
            .map(|(_, x)| *x)
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::Trace;

    fn trace(t: &[f64], e: &[f64]) -> Trace {
        Trace {
            t: t.to_vec(),
            e: e.to_vec(),
            ..Trace::default()
        }
    }

    #[test]
    fn settling_integrals_and_lookups_by_hand() {
        let tr = trace(&[0.0, 1.0, 2.0, 3.0, 4.0], &[5.0, 0.5, 2.0, 0.5, 0.2]);
        // Above 1 at t = 2, below from t = 3 on.
        assert_eq!(tr.settles(&tr.e, 1.0), Some(3.0));
        assert_eq!(tr.settles(&tr.e, 10.0), Some(0.0));
        assert_eq!(tr.settles(&tr.e, 0.1), None);
        // Trapezoids over [0, 2]: (5 + 0.5)/2 + (0.5 + 2)/2.
        assert_eq!(tr.integral(&tr.e, 0.0, 2.0), 4.0);
        assert_eq!(tr.at(&tr.e, 1.5), Some(2.0));
        assert_eq!(tr.at(&tr.e, 5.0), None);
        assert_eq!(tr.max_from(&tr.e, 1.0), 2.0);
    }
}
