//! Binding of the pest grammar (`grammar/geo.pest`) and conversion of its parse
//! tree into the syntax tree of `ast`.

use std::sync::Arc;

use pest::iterators::{Pair, Pairs};
use pest::pratt_parser::{Assoc, Op, PrattParser};
use pest::Parser;

use super::ast::*;
use crate::diag::{Error, Result, SourceFile, Span};

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/geo.pest"]
struct GeoParser;

/// Parse a whole script.
pub fn parse_script(file: Arc<SourceFile>) -> Result<Vec<Stmt>> {
    super::limits::check_nesting(&file)?;
    let pairs = GeoParser::parse(Rule::file, &file.text).map_err(|e| syntax_error(&file, e))?;
    let conv = Converter { file: file.clone() };
    let file_pair = pairs.into_iter().next().expect("file rule");
    let mut out = Vec::new();
    for p in file_pair.into_inner() {
        if p.as_rule() == Rule::EOI {
            continue;
        }
        out.push(conv.stmt(p)?);
    }
    Ok(out)
}

/// Parse a MathEval expression such as `2*Sin((x+y)/5) + 3` (field definitions).
pub fn parse_math_expr(file: Arc<SourceFile>) -> Result<Expr> {
    super::limits::check_nesting(&file)?;
    let pairs =
        GeoParser::parse(Rule::math_expr, &file.text).map_err(|e| syntax_error(&file, e))?;
    let conv = Converter { file: file.clone() };
    let top = pairs.into_iter().next().expect("math_expr rule");
    let e = top.into_inner().next().expect("expr");
    conv.expr(e)
}

fn rule_name(r: &Rule) -> String {
    use Rule::*;
    let s = match r {
        EOI => "end of file",
        expr | or_expr => "an expression",
        ident | variable => "a name",
        number => "a number",
        string => "a string",
        braced_list => "a list like {1, 2}",
        option_name => "an option name like Mesh.MeshSizeFactor",
        assign_op => "'='",
        physical_op => "'=' or '+='",
        infix_op | op_add | op_sub | op_mul | op_div | op_mod | op_pow | op_or | op_and | op_eq
        | op_ne | op_lt | op_le | op_gt | op_ge => "an operator",
        compound_kind => "Surface, Line or Curve",
        physical_kind | entity_kind => "Point, Curve, Surface or Volume",
        kw_endfor => "EndFor",
        kw_endif => "EndIf",
        semi => "';'",
        kw_else => "Else",
        kw_elseif => "ElseIf",
        ternary => "'?'",
        incr_op => "'++' or '--'",
        assign_target => "'[]' or '()'",
        redirect => "'>' or '>>'",
        dc_item | dc_braced | dc_attr | dc_attr_value | braced_raw => "a DefineConstant item",
        list_item | range_item | expr_list => "a list item",
        prefix_op | op_neg | op_pos | op_not => "an expression",
        primary | define_number | entity_selector | option_ref | apply | list_length => {
            "an expression"
        }
        string_inner => "the rest of the string",
        keyword if is_keyword(*keyword) => "a keyword",
        _ => "the rest of a statement",
    };
    s.to_string()
}

fn syntax_error(file: &Arc<SourceFile>, e: pest::error::Error<Rule>) -> Error {
    use pest::error::{ErrorVariant, InputLocation};
    let (mut start, mut end) = match e.location {
        InputLocation::Pos(p) => (p, p + 1),
        InputLocation::Span((a, b)) => (a, b.max(a + 1)),
    };
    let found_at = start;
    // A missing ';' is best shown right after the previous token, not on the next line.
    if let ErrorVariant::ParsingError { positives, .. } = &e.variant {
        if positives.contains(&Rule::semi) {
            let before = file.text[..start.min(file.text.len())].trim_end();
            if before.len() < start {
                start = before.len();
                end = start + 1;
            }
        }
    }
    let block_end = |r: &Rule| {
        matches!(
            r,
            Rule::kw_endfor | Rule::kw_endif | Rule::kw_else | Rule::kw_elseif
        )
    };
    let starts_statement = |r: &Rule| {
        (is_keyword(*r) && !block_end(r))
            || matches!(
                r,
                Rule::unsupported_kw
                    | Rule::option_cat
                    | Rule::field_define
                    | Rule::field_option
                    | Rule::field_run
                    | Rule::curve_loop
                    | Rule::plane_surface
                    | Rule::point_def
            )
    };
    let message = match &e.variant {
        ErrorVariant::ParsingError { positives, .. } => {
            let found = file.text[found_at.min(file.text.len())..]
                .chars()
                .take_while(|c| !c.is_whitespace())
                .take(20)
                .collect::<String>();
            let found = if found.is_empty() {
                "end of file".to_string()
            } else {
                format!("'{found}'")
            };
            let mut names: Vec<String> = positives
                .iter()
                .filter(|r| !starts_statement(r) && **r != Rule::EOI && **r != Rule::ident)
                .map(rule_name)
                .collect();
            if positives
                .iter()
                .any(|r| starts_statement(r) || *r == Rule::EOI)
            {
                names.push("a statement".to_string());
            } else if positives.contains(&Rule::ident) {
                names.push("a name".to_string());
            }
            names.dedup();
            if names.iter().any(|n| n == "';'") {
                names.retain(|n| n != "'?'" && n != "an operator");
            }
            format!(
                "syntax error: expected {}, found {found}",
                names.join(" or ")
            )
        }
        ErrorVariant::CustomError { message } => format!("syntax error: {message}"),
    };
    Error::Script {
        span: Span {
            file: file.clone(),
            start,
            end,
        },
        message,
        hint: None,
    }
}

