//! Which keys of a `[swarm]` apply: those of its shape, its topology, who
//! hears the leader and its initial poses; a key given where it does not apply,
//! or missing where it is required, is a problem (docs/scenario-format.md §3).

use super::super::checker::Checker;
use crate::model::unicycle::Pose;
use crate::scenario::Mode;
use crate::scenario::raw::*;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// The section, what it is placed against, and the choices that decide which
/// keys apply.
pub(super) struct Section<'a> {
    /// The section as written.
    pub raw: &'a RawSwarm,
    /// The directory its CSV tables are read from.
    pub base: &'a Path,
    /// The leader's initial pose, if valid.
    pub leader: Option<Pose>,
    /// The section's header, where a missing key is reported.
    pub span: Range<usize>,
    /// `shape`.
    pub shape: ShapeName,
    /// `topology`, if given.
    pub links: Option<LinksName>,
    /// `hears_leader`, its default filled in.
    pub hears: HearsName,
    /// `initial`, its default filled in.
    pub initial: InitialName,
}

const SHAPES_WITH_SPACING: &str =
    "shape = \"line\", \"wedge\", \"grid\", \"circle\", \"polygon\" or \"random\"";

impl Section<'_> {
    /// `value` if given where it applies. A problem if it is given where it does
    /// not apply (`condition` says where it does), or is missing where it is
    /// `required`.
    fn key<'v, T>(
        &self,
        c: &mut Checker,
        name: &str,
        value: Option<&'v Spanned<T>>,
        applies: bool,
        condition: &str,
        required: bool,
    ) -> Option<&'v Spanned<T>> {
        let key = format!("swarm.{name}");
        match value {
            Some(v) if !applies => {
                c.push(key, Some(v.span()), format!("applies only to {condition}"));
                None
            }
            None if applies && required => {
                c.push(
                    key,
                    Some(self.span.clone()),
                    format!("missing: required with {condition}"),
                );
                None
            }
            v => v,
        }
    }
}

/// The keys that apply, as given (`None` where not given or not applicable).
pub(super) struct Keys<'a> {
    pub spacing: Option<&'a SReal>,
    pub columns: Option<&'a Spanned<i64>>,
    pub sides: Option<&'a Spanned<i64>>,
    pub offsets: Option<&'a Spanned<String>>,
    pub neighbours: Option<&'a Spanned<i64>>,
    pub radius: Option<&'a SReal>,
    pub edges: Option<&'a Spanned<String>>,
    pub weight: Option<&'a SReal>,
    pub leaders: Option<&'a Spanned<i64>>,
    pub leader_weight: Option<&'a SReal>,
    pub jitter: Option<&'a SReals>,
    pub seed: Option<&'a Spanned<i64>>,
    pub poses: Option<&'a Spanned<String>>,
}

/// Which keys apply: a problem for each key given where it does not apply or
/// missing where it is required, and for a missing topology in distributed
/// mode.
pub(super) fn keys<'a>(c: &mut Checker, at: &Section<'a>, mode: Mode) -> Keys<'a> {
    let s = at.raw;
    let is_shape = |name| at.shape == name;
    let is_links = |name| at.links == Some(name);
    let spacing = at.key(
        c,
        "spacing",
        s.spacing.as_ref(),
        !is_shape(ShapeName::Csv),
        SHAPES_WITH_SPACING,
        false,
    );
    let columns = at.key(
        c,
        "columns",
        s.columns.as_ref(),
        is_shape(ShapeName::Grid) || is_links(LinksName::Grid),
        "shape = \"grid\" or topology = \"grid\"",
        false,
    );
    let sides = at.key(
        c,
        "sides",
        s.sides.as_ref(),
        is_shape(ShapeName::Polygon),
        "shape = \"polygon\"",
        true,
    );
    let offsets = at.key(
        c,
        "offsets",
        s.offsets.as_ref(),
        is_shape(ShapeName::Csv),
        "shape = \"csv\"",
        true,
    );
    if at.links.is_none() && mode == Mode::Distributed {
        c.push(
            "swarm.topology",
            Some(at.span.clone()),
            "missing: required in distributed mode (estimator.mode)",
        );
    }
    let neighbours = at.key(
        c,
        "neighbours",
        s.neighbours.as_ref(),
        is_links(LinksName::Nearest),
        "topology = \"nearest\"",
        true,
    );
    let radius = at.key(
        c,
        "radius",
        s.radius.as_ref(),
        is_links(LinksName::Geometric),
        "topology = \"geometric\"",
        true,
    );
    let edges = at.key(
        c,
        "edges",
        s.edges.as_ref(),
        is_links(LinksName::Csv),
        "topology = \"csv\"",
        true,
    );
    let linked = at.links.is_some();
    let with_topology = "a topology (swarm.topology)";
    let weight = at.key(c, "weight", s.weight.as_ref(), linked, with_topology, false);
    at.key(
        c,
        "hears_leader",
        s.hears_leader.as_ref(),
        linked,
        with_topology,
        false,
    );
    let (applies, condition) = match (linked, at.hears) {
        (false, _) => (false, with_topology),
        (true, hears) => (
            hears != HearsName::All,
            "hears_leader = \"first\" or \"nearest\"",
        ),
    };
    let leaders = at.key(c, "leaders", s.leaders.as_ref(), applies, condition, false);
    let leader_weight = at.key(
        c,
        "leader_weight",
        s.leader_weight.as_ref(),
        linked,
        with_topology,
        false,
    );
    let jitter = at.key(
        c,
        "jitter",
        s.jitter.as_ref(),
        at.initial == InitialName::Jitter,
        "initial = \"jitter\"",
        true,
    );
    let seed = at.key(
        c,
        "seed",
        s.seed.as_ref(),
        is_shape(ShapeName::Random) || at.initial == InitialName::Jitter,
        "shape = \"random\" or initial = \"jitter\"",
        false,
    );
    let poses = at.key(
        c,
        "poses",
        s.poses.as_ref(),
        at.initial == InitialName::Csv,
        "initial = \"csv\"",
        true,
    );
    Keys {
        spacing,
        columns,
        sides,
        offsets,
        neighbours,
        radius,
        edges,
        weight,
        leaders,
        leader_weight,
        jitter,
        seed,
        poses,
    }
}
