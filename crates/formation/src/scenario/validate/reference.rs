//! `[reference]`: the virtual reference robot's initial pose and its velocity
//! profiles `v_r(t)`, `ω_r(t)` (docs/scenario-format.md §3).

use super::checker::Checker;
use crate::scenario::ReferenceSpec;
use crate::scenario::raw::RawReference;

/// The reference robot; `None` if any of its keys is invalid.
pub(super) fn reference(c: &mut Checker, raw: &RawReference) -> Option<ReferenceSpec> {
    let pose = c.pose("reference.pose", &raw.pose);
    let v = c.expression("reference.v", &raw.v, true);
    let omega = c.expression("reference.omega", &raw.omega, true);
    Some(ReferenceSpec {
        pose: pose?,
        v: v?,
        omega: omega?,
    })
}
