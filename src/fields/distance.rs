//! Gmsh's `Distance` field: the distance from the point to the nearest of
//! some points, curves and surfaces of the model. The distance is exact
//! (to the curves' segments and the surfaces' triangles, by
//! `mesh::nearest`), where Gmsh measures it to `Sampling` points per curve
//! or surface, which comes out a little larger between them.

use super::{Field, FieldOption, Options};
use crate::diag::{Error, Result};
use crate::mesh::nearest::{NearestTree, Primitive};
use crate::model::{Model, Point, Tag};

pub const OPTIONS: &[FieldOption] = &[
    (
        "PointsList",
        "",
        "the points (Point(n) = {x, y, z};) to measure from",
    ),
    (
        "CurvesList",
        "",
        "the curves (of CreateTopology, or a Compound Line) to measure from",
    ),
    (
        "SurfacesList",
        "",
        "the surfaces (discrete, or a compound over them) to measure from",
    ),
    (
        "Sampling",
        "20",
        "accepted; the distance is exact, not to sample points",
    ),
];

struct Distance(NearestTree);

impl Field for Distance {
    fn value(&self, p: Point) -> f64 {
        self.0.nearest(p).map_or(super::MAX_LC, |h| h.distance)
    }
}

/// The curves a curve tag stands for: itself, or a compound line's curves.
fn curves_of(model: &Model, tag: Tag) -> Option<Vec<Tag>> {
    if model.curves.contains_key(&tag) {
        return Some(vec![tag]);
    }
    model
        .compound_curves
        .get(&tag)
        .map(|c| c.iter().map(|t| t.abs()).collect())
}

/// The discrete surfaces a surface tag stands for: itself, or a compound's members.
fn surfaces_of(model: &Model, tag: Tag) -> Option<Vec<Tag>> {
    if model.surfaces.contains_key(&tag) {
        return Some(vec![tag]);
    }
    model.compounds.get(&tag).map(|c| c.members.clone())
}

pub(super) fn build(model: &Model, o: &Options) -> Result<Box<dyn Field>> {
    let missing = |what: &str, t: Tag, hint: &str| {
        Error::other(format!(
            "Field[{}] (Distance): {what} {t} does not exist",
            o.tag
        ))
        .with_hint(hint.to_string())
    };
    let mut nodes: Vec<Point> = Vec::new();
    let mut prims = Vec::new();
    for t in o.tags("PointsList")? {
        let p = model
            .points
            .get(&t)
            .ok_or_else(|| missing("Point", t, "define it with Point(n) = {x, y, z};"))?;
        prims.push(Primitive::Point(nodes.len() as u32));
        nodes.push(*p);
    }
    // the curves and surfaces index the model's node pool, appended once
    let base = nodes.len() as u32;
    let mut uses_pool = false;
    for t in o.tags("CurvesList")? {
        let curves = curves_of(model, t).ok_or_else(|| {
            missing(
                "Curve",
                t,
                "curves come from CreateTopology; `harmesh stats` lists them",
            )
        })?;
        for c in curves {
            let c = &model.curves[&c];
            uses_pool = true;
            let n = c.nodes.len();
            if n == 1 {
                prims.push(Primitive::Point(base + c.nodes[0]));
            }
            let segments = if c.closed { n } else { n.saturating_sub(1) };
            for i in 0..segments {
                let (a, b) = (c.nodes[i], c.nodes[(i + 1) % n]);
                prims.push(Primitive::Segment([base + a, base + b]));
            }
        }
    }
    for t in o.tags("SurfacesList")? {
        let surfaces = surfaces_of(model, t).ok_or_else(|| {
            missing(
                "Surface",
                t,
                "list discrete surfaces (of Merge or CreateTopology) or a compound over them",
            )
        })?;
        for s in surfaces {
            uses_pool = true;
            for tri in &model.surfaces[&s].triangles {
                prims.push(Primitive::Triangle(tri.map(|v| base + v)));
            }
        }
    }
    if uses_pool {
        nodes.extend_from_slice(&model.nodes);
    }
    Ok(Box::new(Distance(NearestTree::new(nodes, prims))))
}
