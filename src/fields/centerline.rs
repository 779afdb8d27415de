//! The `Centerline` field (Gmsh 2.x): the size 2πr / nbPoints, where r is the
//! vessel radius at the nearest point of the centerlines, so that a
//! circumference gets about nbPoints edges whatever the vessel's calibre.

use crate::diag::{Error, Result};
use crate::mesh::centerline::CenterlineIndex;
use crate::model::{FieldValue, Model, Point, Tag};

/// The options of the Centerline field, Gmsh 2.16's then harmesh's own,
/// with their defaults and what they do.
pub const OPTIONS: &[(&str, &str, &str)] = &[
    (
        "FileName",
        "",
        "the centerlines (VTK lines or MSH line elements); none: computed from the surface",
    ),
    (
        "nbPoints",
        "25",
        "edges around a circumference: the size is 2 pi r / nbPoints",
    ),
    ("reMesh", "0", "1: remesh the wall with this size"),
    (
        "closeVolume",
        "0",
        "1: a cap on every open end, groups wall/inlet/outlets and the lumen volume",
    ),
    (
        "extrudeWall",
        "0",
        "1: prisms outward from the wall (groups outerWall, wallVolume, inletRing, outletRings)",
    ),
    ("nbElemLayer", "3", "layers of the outward wall"),
    (
        "hLayer",
        "0.3",
        "thickness of the outward wall, x the radius",
    ),
    ("nbElemSecondLayer", "0", "layers of a second outward wall"),
    (
        "hSecondLayer",
        "0.3",
        "its thickness, x the radius plus the first wall",
    ),
    (
        "cutMesh",
        "0",
        "accepted; the remesher splits the wall into charts itself",
    ),
    (
        "LumenLayers",
        "0",
        "harmesh: prism layers inward from the wall, tetrahedra in the core",
    ),
    (
        "LumenLayerThickness",
        "0.1",
        "harmesh: their total thickness, x the radius",
    ),
    (
        "LumenLayerRatio",
        "1.2",
        "harmesh: each layer this much thicker than the one nearer the wall",
    ),
    (
        "FlowExtension",
        "0",
        "harmesh: straight tubes of this many radii added at every open end",
    ),
];

/// A numeric option of Centerline field `tag`, or its default (`OPTIONS`).
pub fn num(model: &Model, tag: Tag, name: &str) -> f64 {
    match model.fields.get(&tag).and_then(|f| f.options.get(name)) {
        Some(FieldValue::Num(x)) => *x,
        _ => super::default_num(OPTIONS, name),
    }
}

pub struct CenterlineSize {
    index: CenterlineIndex,
    nb_points: f64,
}

impl CenterlineSize {
    pub fn new(model: &Model, tag: Tag) -> Result<Self> {
        let index = crate::vessel::index_for(model, tag)?;
        let nb_points = num(model, tag, "nbPoints");
        if !(nb_points.is_finite() && nb_points >= 3.0) {
            return Err(Error::other(format!(
                "Field[{tag}].nbPoints = {nb_points}: a circumference needs at least 3 points"
            )));
        }
        Ok(CenterlineSize { index, nb_points })
    }

    /// The size at `p` from the vessel radius r there: 2πr / nbPoints.
    pub fn size_for_radius(&self, r: f64) -> f64 {
        2.0 * std::f64::consts::PI * r / self.nb_points
    }
}

impl super::Field for CenterlineSize {
    fn value(&self, p: Point) -> f64 {
        self.size_for_radius(self.index.nearest(p).radius)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_numeric_option_has_a_default_and_a_set_value_wins() {
        let mut m = Model::new();
        m.fields.insert(
            1,
            crate::model::Field {
                tag: 1,
                kind: "Centerline".into(),
                options: Default::default(),
            },
        );
        for (name, default, _) in OPTIONS.iter().filter(|o| o.0 != "FileName") {
            assert_eq!(num(&m, 1, name), default.parse::<f64>().unwrap(), "{name}");
        }
        m.fields[0]
            .options
            .insert("nbPoints".into(), FieldValue::Num(12.0));
        assert_eq!(num(&m, 1, "nbPoints"), 12.0);
    }
}
