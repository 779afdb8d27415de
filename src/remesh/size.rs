//! The mesh size δ(x) of compound remeshing, with Gmsh's semantics: a discrete
//! surface without sizes gets 0.1 × the model's bounding-box diagonal, or the
//! background field (`Background Field = n;`, MathEval) where there is one;
//! the value is clamped to [Mesh.MeshSizeMin, Mesh.MeshSizeMax] and multiplied
//! by Mesh.MeshSizeFactor. Every size field sits behind `SizeField`, so the
//! curvature and vessel-radius fields plug in later.

use crate::diag::{Error, Result};
use crate::geo::matheval::MathEval;
use crate::mesh::weld::bbox_diagonal;
use crate::model::{FieldValue, Model, Point};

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

/// A MathEval background field, clamped and scaled.
pub struct Expression {
    pub f: MathEval,
    pub limits: SizeLimits,
    /// Used where the expression is not a positive finite number.
    pub fallback: f64,
}

impl SizeField for Expression {
    fn size(&self, p: Point) -> f64 {
        let v = self.f.eval(p);
        if v.is_finite() && v > 0.0 {
            self.limits.apply(v)
        } else {
            self.fallback
        }
    }
    fn raw(&self, p: Point) -> f64 {
        self.f.eval(p)
    }
}

/// The size field of a model: the background field if any, else the default.
pub fn for_model(model: &Model) -> Result<Box<dyn SizeField>> {
    let limits = SizeLimits::from_model(model);
    let diag = bbox_diagonal(model.nodes.iter());
    let default = limits.apply(0.1 * diag);
    if !(default.is_finite() && default > 0.0) {
        return Err(Error::other(format!(
            "the mesh size is {default} (0.1 x diagonal {diag}, clamped and scaled): check Mesh.MeshSizeMin/Max/Factor"
        )));
    }
    if let Some(tag) = model.background_field {
        let field = &model.fields[&tag];
        if let Some(FieldValue::Str(f)) = field.options.get("F") {
            let f = MathEval::compile(f)
                .map_err(|e| Error::other(format!("Field[{tag}].F: {}", e.message())))?;
            return Ok(Box::new(Expression {
                f,
                limits,
                fallback: default,
            }));
        }
        return Err(Error::other(format!("Field[{tag}] has no F expression"))
            .with_hint(format!("set Field[{tag}].F = \"...\";")));
    }
    Ok(Box::new(Uniform(default)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::OptValue;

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
    fn background_math_eval_field() {
        let mut m = Model::new();
        m.nodes = vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]];
        let mut field = crate::model::Field {
            tag: 1,
            kind: "MathEval".into(),
            options: Default::default(),
        };
        field
            .options
            .insert("F".into(), FieldValue::Str("0.1 + x / 10".into()));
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
