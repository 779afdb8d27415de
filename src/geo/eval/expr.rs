//! Expressions of the `.geo` language: numbers, lists, strings and
//! variables, the built-in functions (`Sqrt`, `#list[]`, `Sprintf`, …),
//! and the conversions the statements need (a tag, a list of tags).
//!
//! Input: an expression of the syntax tree and the evaluator's variables.
//! Output: its value, or a located error.

use super::*;

impl Evaluator {
    /// The value of an expression, within the interpreter's size limits.
    pub fn eval(&mut self, e: &Expr) -> Result<Value> {
        let v = self.eval_unchecked(e)?;
        check_value_size(&v, &e.span)?;
        Ok(v)
    }

    pub(super) fn eval_unchecked(&mut self, e: &Expr) -> Result<Value> {
        let sp = &e.span;
        Ok(match &e.kind {
            ExprKind::Num(x) => Value::Num(*x),
            ExprKind::Str(s) => Value::Str(s.clone()),
            ExprKind::List(items) => {
                let mut out = Vec::new();
                for item in items {
                    match item {
                        ListItem::Single(x) => {
                            let v = self.eval(x)?;
                            out.extend(self.value_to_list(&v, &x.span)?);
                        }
                        ListItem::Range(a, b, s) => {
                            let (a, b) = (self.num(a)?, self.num(b)?);
                            let s = match s {
                                Some(s) => self.num(s)?,
                                None => 1.0,
                            };
                            out.extend(range_values(a, b, s).map_err(|m| Error::script(sp, m))?);
                        }
                    }
                    limits::check_size(out.len(), 0, sp)?;
                }
                Value::List(out)
            }
            ExprKind::Var(name) => self.variable(name, sp)?,
            ExprKind::Apply { name, args } => self.apply(name, args, sp)?,
            ExprKind::ListLen(name) => match self.vars.get(name) {
                Some(Value::List(l)) => Value::Num(l.len() as f64),
                Some(Value::Num(_)) => Value::Num(1.0),
                Some(Value::Str(_)) => {
                    return Err(Error::script(
                        sp,
                        format!("'{name}' is a string, not a list"),
                    ))
                }
                None => return Err(self.unknown_var(name, sp)),
            },
            ExprKind::OptionRef(name) => match self.model.options.get(name) {
                Some(OptValue::Num(x)) => Value::Num(*x),
                Some(OptValue::Str(s)) => Value::Str(s.clone()),
                None => return Err(Error::script(sp, format!("unknown option '{name}'"))),
            },
            ExprKind::Selector(kind, sel) => match sel {
                None => Value::List(
                    self.model
                        .entity_tags(kind.dim())
                        .into_iter()
                        .map(|t| t as f64)
                        .collect(),
                ),
                Some(list) => {
                    let mut out = Vec::new();
                    for x in list {
                        let v = self.eval(x)?;
                        out.extend(self.value_to_list(&v, &x.span)?);
                    }
                    Value::List(out)
                }
            },
            ExprKind::DefineNumber(default) => self.eval(default)?,
            ExprKind::Unary(op, x) => {
                let v = self.num(x)?;
                Value::Num(match op {
                    UnOp::Neg => -v,
                    UnOp::Pos => v,
                    UnOp::Not => f64::from(v == 0.0),
                })
            }
            ExprKind::Binary(op, a, b) => {
                // lists and strings only compare for equality
                if matches!(op, BinOp::Eq | BinOp::Ne) {
                    let (va, vb) = (self.eval(a)?, self.eval(b)?);
                    if !matches!((&va, &vb), (Value::Num(_), Value::Num(_))) {
                        let eq = va == vb;
                        return Ok(Value::Num(f64::from(if *op == BinOp::Eq {
                            eq
                        } else {
                            !eq
                        })));
                    }
                }
                let (x, y) = (self.num(a)?, self.num(b)?);
                Value::Num(match op {
                    BinOp::Or => f64::from(x != 0.0 || y != 0.0),
                    BinOp::And => f64::from(x != 0.0 && y != 0.0),
                    BinOp::Eq => f64::from(x == y),
                    BinOp::Ne => f64::from(x != y),
                    BinOp::Lt => f64::from(x < y),
                    BinOp::Le => f64::from(x <= y),
                    BinOp::Gt => f64::from(x > y),
                    BinOp::Ge => f64::from(x >= y),
                    BinOp::Add => x + y,
                    BinOp::Sub => x - y,
                    BinOp::Mul => x * y,
                    BinOp::Div => {
                        if y == 0.0 {
                            return Err(Error::script(sp, "division by zero"));
                        }
                        x / y
                    }
                    BinOp::Mod => {
                        if y == 0.0 {
                            return Err(Error::script(sp, "modulo by zero"));
                        }
                        x % y
                    }
                    BinOp::Pow => x.powf(y),
                })
            }
            ExprKind::Ternary(c, a, b) => {
                if self.num(c)? != 0.0 {
                    self.eval(a)?
                } else {
                    self.eval(b)?
                }
            }
        })
    }

