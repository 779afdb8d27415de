//! Gmsh's `Threshold` field: `SizeMin` where the input field (a distance,
//! usually) is below `DistMin`, `SizeMax` above `DistMax`, and between them
//! a linear ramp (or a sigmoid with `Sigmoid = 1`); `StopAtDistMax = 1`
//! makes it "no size" (`MAX_LC`) from `DistMax` on, for a `Min` with others.

use super::{Builder, Field, FieldOption, Options, MAX_LC};
use crate::diag::{Error, Result};
use crate::mesh::vec3::Point;

pub const OPTIONS: &[FieldOption] = &[
    (
        "InField",
        "0",
        "the field the thresholds apply to (a Distance)",
    ),
    ("SizeMin", "0.1", "the size where InField < DistMin"),
    ("SizeMax", "1", "the size where InField > DistMax"),
    ("DistMin", "1", "the value of InField where the ramp starts"),
    ("DistMax", "10", "where it ends"),
    ("Sigmoid", "0", "1: a sigmoid ramp instead of a linear one"),
    (
        "StopAtDistMax",
        "0",
        "1: no size (1e22) where InField >= DistMax",
    ),
];

struct Threshold {
    input: Box<dyn Field>,
    size_min: f64,
    size_max: f64,
    dist_min: f64,
    dist_max: f64,
    sigmoid: bool,
    stop_at_dist_max: bool,
}

pub(super) fn build(b: &mut Builder, o: &Options) -> Result<Box<dyn Field>> {
    let input_tag = o.num("InField");
    if !o.is_set("InField") {
        return Err(
            Error::other(format!("Field[{}] (Threshold) has no InField", o.tag)).with_hint(
                format!("set Field[{}].InField = n; with n a Distance field", o.tag),
            ),
        );
    }
    let input = b.field(input_tag as i32, Some(o.tag))?;
    Ok(Box::new(Threshold {
        input,
        size_min: o.num("SizeMin"),
        size_max: o.num("SizeMax"),
        dist_min: o.num("DistMin"),
        dist_max: o.num("DistMax"),
        sigmoid: o.num("Sigmoid") != 0.0,
        stop_at_dist_max: o.num("StopAtDistMax") != 0.0,
    }))
}

impl Field for Threshold {
    fn value(&self, p: Point) -> f64 {
        let d = self.input.value(p);
        if self.stop_at_dist_max && d >= self.dist_max {
            return MAX_LC;
        }
        // clamped to [0, 1]; NaN (DistMin = DistMax = d) stays NaN, as in Gmsh
        let r = (d - self.dist_min) / (self.dist_max - self.dist_min);
        let r = r.clamp(0.0, 1.0);
        let s = if self.sigmoid {
            let e = (12.0 * r - 6.0).exp();
            e / (1.0 + e)
        } else {
            r
        };
        self.size_min * (1.0 - s) + self.size_max * s
    }
}