struct Converter {
    file: Arc<SourceFile>,
}

fn pratt() -> PrattParser<Rule> {
    PrattParser::new()
        .op(Op::infix(Rule::op_or, Assoc::Left))
        .op(Op::infix(Rule::op_and, Assoc::Left))
        .op(Op::infix(Rule::op_eq, Assoc::Left) | Op::infix(Rule::op_ne, Assoc::Left))
        .op(Op::infix(Rule::op_lt, Assoc::Left)
            | Op::infix(Rule::op_le, Assoc::Left)
            | Op::infix(Rule::op_gt, Assoc::Left)
            | Op::infix(Rule::op_ge, Assoc::Left))
        .op(Op::infix(Rule::op_add, Assoc::Left) | Op::infix(Rule::op_sub, Assoc::Left))
        .op(Op::infix(Rule::op_mul, Assoc::Left)
            | Op::infix(Rule::op_div, Assoc::Left)
            | Op::infix(Rule::op_mod, Assoc::Left))
        // Gmsh: unary minus binds looser than '^' (-2^2 == -4)
        .op(Op::prefix(Rule::op_neg) | Op::prefix(Rule::op_pos) | Op::prefix(Rule::op_not))
        .op(Op::infix(Rule::op_pow, Assoc::Right))
}

fn is_keyword(r: Rule) -> bool {
    format!("{r:?}").starts_with("kw_")
}

