//! Gmsh's `MathEval` field: an expression in x, y, z (`geo::matheval`), in
//! which `F<n>` is the value of field n at the same point.

use super::{Builder, Field, Options};
use crate::diag::{Error, Result};
use crate::geo::matheval::MathEval;
use crate::model::{Point, Tag};

struct Expression {
    f: MathEval,
    /// The fields `F<n>` refers to, in the order of `f.fields()`.
    inputs: Vec<(Tag, Box<dyn Field>)>,
}

pub(super) fn build(b: &mut Builder, o: &Options) -> Result<Box<dyn Field>> {
    let Some(source) = o.string("F") else {
        return Err(
            Error::other(format!("Field[{}] has no F expression", o.tag))
                .with_hint(format!("set Field[{}].F = \"...\";", o.tag)),
        );
    };
    let f = MathEval::compile(source)
        .map_err(|e| Error::other(format!("Field[{}].F: {}", o.tag, e.message())))?;
    let mut inputs = Vec::new();
    for &n in f.fields() {
        inputs.push((n, b.field(n, Some(o.tag))?));
    }
    Ok(Box::new(Expression { f, inputs }))
}

impl Field for Expression {
    fn value(&self, p: Point) -> f64 {
        if self.inputs.is_empty() {
            return self.f.eval(p);
        }
        let values: Vec<(Tag, f64)> = self
            .inputs
            .iter()
            .map(|(n, field)| (*n, field.value(p)))
            .collect();
        self.f.eval_with(p, &|n| {
            values.iter().find(|v| v.0 == n).map_or(f64::NAN, |v| v.1)
        })
    }
}
