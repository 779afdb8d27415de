//! The mesh size δ(x) of compound remeshing, with Gmsh's semantics: a discrete
//! surface without sizes gets 0.1 × the model's bounding-box diagonal, or the
//! background field (`Background Field = n;`, `fields`) where there is one;
//! the value is clamped to [Mesh.MeshSizeMin, Mesh.MeshSizeMax] and multiplied
//! by Mesh.MeshSizeFactor. Every size field sits behind `SizeField`, so the
//! curvature and vessel-radius fields plug in later.

pub(crate) mod adapted;
pub(crate) mod fidelity;
pub(crate) mod thickness;

use crate::diag::{Error, Result};
use crate::fields::Context;
use crate::mesh::weld::bbox_diagonal;
use crate::model::{Model, Point, Tag};
use crate::remesh::params::BARE_FILE_TRIANGLES;
use crate::remesh::params::GMSH_DEFAULT_SIZE;

pub trait SizeField: Sync {
    /// δ at a point of the surface (positive, finite).
    fn size(&self, p: Point) -> f64;
    /// The size when it is the same everywhere (for messages and reports).
    fn uniform(&self) -> Option<f64> {
        None
    }
    /// The field's own value at a point before any fallback (a background
    /// field may be undefined or not positive there; `size` then falls back).
    fn raw(&self, p: Point) -> f64 {
        self.size(p)
    }
}

/// Clamping and factor applied to a raw size, as in Gmsh.
#[derive(Debug, Clone, Copy)]
pub struct SizeLimits {
    pub min: f64,
    pub max: f64,
    pub factor: f64,
}

impl SizeLimits {
    pub fn from_model(model: &Model) -> Self {
        SizeLimits {
            min: model.options.num("Mesh.MeshSizeMin"),
            max: model.options.num("Mesh.MeshSizeMax"),
            factor: model.options.num("Mesh.MeshSizeFactor"),
        }
    }
    pub fn apply(&self, raw: f64) -> f64 {
        raw.min(self.max).max(self.min) * self.factor
    }
}

/// The same size everywhere.
pub struct Uniform(pub f64);

impl SizeField for Uniform {
    fn size(&self, _: Point) -> f64 {
        self.0
    }
    fn uniform(&self) -> Option<f64> {
        Some(self.0)
    }
}

/// A background field (`fields`), clamped and scaled.
pub struct Background {
    pub field: Box<dyn crate::fields::Field>,
    pub limits: SizeLimits,
    /// Used where the field is not a positive finite number.
    pub fallback: f64,
}

impl SizeField for Background {
    fn size(&self, p: Point) -> f64 {
        let v = self.field.value(p);
        if v.is_finite() && v > 0.0 {
            self.limits.apply(v)
        } else {
            self.fallback
        }
    }
    fn raw(&self, p: Point) -> f64 {
        self.field.value(p)
    }
}

/// The size field of a model: the background field if any, else the default,
/// for no entity in particular (size checks, estimates).
pub fn for_model(model: &Model) -> Result<Box<dyn SizeField>> {
    for_context(model, &Context::Anywhere)
}

/// The size field on the surfaces `tags` (a compound and its members).
pub fn for_surfaces(model: &Model, tags: &[Tag]) -> Result<Box<dyn SizeField>> {
    for_context(model, &Context::Surfaces(tags.to_vec()))
}

/// The size field for meshing in `context` (a `Restrict` field applies on
/// some entities only).
pub fn for_context(model: &Model, context: &Context) -> Result<Box<dyn SizeField>> {
    let limits = SizeLimits::from_model(model);
    let diag = bbox_diagonal(model.nodes.iter());
    let raw = model.default_size.unwrap_or(GMSH_DEFAULT_SIZE * diag);
    let default = limits.apply(raw);
    if !(default.is_finite() && default > 0.0) {
        return Err(Error::other(format!(
            "the mesh size is {default} ({raw} before Mesh.MeshSizeMin/Max/Factor): check them"
        )));
    }
    if let Some(tag) = model.background_field {
        return Ok(Box::new(Background {
            field: crate::fields::build(model, tag, context)?,
            limits,
            fallback: default,
        }));
    }
    Ok(Box::new(Uniform(default)))
}

pub use crate::log::short;