    pub(super) fn unknown_var(&self, name: &str, sp: &Span) -> Error {
        let e = Error::script(sp, format!("unknown variable '{name}'"));
        let mut close: Vec<&String> = self
            .vars
            .keys()
            .filter(|k| {
                k.eq_ignore_ascii_case(name) || (k.len() > 2 && name.starts_with(k.as_str()))
            })
            .collect();
        close.sort();
        if let Some(c) = close.first() {
            e.with_hint(format!("did you mean '{c}'?"))
        } else {
            e.with_hint(format!(
                "define it first (e.g. {name} = 1;) or pass -setnumber {name} VALUE"
            ))
        }
    }

    pub(super) fn variable(&self, name: &str, sp: &Span) -> Result<Value> {
        if let Some(v) = self.vars.get(name) {
            return Ok(v.clone());
        }
        Ok(match name {
            "Pi" => Value::Num(std::f64::consts::PI),
            "MPI_Rank" => Value::Num(0.0),
            "MPI_Size" => Value::Num(1.0),
            "GMSH_MAJOR_VERSION" => Value::Num(4.0),
            "GMSH_MINOR_VERSION" => Value::Num(15.0),
            "GMSH_PATCH_VERSION" => Value::Num(0.0),
            "news" | "newreg" => Value::Num(
                self.model
                    .next_surface_tag()
                    .max(self.model.next_curve_tag()) as f64,
            ),
            "newl" | "newc" => Value::Num(self.model.next_curve_tag() as f64),
            "newsl" => {
                Value::Num((self.model.surface_loops.keys().copied().max().unwrap_or(0) + 1) as f64)
            }
            "newv" => {
                Value::Num((self.model.volumes.keys().copied().max().unwrap_or(0) + 1) as f64)
            }
            "newf" => Value::Num((self.model.fields.keys().copied().max().unwrap_or(0) + 1) as f64),
            "CurrentDirectory" | "CurrentDir" => {
                let mut d = self.dir().display().to_string();
                if !d.is_empty() && !d.ends_with('/') {
                    d.push('/');
                }
                Value::Str(d)
            }
            _ => return Err(self.unknown_var(name, sp)),
        })
    }