/// Children of a pair, without the keyword and ';' tokens.
fn inner(p: Pair<'_, Rule>) -> impl Iterator<Item = Pair<'_, Rule>> {
    p.into_inner()
        .filter(|c| !is_keyword(c.as_rule()) && c.as_rule() != Rule::semi)
}

impl Converter {
    fn span(&self, p: &Pair<'_, Rule>) -> Span {
        Span {
            file: self.file.clone(),
            start: p.as_span().start(),
            end: p.as_span().end(),
        }
    }

    fn block(&self, p: Pair<'_, Rule>) -> Result<Vec<Stmt>> {
        inner(p).map(|s| self.stmt(s)).collect()
    }

    fn stmt(&self, p: Pair<'_, Rule>) -> Result<Stmt> {
        let span = self.span(&p);
        let rule = p.as_rule();
        let text = p.as_str().to_string();
        let mut it = inner(p).peekable();
        let kind = match rule {
            Rule::merge => StmtKind::Merge(self.expr(it.next().unwrap())?),
            Rule::include => StmtKind::Include(self.expr(it.next().unwrap())?),
            Rule::compound => {
                let kind = entity_kind(it.next().unwrap());
                let a = it.next().unwrap();
                match it.next() {
                    Some(b) => StmtKind::Compound {
                        kind,
                        tag: Some(self.expr(a)?),
                        members: self.expr(b)?,
                    },
                    None => StmtKind::Compound {
                        kind,
                        tag: None,
                        members: self.braced(a)?,
                    },
                }
            }
            Rule::surface_loop => StmtKind::SurfaceLoop {
                tag: self.expr(it.next().unwrap())?,
                surfaces: self.expr(it.next().unwrap())?,
            },
            Rule::volume => StmtKind::Volume {
                tag: self.expr(it.next().unwrap())?,
                loops: self.expr(it.next().unwrap())?,
            },
            Rule::physical => {
                let kind = entity_kind(it.next().unwrap());
                let id = self.expr(it.next().unwrap())?;
                let next = it.next().unwrap();
                let (id2, op_pair) = if next.as_rule() == Rule::expr {
                    (Some(self.expr(next)?), it.next().unwrap())
                } else {
                    (None, next)
                };
                let op = match op_pair.as_str() {
                    "+=" => PhysicalOp::Add,
                    "-=" => PhysicalOp::Remove,
                    _ => PhysicalOp::Set,
                };
                StmtKind::Physical {
                    kind,
                    id,
                    id2,
                    op,
                    entities: self.expr(it.next().unwrap())?,
                }
            }
            Rule::create_topology => StmtKind::CreateTopology,
            Rule::classify_surfaces => {
                let list = it.next().unwrap();
                StmtKind::ClassifySurfaces(self.expr_list(list)?)
            }
            Rule::create_geometry => StmtKind::CreateGeometry,
            Rule::coherence_mesh => StmtKind::CoherenceMesh,
            Rule::field_define => StmtKind::FieldDefine {
                id: self.expr(it.next().unwrap())?,
                field_type: it.next().unwrap().as_str().to_string(),
            },
            Rule::field_option => StmtKind::FieldOption {
                id: self.expr(it.next().unwrap())?,
                option: it.next().unwrap().as_str().to_string(),
                value: self.expr(it.next().unwrap())?,
            },
            Rule::background_field => StmtKind::BackgroundField(self.expr(it.next().unwrap())?),
            Rule::field_run => StmtKind::FieldRun(self.expr(it.next().unwrap())?),
            Rule::curve_loop => StmtKind::CurveLoop {
                tag: self.expr(it.next().unwrap())?,
                curves: self.expr(it.next().unwrap())?,
            },
            Rule::point_def => {
                let mut inner = it.filter(|p| p.as_rule() != Rule::kw_point);
                StmtKind::PointDef {
                    tag: self.expr(inner.next().unwrap())?,
                    coords: self.expr(inner.next().unwrap())?,
                }
            }
            Rule::plane_surface => StmtKind::PlaneSurface {
                tag: self.expr(it.next().unwrap())?,
                loops: self.expr(it.next().unwrap())?,
            },
            Rule::option_assign => {
                let name = it.next().unwrap().as_str().to_string();
                let op = assign_op(it.next().unwrap().as_str());
                StmtKind::OptionAssign {
                    name,
                    op,
                    value: self.expr(it.next().unwrap())?,
                }
            }
            Rule::mesh_cmd => StmtKind::Mesh(self.expr(it.next().unwrap())?),
            Rule::save => StmtKind::Save(self.expr(it.next().unwrap())?),
            Rule::printf => {
                let mut args = Vec::new();
                let mut redirect = None;
                while let Some(c) = it.next() {
                    match c.as_rule() {
                        Rule::redirect => {
                            let append = c.as_str() == ">>";
                            redirect = Some((append, self.expr(it.next().unwrap())?));
                        }
                        _ => args.push(self.expr(c)?),
                    }
                }
                StmtKind::Printf { args, redirect }
            }
            Rule::exit_cmd => StmtKind::Exit,
            Rule::define_constant => {
                let mut items = Vec::new();
                for item in it {
                    let mut ii = item.into_inner();
                    let name = ii.next().unwrap().as_str().to_string();
                    let v = ii.next().unwrap();
                    let value = if v.as_rule() == Rule::dc_braced {
                        self.expr(v.into_inner().next().unwrap())?
                    } else {
                        self.expr(v)?
                    };
                    items.push((name, value));
                }
                StmtKind::DefineConstant(items)
            }
            Rule::increment => {
                let name = it.next().unwrap().as_str().to_string();
                let delta = if it.next().unwrap().as_str() == "++" {
                    1.0
                } else {
                    -1.0
                };
                StmtKind::Increment { name, delta }
            }
            Rule::assign => {
                let name = it.next().unwrap().as_str().to_string();
                let mut target = AssignTarget::Plain;
                if it.peek().map(|c| c.as_rule()) == Some(Rule::assign_target) {
                    let t = it.next().unwrap();
                    target = match t.into_inner().next() {
                        Some(e) => AssignTarget::Element(self.expr(e)?),
                        None => AssignTarget::WholeList,
                    };
                }
                let op = assign_op(it.next().unwrap().as_str());
                StmtKind::Assign {
                    name,
                    target,
                    op,
                    value: self.expr(it.next().unwrap())?,
                }
            }
            Rule::for_range => {
                let mut exprs = Vec::new();
                let mut body = Vec::new();
                for c in it {
                    match c.as_rule() {
                        Rule::expr => exprs.push(self.expr(c)?),
                        Rule::block => body = self.block(c)?,
                        _ => {}
                    }
                }
                let mut ex = exprs.into_iter();
                StmtKind::ForRange {
                    start: ex.next().unwrap(),
                    end: ex.next().unwrap(),
                    step: ex.next(),
                    body,
                }
            }
            Rule::for_in => StmtKind::ForIn {
                var: it.next().unwrap().as_str().to_string(),
                list: self.expr(it.next().unwrap())?,
                body: self.block(it.next().unwrap())?,
            },
            Rule::if_block => {
                let cond = self.expr(it.next().unwrap())?;
                let body = self.block(it.next().unwrap())?;
                let mut branches = vec![(cond, body)];
                let mut otherwise = None;
                for c in it {
                    match c.as_rule() {
                        Rule::else_if => {
                            let mut ci = inner(c);
                            let cond = self.expr(ci.next().unwrap())?;
                            let body = self.block(ci.next().unwrap())?;
                            branches.push((cond, body));
                        }
                        Rule::else_part => {
                            otherwise = Some(self.block(inner(c).next().unwrap())?);
                        }
                        _ => {}
                    }
                }
                StmtKind::If {
                    branches,
                    otherwise,
                }
            }
            Rule::unsupported => {
                let kw = it.next().map(|k| k.as_str().to_string()).unwrap_or(text);
                StmtKind::Unsupported(kw)
            }
            r => unreachable!("statement rule {r:?}"),
        };
        Ok(Stmt { kind, span })
    }

    fn braced(&self, p: Pair<'_, Rule>) -> Result<Expr> {
        // a braced_list used directly where an expression is expected
        let span = self.span(&p);
        Ok(Expr {
            kind: ExprKind::List(self.list_items(p)?),
            span,
        })
    }

    fn list_items(&self, p: Pair<'_, Rule>) -> Result<Vec<ListItem>> {
        let mut items = Vec::new();
        for item in p.into_inner() {
            let c = item.into_inner().next().unwrap();
            match c.as_rule() {
                Rule::range_item => {
                    let mut r = c.into_inner();
                    let a = self.expr(r.next().unwrap())?;
                    let b = self.expr(r.next().unwrap())?;
                    let s = r.next().map(|s| self.expr(s)).transpose()?;
                    items.push(ListItem::Range(a, b, s));
                }
                _ => items.push(ListItem::Single(self.expr(c)?)),
            }
        }
        Ok(items)
    }

    fn expr_list(&self, p: Pair<'_, Rule>) -> Result<Vec<Expr>> {
        p.into_inner().map(|e| self.expr(e)).collect()
    }

    /// `expr` rule: an or-expression with an optional ternary.
    fn expr(&self, p: Pair<'_, Rule>) -> Result<Expr> {
        let span = self.span(&p);
        match p.as_rule() {
            Rule::expr => {
                let mut it = p.into_inner();
                let cond = self.or_expr(it.next().unwrap())?;
                match it.next() {
                    None => Ok(cond),
                    Some(t) => {
                        let mut ti = t.into_inner();
                        let a = self.expr(ti.next().unwrap())?;
                        let b = self.expr(ti.next().unwrap())?;
                        Ok(Expr {
                            kind: ExprKind::Ternary(Box::new(cond), Box::new(a), Box::new(b)),
                            span,
                        })
                    }
                }
            }
            Rule::braced_list => self.braced(p),
            _ => self.primary(p),
        }
    }

    fn or_expr(&self, p: Pair<'_, Rule>) -> Result<Expr> {
        let terms = p.clone().into_inner().count();
        if terms / 2 > super::limits::MAX_TERMS {
            return Err(Error::script(
                &self.span(&p),
                format!(
                    "an expression of {} operators, more than the {} harmesh reads",
                    terms / 2,
                    super::limits::MAX_TERMS
                ),
            ));
        }
        self.pratt_expr(p.into_inner())
    }

    fn pratt_expr(&self, pairs: Pairs<'_, Rule>) -> Result<Expr> {
        thread_local! { static PRATT: PrattParser<Rule> = pratt(); }
        PRATT.with(|pp| {
            pp.map_primary(|p| self.primary(p))
                .map_prefix(|op, rhs| {
                    let rhs = rhs?;
                    let span = Span {
                        file: self.file.clone(),
                        start: op.as_span().start(),
                        end: rhs.span.end,
                    };
                    let u = match op.as_rule() {
                        Rule::op_neg => UnOp::Neg,
                        Rule::op_pos => UnOp::Pos,
                        _ => UnOp::Not,
                    };
                    Ok(Expr {
                        kind: ExprKind::Unary(u, Box::new(rhs)),
                        span,
                    })
                })
                .map_infix(|lhs, op, rhs| {
                    let (lhs, rhs) = (lhs?, rhs?);
                    let span = Span {
                        file: self.file.clone(),
                        start: lhs.span.start,
                        end: rhs.span.end,
                    };
                    let b = match op.as_rule() {
                        Rule::op_or => BinOp::Or,
                        Rule::op_and => BinOp::And,
                        Rule::op_eq => BinOp::Eq,
                        Rule::op_ne => BinOp::Ne,
                        Rule::op_lt => BinOp::Lt,
                        Rule::op_le => BinOp::Le,
                        Rule::op_gt => BinOp::Gt,
                        Rule::op_ge => BinOp::Ge,
                        Rule::op_add => BinOp::Add,
                        Rule::op_sub => BinOp::Sub,
                        Rule::op_mul => BinOp::Mul,
                        Rule::op_div => BinOp::Div,
                        Rule::op_mod => BinOp::Mod,
                        _ => BinOp::Pow,
                    };
                    Ok(Expr {
                        kind: ExprKind::Binary(b, Box::new(lhs), Box::new(rhs)),
                        span,
                    })
                })
                .parse(pairs)
        })
    }

    fn primary(&self, p: Pair<'_, Rule>) -> Result<Expr> {
        let span = self.span(&p);
        let kind = match p.as_rule() {
            Rule::expr => return self.expr(p),
            Rule::number => {
                let v: f64 = p.as_str().parse().map_err(|_| {
                    Error::script(&span, format!("'{}' is not a number", p.as_str()))
                })?;
                ExprKind::Num(v)
            }
            Rule::string => {
                let raw = p.into_inner().next().map(|s| s.as_str()).unwrap_or("");
                ExprKind::Str(unescape(raw))
            }
            Rule::braced_list => ExprKind::List(self.list_items(p)?),
            Rule::define_number => {
                let default = p.into_inner().next().unwrap();
                ExprKind::DefineNumber(Box::new(self.expr(default)?))
            }
            Rule::entity_selector => {
                let mut it = p.into_inner();
                let kind = entity_kind(it.next().unwrap());
                let sel = it.next().unwrap();
                let list = match sel.as_rule() {
                    Rule::colon_all => None,
                    _ => Some(self.expr_list(sel)?),
                };
                ExprKind::Selector(kind, list)
            }
            Rule::list_length => ExprKind::ListLen(p.into_inner().next().unwrap().as_str().into()),
            Rule::option_ref => ExprKind::OptionRef(p.as_str().to_string()),
            Rule::apply => {
                let mut it = p.into_inner();
                let name = it.next().unwrap().as_str().to_string();
                let args = match it.next() {
                    Some(l) => self.expr_list(l)?,
                    None => Vec::new(),
                };
                ExprKind::Apply { name, args }
            }
            Rule::variable => ExprKind::Var(p.as_str().to_string()),
            r => unreachable!("primary rule {r:?}"),
        };
        Ok(Expr { kind, span })
    }
}

fn entity_kind(p: Pair<'_, Rule>) -> EntityKind {
    let word = p.as_str().trim();
    match word {
        "Point" => EntityKind::Point,
        "Line" | "Curve" => EntityKind::Curve,
        "Surface" => EntityKind::Surface,
        _ => EntityKind::Volume,
    }
}

fn assign_op(s: &str) -> AssignOp {
    match s {
        "+=" => AssignOp::Add,
        "-=" => AssignOp::Sub,
        "*=" => AssignOp::Mul,
        "/=" => AssignOp::Div,
        _ => AssignOp::Set,
    }
}

fn unescape(raw: &str) -> String {
    let mut out = String::with_capacity(raw.len());
    let mut chars = raw.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            match chars.next() {
                Some('n') => out.push('\n'),
                Some('t') => out.push('\t'),
                Some('"') => out.push('"'),
                Some('\\') => out.push('\\'),
                Some(o) => {
                    out.push('\\');
                    out.push(o);
                }
                None => out.push('\\'),
            }
        } else {
            out.push(c);
        }
    }
    out
}