/// The default size of a bare mesh file: the size of about
/// `BARE_FILE_TRIANGLES` equilateral triangles over the surfaces' area, but
/// never finer than the input's own median edge (a coarse input is not
/// refined for no reason).
pub fn bare_file_size(model: &Model) -> f64 {
    use crate::mesh::vec3::{cross, norm, sub};
    let mut area = 0.0;
    let mut edges = Vec::new();
    for s in model.surfaces.values() {
        for t in &s.triangles {
            let [a, b, c] = t.map(|v| model.nodes[v as usize]);
            area += 0.5 * norm(cross(sub(b, a), sub(c, a)));
            edges.push(norm(sub(b, a)));
        }
    }
    let by_count = (area / (0.433_012_701_892_219_3 * BARE_FILE_TRIANGLES)).sqrt();
    if edges.is_empty() {
        return by_count;
    }
    let mid = edges.len() / 2;
    let (_, median, _) = edges.select_nth_unstable_by(mid, f64::total_cmp);
    by_count.max(*median)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::OptValue;

    #[test]
    fn sizes_are_shown_with_four_significant_digits() {
        assert_eq!(short(0.011_07), "0.01107");
        assert_eq!(short(4.56789), "4.568");
        assert_eq!(short(1234.5), "1234");
        assert_eq!(short(2.5e-9), "2.500e-9");
    }

    #[test]
    fn gmsh_default_size_clamped_and_scaled() {
        let mut m = Model::new();
        m.nodes = vec![[0.0, 0.0, 0.0], [3.0, 4.0, 0.0]]; // diagonal 5
        assert!((for_model(&m).unwrap().size([0.0; 3]) - 0.5).abs() < 1e-15);
        m.options
            .set("Mesh.CharacteristicLengthFactor", OptValue::Num(0.1))
            .unwrap();
        assert!((for_model(&m).unwrap().size([0.0; 3]) - 0.05).abs() < 1e-15);
        m.options
            .set("Mesh.MeshSizeMax", OptValue::Num(0.2))
            .unwrap();
        assert!((for_model(&m).unwrap().size([0.0; 3]) - 0.02).abs() < 1e-15);
        m.options
            .set("Mesh.MeshSizeMin", OptValue::Num(1.0))
            .unwrap();
        assert!((for_model(&m).unwrap().size([0.0; 3]) - 0.1).abs() < 1e-15);
    }

    #[test]
    fn the_papers_skull_setting_gives_about_0_011() {
        // diagonal 1.107 and factor 0.1: 0.1 * 1.107 * 0.1
        let mut m = Model::new();
        m.nodes = vec![[0.0, 0.0, 0.0], [1.107, 0.0, 0.0]];
        m.options
            .set("Mesh.MeshSizeFactor", OptValue::Num(0.1))
            .unwrap();
        assert!((for_model(&m).unwrap().size([0.0; 3]) - 0.01107).abs() < 1e-12);
    }

    #[test]
    fn a_bare_file_is_remeshed_to_about_50k_triangles_but_never_finer_than_its_edges() {
        let sphere = crate::mesh::shapes::icosphere(1.0, 6); // 81,920 triangles, edges ~0.02
        let mut m = Model::new();
        m.nodes = sphere.nodes;
        m.surfaces.insert(
            1,
            crate::model::DiscreteSurface {
                tag: 1,
                triangles: sphere.triangles.clone(),
                source: "s.stl".into(),
                solid_name: String::new(),
                clean_report: Default::default(),
            },
        );
        let d = bare_file_size(&m);
        let area = 4.0 * std::f64::consts::PI;
        let count = area / (0.433_012_701_892_219_3 * d * d);
        assert!((count - 50_000.0).abs() < 2_000.0, "{count} at {d}");
        // a coarse input (1,280 triangles): its own edges
        let coarse = crate::mesh::shapes::icosphere(1.0, 3);
        m.nodes = coarse.nodes;
        m.surfaces[0].triangles = coarse.triangles;
        let d = bare_file_size(&m);
        let mut edges: Vec<f64> = m.surfaces[0]
            .triangles
            .iter()
            .map(|t| {
                crate::mesh::vec3::norm(crate::mesh::vec3::sub(
                    m.nodes[t[1] as usize],
                    m.nodes[t[0] as usize],
                ))
            })
            .collect();
        edges.sort_by(f64::total_cmp);
        assert_eq!(d, edges[edges.len() / 2]);
        m.default_size = Some(d);
        assert!((for_model(&m).unwrap().size([0.0; 3]) - d).abs() < 1e-15);
    }

    #[test]
    fn background_math_eval_field() {
        let mut m = Model::new();
        m.nodes = vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]];
        let mut field = crate::model::Field {
            tag: 1,
            kind: "MathEval".into(),
            options: Default::default(),
        };
        field.options.insert(
            "F".into(),
            crate::model::FieldValue::Str("0.1 + x / 10".into()),
        );
        m.fields.insert(1, field);
        m.background_field = Some(1);
        let s = for_model(&m).unwrap();
        assert!((s.size([5.0, 0.0, 0.0]) - 0.6).abs() < 1e-15);
        m.options
            .set("Mesh.MeshSizeMax", OptValue::Num(0.5))
            .unwrap();
        assert!((for_model(&m).unwrap().size([9.0, 0.0, 0.0]) - 0.5).abs() < 1e-15);
    }
}
