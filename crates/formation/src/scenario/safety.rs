//! What `formation check` says of the safety filter (docs/scenario-format.md
//! §3, `[safety]`): what it keeps, the margins it derives, and what it senses.

use super::Scenario;
use super::bodies::number;
use std::fmt::Write as _;

impl Scenario {
    /// The lines `formation check` prints of `[safety]`, each ending in a
    /// newline; nothing without the section.
    ///
    /// ```
    /// use formation::scenario::presets;
    /// let s = presets::find("formation-swap").unwrap().scenario().unwrap();
    /// let report = s.safety_report();
    /// assert!(report.starts_with("  safety: centres at least 0.3 m apart"), "{report}");
    /// ```
    pub fn safety_report(&self) -> String {
        let mut o = String::new();
        let (Some(spec), Some(f)) = (&self.safety, self.safety_filter()) else {
            return o;
        };
        let _ = writeln!(
            o,
            "  safety: centres at least {} m apart, {} m off obstacles and walls; barrier filter on points {} m ahead, gamma = {}",
            number(spec.distance),
            number(0.5 * spec.distance),
            number(spec.lookahead),
            number(spec.gamma)
        );
        let _ = writeln!(
            o,
            "    commands held {} s: drift {} m a period, look-ahead points kept {} m apart and {} m off obstacles and walls",
            number(f.period()),
            number(f.drift()),
            number(f.pair_distance()),
            number(f.clearance())
        );
        let sensing = match spec.sensing_radius {
            Some(r) => format!("robots and obstacles within {} m", number(r)),
            None => "every robot and obstacle".to_owned(),
        };
        let arena = match spec.boundary {
            Some([x0, x1, y0, y1]) => format!(
                ", arena [{}, {}] × [{}, {}] m",
                number(x0),
                number(x1),
                number(y0),
                number(y1)
            ),
            None => String::new(),
        };
        let _ = writeln!(
            o,
            "    senses {sensing}; {} obstacle{}{arena}",
            spec.obstacles.len(),
            if spec.obstacles.len() == 1 { "" } else { "s" }
        );
        o
    }
}