    pub(super) fn apply(&mut self, name: &str, args: &[Expr], sp: &Span) -> Result<Value> {
        if let Some(v) = self.builtin(name, args, sp)? {
            return Ok(v);
        }
        // a list access
        let list = match self.vars.get(name) {
            Some(Value::List(l)) => l.clone(),
            Some(Value::Num(x)) => vec![*x],
            Some(Value::Str(_)) => return Err(Error::script(sp, format!("'{name}' is a string, not a list"))),
            None => {
                return Err(Error::script(sp, format!("unknown function or list '{name}'"))
                    .with_hint("functions: Sqrt, Sin, Cos, Tan, Exp, Log, Fabs, Floor, Ceil, Round, Min, Max, Fmod, Hypot, Atan2, StrCat, Sprintf, ..."))
            }
        };
        if args.is_empty() {
            return Ok(Value::List(list));
        }
        let mut out = Vec::new();
        for a in args {
            let v = self.eval(a)?;
            for i in self.value_to_list(&v, &a.span)? {
                if i < 0.0 || i.fract() != 0.0 || i as usize >= list.len() {
                    return Err(Error::script(
                        &a.span,
                        format!("index {i} out of range for list '{name}' of length {} (indices start at 0)", list.len()),
                    ));
                }
                out.push(list[i as usize]);
            }
        }
        Ok(if out.len() == 1 {
            Value::Num(out[0])
        } else {
            Value::List(out)
        })
    }

    /// Built-in functions; `None` when `name` is not one.
    pub(super) fn builtin(
        &mut self,
        name: &str,
        args: &[Expr],
        sp: &Span,
    ) -> Result<Option<Value>> {
        let unary: Option<fn(f64) -> f64> = match name {
            "Sqrt" => Some(f64::sqrt),
            "Exp" => Some(f64::exp),
            "Log" => Some(f64::ln),
            "Log10" => Some(f64::log10),
            "Sin" => Some(f64::sin),
            "Cos" => Some(f64::cos),
            "Tan" => Some(f64::tan),
            "Asin" | "ArcSin" => Some(f64::asin),
            "Acos" | "ArcCos" => Some(f64::acos),
            "Atan" | "ArcTan" => Some(f64::atan),
            "Sinh" => Some(f64::sinh),
            "Cosh" => Some(f64::cosh),
            "Tanh" => Some(f64::tanh),
            "Fabs" | "Abs" => Some(f64::abs),
            "Floor" => Some(f64::floor),
            "Ceil" => Some(f64::ceil),
            "Round" => Some(f64::round),
            _ => None,
        };
        let arity = |n: usize| -> Result<()> {
            if args.len() != n {
                Err(Error::script(
                    sp,
                    format!("{name} takes {n} argument(s), got {}", args.len()),
                ))
            } else {
                Ok(())
            }
        };
        if let Some(f) = unary {
            arity(1)?;
            return Ok(Some(Value::Num(f(self.num(&args[0])?))));
        }
        let binary: Option<fn(f64, f64) -> f64> = match name {
            "Atan2" | "ArcTan2" => Some(f64::atan2),
            "Fmod" => Some(|a, b| a % b),
            "Modulo" => Some(|a, b| a % b),
            "Hypot" => Some(f64::hypot),
            _ => None,
        };
        if let Some(f) = binary {
            arity(2)?;
            let (a, b) = (self.num(&args[0])?, self.num(&args[1])?);
            return Ok(Some(Value::Num(f(a, b))));
        }
        Ok(Some(match name {
            "Min" | "Max" => {
                let mut vals = Vec::new();
                for a in args {
                    let v = self.eval(a)?;
                    vals.extend(self.value_to_list(&v, &a.span)?);
                }
                if vals.is_empty() {
                    return Err(Error::script(
                        sp,
                        format!("{name} needs at least one argument"),
                    ));
                }
                let f = if name == "Min" { f64::min } else { f64::max };
                Value::Num(vals.into_iter().reduce(f).unwrap())
            }
            "Rand" => {
                arity(1)?;
                // deterministic pseudo-random numbers, as scripts are rerun for studies
                let scale = self.num(&args[0])?;
                let state = self
                    .vars
                    .entry("__rand_state".into())
                    .or_insert(Value::Num(12345.0));
                let s = match state {
                    Value::Num(s) => s,
                    _ => unreachable!(),
                };
                *s = (*s * 1103515245.0 + 12345.0) % 2147483648.0;
                Value::Num(scale * *s / 2147483648.0)
            }
            "Exists" => {
                arity(1)?;
                let exists = match &args[0].kind {
                    ExprKind::Var(n) | ExprKind::Apply { name: n, .. } => self.vars.contains_key(n),
                    _ => return Err(Error::script(&args[0].span, "Exists takes a variable name")),
                };
                Value::Num(f64::from(exists))
            }
            "StrCat" => {
                let mut s = String::new();
                for a in args {
                    s.push_str(&self.string(a)?);
                }
                Value::Str(s)
            }
            "Sprintf" => Value::Str(self.sprintf(sp, args)?),
            "GetEnv" => {
                arity(1)?;
                Value::Str(std::env::var(self.string(&args[0])?).unwrap_or_default())
            }
            "StrPrefix" => {
                arity(1)?;
                let s = self.string(&args[0])?;
                Value::Str(match s.rfind('.') {
                    Some(i) if !s[i..].contains('/') => s[..i].to_string(),
                    _ => s,
                })
            }
            "StrRelative" => {
                arity(1)?;
                let s = self.string(&args[0])?;
                Value::Str(s.rsplit('/').next().unwrap_or("").to_string())
            }
            "StrLen" => {
                arity(1)?;
                Value::Num(self.string(&args[0])?.chars().count() as f64)
            }
            _ => return Ok(None),
        }))
    }

