//! The [`Checker`]: converts raw values to checked ones, collecting every
//! problem with its key path and position.

use crate::control::tracking::Gains;
use crate::model::unicycle::Pose;
use crate::scenario::Problem;
use crate::scenario::expr::Expr;
use crate::scenario::raw::{Real, SReal, SReals};
use std::ops::Range;
use toml::Spanned;

/// How far from a whole multiple `x` may be, relative to `x`, and still count
/// as one (see [`Checker::multiple`]).
const MULTIPLE_TOLERANCE: f64 = 1e-9;

/// What a number must satisfy.
#[derive(Clone, Copy)]
pub(super) enum Rule {
    Finite,
    Positive,
    NonNegative,
    /// In `[0, 1)`.
    Probability,
}

/// The key path of the element at 0-based `index` of the array `key`:
/// `key[index + 1]`, as key paths count array elements from 1.
pub(super) fn item(key: &str, index: usize) -> String {
    format!("{key}[{}]", index + 1)
}

/// Collects problems while converting raw values.
pub(super) struct Checker<'a> {
    /// The scenario text, for the positions of problems.
    pub text: &'a str,
    /// Every problem found so far, in the order found.
    pub problems: Vec<Problem>,
    /// Every warning so far (a valid value with a consequence worth naming, such
    /// as a cap the wheels cannot reach), in the order found.
    pub warnings: Vec<String>,
}

impl<'a> Checker<'a> {
    /// A checker of `text` that has found nothing yet.
    pub fn new(text: &'a str) -> Self {
        Self {
            text,
            problems: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// 1-based line and column of a byte offset.
    pub fn location(&self, offset: usize) -> (usize, usize) {
        let before = &self.text[..offset.min(self.text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, column)
    }

    /// Records a problem at `key`, located at the start of `span` if given.
    pub fn push(
        &mut self,
        key: impl Into<String>,
        span: Option<Range<usize>>,
        reason: impl Into<String>,
    ) {
        let location = span.map(|s| self.location(s.start));
        self.problems.push(Problem {
            key: key.into(),
            location,
            reason: reason.into(),
        });
    }

    /// Parses an expression; `t` only where `allow_t`. A constant must be finite.
    pub fn expression(&mut self, key: &str, value: &SReal, allow_t: bool) -> Option<Expr> {
        let expr = match value.get_ref() {
            Real::Number(x) => Expr::number(*x),
            Real::Expression(source) => match Expr::parse(source, allow_t) {
                Ok(e) => e,
                Err(e) => {
                    self.push(
                        key,
                        Some(value.span()),
                        format!("cannot read expression {source:?}: {e}"),
                    );
                    return None;
                }
            },
        };
        match expr.constant() {
            Some(x) if !x.is_finite() => {
                self.push(
                    key,
                    Some(value.span()),
                    format!("{x} is not a finite number"),
                );
                None
            }
            _ => Some(expr),
        }
    }

    /// A constant real number that satisfies `rule`.
    pub fn real(&mut self, key: &str, value: &SReal, rule: Rule) -> Option<f64> {
        let x = self.expression(key, value, false)?.constant()?;
        let reason = match rule {
            Rule::Finite => None,
            Rule::Positive => (x <= 0.0).then(|| format!("must be positive, found {x}")),
            Rule::NonNegative => (x < 0.0).then(|| format!("must not be negative, found {x}")),
            Rule::Probability => (!(0.0..1.0).contains(&x))
                .then(|| format!("must be at least 0 and less than 1, found {x}")),
        };
        match reason {
            Some(reason) => {
                self.push(key, Some(value.span()), reason);
                None
            }
            None => Some(x),
        }
    }

    /// An optional real with a default.
    pub fn real_or(
        &mut self,
        key: &str,
        value: Option<&SReal>,
        rule: Rule,
        default: f64,
    ) -> Option<f64> {
        value.map_or(Some(default), |v| self.real(key, v, rule))
    }

    /// An array of reals whose length is one of `lengths`.
    pub fn reals(
        &mut self,
        key: &str,
        value: &SReals,
        rule: Rule,
        lengths: &[usize],
    ) -> Option<Vec<f64>> {
        let items = value.get_ref();
        if !lengths.contains(&items.len()) {
            let wanted: Vec<String> = lengths.iter().map(|n| n.to_string()).collect();
            self.push(
                key,
                Some(value.span()),
                format!(
                    "expected {} numbers, found {}",
                    wanted.join(" or "),
                    items.len()
                ),
            );
            return None;
        }
        let values: Vec<Option<f64>> = items
            .iter()
            .enumerate()
            .map(|(i, v)| self.real(&item(key, i), v, rule))
            .collect();
        values.into_iter().collect()
    }

    /// An array of exactly `N` reals.
    pub fn array<const N: usize>(
        &mut self,
        key: &str,
        value: &SReals,
        rule: Rule,
    ) -> Option<[f64; N]> {
        self.reals(key, value, rule, &[N])?.try_into().ok()
    }

    /// A pose `[x, y, θ]` (m, m, rad).
    pub fn pose(&mut self, key: &str, value: &SReals) -> Option<Pose> {
        self.array::<3>(key, value, Rule::Finite)
            .map(|[x, y, th]| Pose::new(x, y, th))
    }

    /// Tracking gains `[k1, k2, k3]`, each positive.
    pub fn gains(&mut self, key: &str, value: &SReals) -> Option<Gains> {
        self.array::<3>(key, value, Rule::Positive)
            .map(|[k1, k2, k3]| Gains { k1, k2, k3 })
    }

    /// An integer in `min..=max`.
    pub fn integer(&mut self, key: &str, value: &Spanned<i64>, min: i64, max: i64) -> Option<i64> {
        let k = *value.get_ref();
        let reason = if k < min {
            format!("must be at least {min}, found {k}")
        } else if k > max {
            format!("must be at most {max}, found {k}")
        } else {
            return Some(k);
        };
        self.push(key, Some(value.span()), reason);
        None
    }

    /// Checks that `x` is a whole multiple of `y`: with `m = round(x/y)`, `m ≥ 1`
    /// and `|x − m·y| ≤ 1e−9·x` ([`MULTIPLE_TOLERANCE`]).
    pub fn multiple(&mut self, key: &str, span: Range<usize>, x: f64, y: f64, of: &str) {
        let m = (x / y).round();
        if !(m >= 1.0 && (x - m * y).abs() <= MULTIPLE_TOLERANCE * x) {
            self.push(
                key,
                Some(span),
                format!("{x} is not a whole multiple of {of} = {y}"),
            );
        }
    }
}
