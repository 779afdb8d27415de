//! Fields over other fields: `Min` and `Max` of a list (Gmsh's way to put
//! several refinements together), and `Restrict`, a field on some entities
//! only and "no size" (`MAX_LC`) elsewhere.

use super::{Builder, Constant, Context, Field, FieldOption, Options, MAX_LC};
use crate::diag::{Error, Result};
use crate::model::{Model, Point, Tag};

pub const MIN_MAX: &[FieldOption] = &[(
    "FieldsList",
    "",
    "the fields to take the least / greatest of",
)];

pub const RESTRICT: &[FieldOption] = &[
    ("InField", "1", "the field used on the entities listed"),
    (
        "PointsList",
        "",
        "accepted; harmesh meshes points and lines with their surfaces",
    ),
    (
        "CurvesList",
        "",
        "accepted; harmesh meshes points and lines with their surfaces",
    ),
    (
        "SurfacesList",
        "",
        "the surfaces (or compounds) where InField applies",
    ),
    (
        "VolumesList",
        "",
        "the volumes whose boundary surfaces it applies on",
    ),
    (
        "IncludeBoundary",
        "1",
        "1: also on the lines bounding those surfaces and the surfaces bounding those volumes",
    ),
];

struct Extremum {
    fields: Vec<Box<dyn Field>>,
    max: bool,
}

impl Field for Extremum {
    fn value(&self, p: Point) -> f64 {
        let values = self.fields.iter().map(|f| f.value(p));
        if self.max {
            values.fold(-MAX_LC, f64::max)
        } else {
            values.fold(MAX_LC, f64::min)
        }
    }
}

pub(super) fn min_max(b: &mut Builder, o: &Options, max: bool) -> Result<Box<dyn Field>> {
    let mut fields = Vec::new();
    for t in o.tags("FieldsList")? {
        fields.push(b.field(t, Some(o.tag))?);
    }
    Ok(Box::new(Extremum { fields, max }))
}

/// Is surface `s` (a discrete surface, a compound or a plane surface) or one
/// of its compounds in `listed`?
fn listed_surface(model: &Model, s: Tag, listed: &[Tag]) -> bool {
    listed.contains(&s)
        || model
            .compounds
            .values()
            .any(|c| listed.contains(&c.tag) && c.members.contains(&s))
}

/// Does a volume of `volumes` have surface `s` on its boundary?
fn bounds_volume(model: &Model, s: Tag, volumes: &[Tag]) -> bool {
    volumes.iter().any(|v| {
        model.volumes.get(v).is_some_and(|loops| {
            loops.iter().any(|l| {
                model.surface_loops.get(l).is_some_and(|surfaces| {
                    surfaces
                        .iter()
                        .any(|&t| listed_surface(model, s, &[t.abs()]) || t.abs() == s)
                })
            })
        })
    })
}

pub(super) fn restrict(b: &mut Builder, o: &Options) -> Result<Box<dyn Field>> {
    let surfaces = o.tags("SurfacesList")?;
    let volumes = o.tags("VolumesList")?;
    let include_boundary = o.num("IncludeBoundary") != 0.0;
    let model = b.model;
    let on = |s: &Tag| {
        listed_surface(model, *s, &surfaces)
            || (include_boundary && bounds_volume(model, *s, &volumes))
    };
    let applies = match b.context {
        Context::Anywhere => true,
        Context::Surfaces(s) => s.iter().any(on),
        Context::BoundaryOf(s) => include_boundary && s.iter().any(on),
    };
    let input = o.num("InField");
    if input.fract() != 0.0 {
        return Err(Error::other(format!(
            "Field[{}].InField = {input} is not a field tag",
            o.tag
        )));
    }
    if applies {
        b.field(input as Tag, Some(o.tag))
    } else {
        Ok(Box::new(Constant(MAX_LC)))
    }
}
