//! MathEval size fields: `Field[n].F = "2*Sin((x+y)/5) + 3"` compiled once and
//! evaluated at points (x, y, z). Same expression syntax as the .geo language;
//! `F<n>` is the value of field n at the point (Gmsh's MathEval over fields).

use std::path::PathBuf;
use std::sync::Arc;

use super::ast::{BinOp, Expr, ExprKind, UnOp};
use super::parser::parse_math_expr;
use crate::diag::{Error, Result, SourceFile};

/// A compiled MathEval expression in the variables x, y, z.
#[derive(Debug, Clone)]
pub struct MathEval {
    expr: Expr,
    fields: Vec<i32>,
}

/// The field a variable names: `F3` is field 3.
fn field_of(v: &str) -> Option<i32> {
    let digits = v.strip_prefix('F')?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

fn collect_fields(e: &Expr, out: &mut Vec<i32>) {
    match &e.kind {
        ExprKind::Var(v) => out.extend(field_of(v)),
        ExprKind::Unary(_, a) => collect_fields(a, out),
        ExprKind::Binary(_, a, b) => {
            collect_fields(a, out);
            collect_fields(b, out);
        }
        ExprKind::Ternary(c, a, b) => {
            collect_fields(c, out);
            collect_fields(a, out);
            collect_fields(b, out);
        }
        ExprKind::Apply { args, .. } => args.iter().for_each(|a| collect_fields(a, out)),
        _ => {}
    }
}

impl MathEval {
    /// Parse and check `f` (only x, y, z, Pi and built-in functions may appear).
    pub fn compile(f: &str) -> Result<MathEval> {
        let file = Arc::new(SourceFile {
            path: PathBuf::from("<MathEval>"),
            text: f.to_string(),
        });
        let expr = parse_math_expr(file)?;
        let mut fields = Vec::new();
        collect_fields(&expr, &mut fields);
        fields.sort_unstable();
        fields.dedup();
        let m = MathEval { expr, fields };
        eval(&m.expr, [0.0; 3], &|_| 1.0)?;
        Ok(m)
    }

    /// The fields the expression refers to (`F<n>`), each once, in order.
    pub fn fields(&self) -> &[i32] {
        &self.fields
    }

    /// Value at a point, `field(n)` giving the value of `F<n>` there.
    pub fn eval_with(&self, p: [f64; 3], field: &dyn Fn(i32) -> f64) -> f64 {
        eval(&self.expr, p, field).unwrap_or(f64::NAN)
    }

    /// Value at a point (NaN where the expression is undefined, e.g. Sqrt(-1)).
    pub fn eval(&self, p: [f64; 3]) -> f64 {
        self.eval_with(p, &|_| f64::NAN)
    }
}

fn eval(e: &Expr, p: [f64; 3], field: &dyn Fn(i32) -> f64) -> Result<f64> {
    let err = |m: String| Error::script(&e.span, m);
    Ok(match &e.kind {
        ExprKind::Num(x) => *x,
        ExprKind::Var(v) => match v.as_str() {
            "x" => p[0],
            "y" => p[1],
            "z" => p[2],
            "Pi" => std::f64::consts::PI,
            _ => match field_of(v) {
                Some(n) => field(n),
                None => {
                    return Err(err(format!(
                        "unknown variable '{v}' (MathEval knows x, y, z, Pi and F1, F2, ... for other fields)"
                    )))
                }
            },
        },
        ExprKind::Unary(op, a) => {
            let v = eval(a, p, field)?;
            match op {
                UnOp::Neg => -v,
                UnOp::Pos => v,
                UnOp::Not => f64::from(v == 0.0),
            }
        }
        ExprKind::Binary(op, a, b) => {
            let (x, y) = (eval(a, p, field)?, eval(b, p, field)?);
            match op {
                BinOp::Add => x + y,
                BinOp::Sub => x - y,
                BinOp::Mul => x * y,
                BinOp::Div => x / y,
                BinOp::Mod => x % y,
                BinOp::Pow => x.powf(y),
                BinOp::Lt => f64::from(x < y),
                BinOp::Le => f64::from(x <= y),
                BinOp::Gt => f64::from(x > y),
                BinOp::Ge => f64::from(x >= y),
                BinOp::Eq => f64::from(x == y),
                BinOp::Ne => f64::from(x != y),
                BinOp::And => f64::from(x != 0.0 && y != 0.0),
                BinOp::Or => f64::from(x != 0.0 || y != 0.0),
            }
        }
        ExprKind::Ternary(c, a, b) => {
            if eval(c, p, field)? != 0.0 {
                eval(a, p, field)?
            } else {
                eval(b, p, field)?
            }
        }
        ExprKind::Apply { name, args } => {
            let v: Vec<f64> = args.iter().map(|a| eval(a, p, field)).collect::<Result<_>>()?;
            let one = |f: fn(f64) -> f64| -> Result<f64> {
                if v.len() == 1 {
                    Ok(f(v[0]))
                } else {
                    Err(err(format!("{name} takes 1 argument")))
                }
            };
            match name.as_str() {
                "Sqrt" => one(f64::sqrt)?,
                "Exp" => one(f64::exp)?,
                "Log" => one(f64::ln)?,
                "Log10" => one(f64::log10)?,
                "Sin" => one(f64::sin)?,
                "Cos" => one(f64::cos)?,
                "Tan" => one(f64::tan)?,
                "Asin" | "ArcSin" => one(f64::asin)?,
                "Acos" | "ArcCos" => one(f64::acos)?,
                "Atan" | "ArcTan" => one(f64::atan)?,
                "Sinh" => one(f64::sinh)?,
                "Cosh" => one(f64::cosh)?,
                "Tanh" => one(f64::tanh)?,
                "Fabs" | "Abs" => one(f64::abs)?,
                "Floor" => one(f64::floor)?,
                "Ceil" => one(f64::ceil)?,
                "Round" => one(f64::round)?,
                "Atan2" | "ArcTan2" if v.len() == 2 => v[0].atan2(v[1]),
                "Hypot" if v.len() == 2 => v[0].hypot(v[1]),
                "Fmod" if v.len() == 2 => v[0] % v[1],
                "Min" if !v.is_empty() => v.iter().copied().fold(f64::INFINITY, f64::min),
                "Max" if !v.is_empty() => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                _ => {
                    return Err(err(format!(
                        "unknown function '{name}' in a MathEval expression"
                    )))
                }
            }
        }
        _ => {
            return Err(err(
                "this expression is not allowed in a MathEval field".into()
            ))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluates_the_t13_field() {
        let f = MathEval::compile("2*Sin((x+y)/5) + 3").unwrap();
        let v = f.eval([1.0, 1.5, 0.0]);
        assert!((v - (2.0 * (2.5f64 / 5.0).sin() + 3.0)).abs() < 1e-15);
    }

    #[test]
    fn variables_functions_and_conditions() {
        let f = MathEval::compile("z > 0 ? Sqrt(x^2 + y^2) : Max(0.1, Fabs(z))").unwrap();
        assert_eq!(f.eval([3.0, 4.0, 1.0]), 5.0);
        assert_eq!(f.eval([3.0, 4.0, -0.5]), 0.5);
        assert_eq!(MathEval::compile("0.1 + 0*Pi").unwrap().eval([9.0; 3]), 0.1);
    }

    #[test]
    fn other_fields_by_name() {
        let f = MathEval::compile("Min(F2, 3*F10) + x").unwrap();
        assert_eq!(f.fields(), &[2, 10]);
        let v = f.eval_with([1.0, 0.0, 0.0], &|n| if n == 2 { 5.0 } else { 1.0 });
        assert_eq!(v, 4.0);
        assert!(MathEval::compile("Fx + 1").is_err());
    }

    #[test]
    fn unknown_names_are_errors() {
        assert!(MathEval::compile("w + 1")
            .unwrap_err()
            .to_string()
            .contains("unknown variable 'w'"));
        assert!(MathEval::compile("Foo(x)")
            .unwrap_err()
            .to_string()
            .contains("unknown function 'Foo'"));
        assert!(MathEval::compile("x +").is_err());
    }
}