    pub(super) fn sprintf(&mut self, sp: &Span, args: &[Expr]) -> Result<String> {
        let fmt = match args.first() {
            Some(f) => self.string(f)?,
            None => return Err(Error::script(sp, "Printf needs a format string")),
        };
        let mut values = Vec::new();
        for a in &args[1..] {
            match self.eval(a)? {
                Value::List(l) => values.extend(l.into_iter().map(Value::Num)),
                v => values.push(v),
            }
        }
        let fargs: Vec<printf::Arg<'_>> = values
            .iter()
            .map(|v| match v {
                Value::Num(x) => printf::Arg::Num(*x),
                Value::Str(s) => printf::Arg::Str(s),
                Value::List(_) => unreachable!(),
            })
            .collect();
        printf::format(&fmt, &fargs).map_err(|m| Error::script(&args[0].span, m))
    }

    pub(super) fn value_to_list(&self, v: &Value, sp: &Span) -> Result<Vec<f64>> {
        match v {
            Value::Num(x) => Ok(vec![*x]),
            Value::List(l) => Ok(l.clone()),
            Value::Str(_) => Err(Error::script(
                sp,
                "expected a number or a list, got a string",
            )),
        }
    }

    pub(crate) fn num(&mut self, e: &Expr) -> Result<f64> {
        match self.eval(e)? {
            Value::Num(x) => Ok(x),
            Value::List(l) if l.len() == 1 => Ok(l[0]),
            v => Err(Error::script(
                &e.span,
                format!("expected a number, got {}", v.type_name()),
            )),
        }
    }

    pub(super) fn list(&mut self, e: &Expr) -> Result<Vec<f64>> {
        let v = self.eval(e)?;
        self.value_to_list(&v, &e.span)
    }

    pub(super) fn string(&mut self, e: &Expr) -> Result<String> {
        match self.eval(e)? {
            Value::Str(s) => Ok(s),
            v => Err(Error::script(
                &e.span,
                format!("expected a string, got {}", v.type_name()),
            )),
        }
    }

    /// The tag an entity, loop, field or group is defined with: a positive
    /// integer (a sign only orients a reference to one).
    pub(super) fn tag(&mut self, e: &Expr) -> Result<Tag> {
        let x = self.num(e)?;
        defined_tag(x, &e.span)
    }

    pub(super) fn tags(&mut self, e: &Expr) -> Result<Vec<Tag>> {
        let l = self.list(e)?;
        l.into_iter().map(|x| to_tag(x, &e.span)).collect()
    }
}
