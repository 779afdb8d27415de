//! The `Centerline` field (Gmsh 2.x): the size 2πr / nbPoints, where r is the
//! vessel radius at the nearest point of the centerlines, so that a
//! circumference gets about nbPoints edges whatever the vessel's calibre.

use crate::diag::{Error, Result};
use crate::model::{FieldValue, Model, Point, Tag};
use crate::vessel::centerline::CenterlineIndex;

/// The options of the Centerline field: Gmsh 2.16's, then harmesh's own.
pub const OPTIONS: &[&str] = &[
    "FileName",
    "nbPoints",
    "nbElemLayer",
    "hLayer",
    "nbElemSecondLayer",
    "hSecondLayer",
    "closeVolume",
    "extrudeWall",
    "reMesh",
    "cutMesh",
    "LumenLayers",
    "LumenLayerThickness",
    "LumenLayerRatio",
    "FlowExtension",
];

/// A numeric option of field `tag`, or its default.
pub fn num(model: &Model, tag: Tag, name: &str, default: f64) -> f64 {
    match model.fields.get(&tag).and_then(|f| f.options.get(name)) {
        Some(FieldValue::Num(x)) => *x,
        _ => default,
    }
}

pub struct CenterlineSize {
    index: CenterlineIndex,
    nb_points: f64,
}

impl CenterlineSize {
    pub fn new(model: &Model, tag: Tag) -> Result<Self> {
        let index = crate::vessel::index_for(model, tag)?;
        let nb_points = num(model, tag, "nbPoints", 25.0);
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
