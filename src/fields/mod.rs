//! Size fields as Gmsh defines them (`Field[n] = Type; Field[n].Option = ...;`):
//! each field is a function of the point, built once from its options and the
//! model; `Background Field = n;` makes one of them the mesh size
//! (`remesh::size`, which clamps it to Mesh.MeshSizeMin/Max and scales it).
//!
//! - `MathEval`: an expression in x, y, z (`geo::matheval`).
//! - `Centerline`: 2πr / nbPoints, r the vessel radius at the nearest point of
//!   the vessel's centerlines (`vessel::centerline`).

pub mod centerline;

use crate::diag::{Error, Result};
use crate::geo::matheval::MathEval;
use crate::model::{FieldValue, Model, Point, Tag};

/// A field's value at a point: a length, or any number for a field that
/// only feeds another; not necessarily positive or finite.
pub trait Field: Sync + Send {
    fn value(&self, p: Point) -> f64;
}

/// An option of a field type: name, default, what it does.
pub type FieldOption = (&'static str, &'static str, &'static str);

const MATH_EVAL: &[FieldOption] = &[("F", "", "the size as an expression in x, y, z")];

/// The field types harmesh knows, with their options.
pub const KNOWN: &[(&str, &[FieldOption])] =
    &[("MathEval", MATH_EVAL), ("Centerline", centerline::OPTIONS)];

/// The option names of a field type, if harmesh knows the type.
pub fn options_of(kind: &str) -> Option<Vec<&'static str>> {
    KNOWN
        .iter()
        .find(|(k, _)| *k == kind)
        .map(|(_, o)| o.iter().map(|o| o.0).collect())
}

/// The field types and their options, for `--list-options`.
pub fn describe_all() -> String {
    let mut s = String::new();
    for (kind, options) in KNOWN {
        for (name, default, help) in options.iter() {
            s.push_str(&format!(
                "Field[n] = {kind}; Field[n].{name:<22} {default:>6}  {help}\n"
            ));
        }
    }
    s
}

struct Expression(MathEval);

impl Field for Expression {
    fn value(&self, p: Point) -> f64 {
        self.0.eval(p)
    }
}

/// Build field `tag` of the model.
pub fn build(model: &Model, tag: Tag) -> Result<Box<dyn Field>> {
    let field = model
        .fields
        .get(&tag)
        .ok_or_else(|| Error::other(format!("Field[{tag}] is not defined")))?;
    match field.kind.as_str() {
        "MathEval" => match field.options.get("F") {
            Some(FieldValue::Str(f)) => {
                let f = MathEval::compile(f)
                    .map_err(|e| Error::other(format!("Field[{tag}].F: {}", e.message())))?;
                Ok(Box::new(Expression(f)))
            }
            _ => Err(Error::other(format!("Field[{tag}] has no F expression"))
                .with_hint(format!("set Field[{tag}].F = \"...\";"))),
        },
        "Centerline" => Ok(Box::new(centerline::CenterlineSize::new(model, tag)?)),
        other => Err(Error::other(format!(
            "Field[{tag}]: type '{other}' is not supported"
        ))),
    }
}
