//! The interpreter: walks the syntax tree, keeps variables, builds the model
//! graph, and runs `Mesh N;` / `Save` through the mesher its caller gives
//! (`EvalSettings::mesher`: the pipeline), so the language does not depend
//! on the meshing.

use std::collections::{HashMap, HashSet};

use std::path::{Path, PathBuf};
use std::sync::Arc;

mod expr;
mod fields;
mod groups;
mod merge;

use super::ast::*;
use super::limits;
use super::parser;
use super::printf;
use crate::diag::{Error, Result, SourceFile, Span};
use crate::femesh::FeMesh;
use crate::io::{self, Format};
use crate::log;
use crate::mesh::{clean, topology, weld};
use crate::model::*;
use crate::options::{self, Effect, OptValue, OptionError};

/// The value of a script variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number: `lc = 0.1;`
    Num(f64),
    /// A list of numbers: `l[] = {1, 2};`
    List(Vec<f64>),
    /// A string: `s = "skull";`
    Str(String),
}

impl Value {
    pub(crate) fn type_name(&self) -> &'static str {
        match self {
            Value::Num(_) => "a number",
            Value::List(_) => "a list",
            Value::Str(_) => "a string",
        }
    }
}

/// What `Mesh N;` and `Save` run: the model meshed up to dimension N
/// (`pipeline::mesh_model`).
pub type Mesher = fn(&Model, u8) -> Result<FeMesh>;

/// Settings that come from the command line.
#[derive(Debug, Clone, Default)]
pub struct EvalSettings {
    /// The mesher of `Mesh N;` and `Save`; without one those statements are
    /// refused (a run that only reads the script, e.g. `harmesh atlas`).
    pub mesher: Option<Mesher>,
    /// `-setnumber NAME VALUE`
    pub numbers: Vec<(String, f64)>,
    /// `-setstring NAME VALUE`
    pub strings: Vec<(String, String)>,
    /// Options applied after every assignment in the script (`-clmax` etc.):
    /// the command line wins over the script.
    pub option_overrides: Vec<(String, f64)>,
}

/// Interpreter state.
#[derive(Debug)]
pub struct Evaluator {
    /// The model graph the script has built so far.
    pub model: Model,
    vars: HashMap<String, Value>,
    cli_numbers: HashMap<String, f64>,
    overrides: Vec<(String, f64)>,
    warned: HashSet<String>,
    /// The last mesh computed by `Mesh N;` (or implicitly by `Save`).
    pub mesh: Option<(u8, FeMesh)>,
    /// Files written by `Save` (so the CLI does not overwrite them silently).
    pub saved: Vec<PathBuf>,
    dir_stack: Vec<PathBuf>,
    include_depth: usize,
    exited: bool,
    /// Gmsh options set by the script that harmesh accepts but ignores (reported once).
    ignored_options: Vec<String>,
    /// Every file the run has read (scripts, includes, merged meshes): no
    /// output may replace one of them.
    pub read_files: Vec<PathBuf>,
    /// Statements and loop iterations run so far (bounded, `limits`).
    steps: limits::Steps,
    mesher: Option<Mesher>,
}

const MAX_LOOP_ITERATIONS: usize = 10_000_000;

impl Evaluator {
    /// An interpreter with the command line's settings and an empty model.
    pub fn new(settings: &EvalSettings) -> Self {
        let mut vars = HashMap::new();
        for (n, v) in &settings.numbers {
            vars.insert(n.clone(), Value::Num(*v));
        }
        for (n, v) in &settings.strings {
            vars.insert(n.clone(), Value::Str(v.clone()));
        }
        let mut ev = Evaluator {
            model: Model::new(),
            vars,
            cli_numbers: settings.numbers.iter().cloned().collect(),
            overrides: settings.option_overrides.clone(),
            warned: HashSet::new(),
            mesh: None,
            saved: Vec::new(),
            dir_stack: Vec::new(),
            include_depth: 0,
            exited: false,
            ignored_options: Vec::new(),
            read_files: Vec::new(),
            steps: limits::Steps::default(),
            mesher: settings.mesher,
        };
        ev.apply_overrides();
        ev
    }

    /// The model meshed up to `dim` by the caller's mesher, for the statement
    /// at `sp`.
    fn mesh_model(&self, sp: &Span, dim: u8) -> Result<FeMesh> {
        let mesher = self.mesher.ok_or_else(|| {
            Error::script(
                sp,
                "this run does not mesh: `Mesh` and `Save` are not available here",
            )
            .with_hint("run the script with `harmesh script.geo -2`")
        })?;
        mesher(&self.model, dim).map_err(|err| err.within_statement(sp))
    }

    fn apply_overrides(&mut self) {
        for (name, v) in self.overrides.clone() {
            self.model
                .options
                .set(&name, OptValue::Num(v))
                .expect("override options are known");
        }
    }

    /// Run a script file.
    pub fn run_file(&mut self, path: &Path) -> Result<()> {
        let bytes = std::fs::read(path)
            .map_err(|e| Error::input(path, None, format!("cannot read the script: {e}")))?;
        self.read_files.push(path.to_path_buf());
        let text = decode_script(path, bytes);
        self.run_source(path, text)
    }

    /// Run script text as if read from `path` (relative paths resolve against its directory).
    pub fn run_source(&mut self, path: &Path, text: String) -> Result<()> {
        let file = Arc::new(SourceFile {
            path: path.to_path_buf(),
            text,
        });
        let stmts = parser::parse_script(file)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        self.dir_stack.push(dir);
        let r = self.block(&stmts);
        self.dir_stack.pop();
        if self.dir_stack.is_empty() && !self.ignored_options.is_empty() {
            log::warn(&format!(
                "accepted for Gmsh compatibility, no effect in harmesh: {}",
                self.ignored_options.join(", ")
            ));
            self.ignored_options.clear();
        }
        r
    }

    fn dir(&self) -> PathBuf {
        self.dir_stack.last().cloned().unwrap_or_default()
    }

    fn resolve(&self, p: &str) -> PathBuf {
        let path = Path::new(p);
        if path.is_absolute() {
            path.to_path_buf()
        } else {
            self.dir().join(path)
        }
    }

    pub(super) fn warn_once(&mut self, key: &str, msg: &str) {
        if self.warned.insert(key.to_string()) {
            log::warn(msg);
        }
    }

    fn block(&mut self, stmts: &[Stmt]) -> Result<()> {
        for s in stmts {
            if self.exited {
                return Ok(());
            }
            self.stmt(s)?;
        }
        Ok(())
    }

    // ---- statements --------------------------------------------------------

    fn stmt(&mut self, s: &Stmt) -> Result<()> {
        let sp = &s.span;
        self.steps.take(sp)?;
        match &s.kind {
            StmtKind::Merge(e) => {
                let name = self.string(e)?;
                let path = self.resolve(&name);
                self.merge(&path).map_err(|err| err.within_statement(sp))?;
            }
            StmtKind::Include(e) => {
                let name = self.string(e)?;
                let path = self.resolve(&name);
                if self.include_depth > 64 {
                    return Err(Error::script(sp, "Include nested more than 64 levels (recursive Include?)"));
                }
                self.include_depth += 1;
                let r = self.run_file(&path).map_err(|err| match err {
                    Error::Input { .. } => err.within_statement(sp),
                    other => other,
                });
                self.include_depth -= 1;
                r?;
            }
            StmtKind::Compound { kind, tag, members } => self.compound(sp, *kind, tag.as_ref(), members)?,
            StmtKind::SurfaceLoop { tag, surfaces } => {
                let t = self.tag(tag)?;
                let list = self.tags(surfaces)?;
                for &s in &list {
                    if !self.model.has_entity(2, s.abs()) {
                        return Err(Error::script(&surfaces.span, format!("Surface {} does not exist", s.abs()))
                            .with_hint(self.existing_hint(2)));
                    }
                }
                self.model.surface_loops.insert(t, list);
            }
            StmtKind::Volume { tag, loops } => {
                let t = self.tag(tag)?;
                let list = self.tags(loops)?;
                for &l in &list {
                    if !self.model.surface_loops.contains_key(&l.abs()) {
                        return Err(Error::script(&loops.span, format!("Surface Loop {} does not exist", l.abs())));
                    }
                }
                self.model.volumes.insert(t, list);
            }
            StmtKind::Physical { kind, id, id2, op, entities } => {
                self.physical(*kind, id, id2.as_ref(), *op, entities)?
            }
            StmtKind::CreateTopology => self.create_topology(),
            StmtKind::ClassifySurfaces(args) => {
                let vals = args.iter().map(|a| self.num(a)).collect::<Result<Vec<_>>>()?;
                self.warn_once(
                    "classify",
                    "ClassifySurfaces: edges sharper than the angle are kept as feature lines, but each discrete surface stays one entity",
                );
                self.model.classify = Some(vals);
            }
            StmtKind::CreateGeometry => self.create_geometry(),
            StmtKind::CoherenceMesh => self.coherence(),
            StmtKind::FieldDefine { id, field_type } => self.field_define(sp, id, field_type)?,
            StmtKind::FieldOption { id, option, value } => self.field_option(sp, id, option, value)?,
            StmtKind::FieldRun(id) => self.field_run(sp, id)?,
            StmtKind::CurveLoop { tag, curves } => self.curve_loop(tag, curves)?,
            StmtKind::PlaneSurface { tag, loops } => self.plane_surface(tag, loops)?,
            StmtKind::PointDef { tag, coords } => self.point_def(tag, coords)?,
            StmtKind::BackgroundField(e) => {
                let t = self.tag(e)?;
                if !self.model.fields.contains_key(&t) {
                    return Err(Error::script(&e.span, format!("Field[{t}] is not defined")));
                }
                self.model.background_field = Some(t);
            }
            StmtKind::OptionAssign { name, op, value } => self.option_assign(sp, name, *op, value)?,
            StmtKind::Mesh(e) => {
                let d = self.num(e)?;
                if !(d == 1.0 || d == 2.0 || d == 3.0) {
                    return Err(Error::script(&e.span, format!("Mesh {d}: the dimension must be 1, 2 or 3")));
                }
                let mesh = self.mesh_model(sp, d as u8)?;
                self.mesh = Some((d as u8, mesh));
            }
            StmtKind::Save(e) => {
                let name = self.string(e)?;
                let path = self.resolve(&name);
                let fmt = Format::from_path(&path, self.model.options.num("Mesh.MshFileVersion")).ok_or_else(|| {
                    Error::script(&e.span, format!("cannot tell the format of '{name}'"))
                        .with_hint("use a .msh, .stl or .vtk file name")
                })?;
                if let Some(input) = self.read_files.iter().find(|f| io::same_file(&path, f)) {
                    return Err(Error::script(
                        &e.span,
                        format!("Save '{name}' would overwrite {}, which this run reads", input.display()),
                    )
                    .with_hint("save under another name"));
                }
                io::check_output(&path, &[], "Save").map_err(|err| err.within_statement(sp))?;
                if self.mesh.is_none() {
                    log::info("Save without a mesh: meshing in 2-D first");
                    let mesh = self.mesh_model(sp, 2)?;
                    self.mesh = Some((2, mesh));
                }
                let (_, mesh) = self.mesh.as_ref().unwrap();
                io::write_mesh(mesh, &path, fmt).map_err(|err| err.within_statement(sp))?;
                log::info(&format!("Wrote '{}'", path.display()));
                self.saved.push(path);
            }
            StmtKind::Printf { args, redirect } => {
                let text = self.sprintf(sp, args)?;
                match redirect {
                    None => println!("{text}"),
                    Some((append, target)) => {
                        let name = self.string(target)?;
                        let path = self.resolve(&name);
                        if let Some(input) = self.read_files.iter().find(|f| io::same_file(&path, f)) {
                            return Err(Error::script(
                                &target.span,
                                format!("Printf > '{name}' would overwrite {}, which this run reads", input.display()),
                            )
                            .with_hint("write to another file"));
                        }
                        // '>>' keeps what is there; either way the file is replaced whole, atomically
                        let regular = std::fs::metadata(&path).is_ok_and(|m| m.is_file());
                        let mut content = if *append && regular {
                            match std::fs::read(&path) {
                                Ok(old) => old,
                                Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
                                Err(e) => {
                                    return Err(Error::script(&target.span, format!("cannot read '{}': {e}", path.display())))
                                }
                            }
                        } else {
                            Vec::new()
                        };
                        content.extend_from_slice(text.as_bytes());
                        content.push(b'\n');
                        io::write_atomic(&path, |w| w.write_all(&content)).map_err(|err| err.within_statement(sp))?;
                    }
                }
            }
            StmtKind::Exit => self.exited = true,
            StmtKind::DefineConstant(items) => {
                for (name, default) in items {
                    if let Some(v) = self.cli_numbers.get(name) {
                        self.vars.insert(name.clone(), Value::Num(*v));
                    } else if !self.vars.contains_key(name) {
                        let v = self.eval(default)?;
                        self.vars.insert(name.clone(), v);
                    }
                }
            }
            StmtKind::Assign { name, target, op, value } => self.assign(sp, name, target, *op, value)?,
            StmtKind::Increment { name, delta } => match self.vars.get_mut(name) {
                Some(Value::Num(x)) => *x += delta,
                _ => return Err(Error::script(sp, format!("'{name}' is not a numeric variable"))),
            },
            StmtKind::ForRange { start, end, step, body } => {
                let (a, b) = (self.num(start)?, self.num(end)?);
                let s = match step {
                    Some(e) => self.num(e)?,
                    None => 1.0,
                };
                for v in range_values(a, b, s).map_err(|m| Error::script(sp, m))? {
                    let _ = v;
                    self.steps.take(sp)?;
                    self.block(body)?;
                    if self.exited {
                        break;
                    }
                }
            }
            StmtKind::ForIn { var, list, body } => {
                let values = self.list(list)?;
                for v in values {
                    self.steps.take(sp)?;
                    self.vars.insert(var.clone(), Value::Num(v));
                    self.block(body)?;
                    if self.exited {
                        break;
                    }
                }
            }
            StmtKind::If { branches, otherwise } => {
                let mut done = false;
                for (cond, body) in branches {
                    if self.num(cond)? != 0.0 {
                        self.block(body)?;
                        done = true;
                        break;
                    }
                }
                if !done {
                    if let Some(body) = otherwise {
                        self.block(body)?;
                    }
                }
            }
            StmtKind::Unsupported(kw) => {
                return Err(Error::script(sp, format!("not supported: {kw}")).with_hint(
                    "harmesh meshes discrete geometry (Merge of STL files, Compound Surface, Surface Loop, Volume); \
                     Gmsh's CAD constructions are not available",
                ))
            }
        }
        Ok(())
    }

    fn existing_hint(&self, dim: u8) -> String {
        let tags = self.model.entity_tags(dim);
        if tags.is_empty() {
            "no entity of this dimension exists yet (Merge an STL file first)".into()
        } else {
            format!(
                "existing tags: {}",
                tags.iter()
                    .map(|t| t.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    }

    fn option_assign(&mut self, sp: &Span, name: &str, op: AssignOp, value: &Expr) -> Result<()> {
        let v = self.eval(value)?;
        let new = match (op, v) {
            (AssignOp::Set, Value::Num(x)) => OptValue::Num(x),
            (AssignOp::Set, Value::Str(s)) => OptValue::Str(s),
            (_, Value::List(_)) => {
                return Err(Error::script(
                    &value.span,
                    format!("option {name} takes a number or a string, not a list"),
                ))
            }
            (op, Value::Num(x)) => match self.model.options.get(name) {
                Some(OptValue::Num(old)) => OptValue::Num(apply_op(op, *old, x)),
                _ => return Err(Error::script(sp, format!("option {name} is not numeric"))),
            },
            (_, Value::Str(_)) => {
                return Err(Error::script(sp, "only '=' can assign a string option"))
            }
        };
        match self.model.options.set(name, new) {
            Ok(Effect::Used) => {}
            Ok(Effect::Ignored) => {
                if !self.ignored_options.iter().any(|n| n == name) {
                    self.ignored_options.push(name.to_string());
                }
            }
            Err(OptionError::Unknown) => {
                let sugg = options::suggestions(name);
                let e = Error::script(sp, format!("unknown option '{name}'"));
                return Err(if sugg.is_empty() {
                    e.with_hint("`harmesh --list-options` lists the options harmesh knows")
                } else {
                    e.with_hint(format!("did you mean {}?", sugg.join(" or ")))
                });
            }
            Err(OptionError::BadValue(why)) => return Err(Error::script(&value.span, why)),
            Err(OptionError::WrongType { expected }) => {
                return Err(Error::script(
                    &value.span,
                    format!("option {name} takes {expected}"),
                ))
            }
        }
        if name == "General.Verbosity" {
            if let Some(OptValue::Num(v)) = self.model.options.get(name) {
                log::set_verbosity(*v as u32);
            }
        }
        self.apply_overrides();
        Ok(())
    }

    fn assign(
        &mut self,
        sp: &Span,
        name: &str,
        target: &AssignTarget,
        op: AssignOp,
        value: &Expr,
    ) -> Result<()> {
        // `x = DefineNumber[...]` keeps a value given with -setnumber
        if let (ExprKind::DefineNumber(_), Some(v)) = (&value.kind, self.cli_numbers.get(name)) {
            self.vars.insert(name.to_string(), Value::Num(*v));
            return Ok(());
        }
        let v = self.eval(value)?;
        match target {
            AssignTarget::Plain | AssignTarget::WholeList => {
                let whole_list = matches!(target, AssignTarget::WholeList);
                let new = match (op, self.vars.get(name), v) {
                    (AssignOp::Set, _, Value::Num(x)) if whole_list => Value::List(vec![x]),
                    (AssignOp::Set, _, v) => v,
                    (op, Some(Value::Num(old)), Value::Num(x)) => Value::Num(apply_op(op, *old, x)),
                    (AssignOp::Add, Some(Value::List(old)), v) => {
                        let mut l = old.clone();
                        l.extend(self.value_to_list(&v, &value.span)?);
                        Value::List(l)
                    }
                    (AssignOp::Sub, Some(Value::List(old)), v) => {
                        let rm = self.value_to_list(&v, &value.span)?;
                        Value::List(old.iter().copied().filter(|x| !rm.contains(x)).collect())
                    }
                    (AssignOp::Add, None, v) if whole_list => {
                        Value::List(self.value_to_list(&v, &value.span)?)
                    }
                    (_, None, _) => {
                        return Err(Error::script(sp, format!("unknown variable '{name}'")))
                    }
                    (_, Some(old), v) => {
                        return Err(Error::script(
                            sp,
                            format!("cannot combine {} with {}", old.type_name(), v.type_name()),
                        ))
                    }
                };
                check_value_size(&new, sp)?;
                self.vars.insert(name.to_string(), new);
            }
            AssignTarget::Element(idx) => {
                let i = self.num(idx)?;
                let x = match v {
                    Value::Num(x) => x,
                    other => {
                        return Err(Error::script(
                            &value.span,
                            format!("a list element must be a number, got {}", other.type_name()),
                        ))
                    }
                };
                let list = match self
                    .vars
                    .entry(name.to_string())
                    .or_insert_with(|| Value::List(Vec::new()))
                {
                    Value::List(l) => l,
                    _ => return Err(Error::script(sp, format!("'{name}' is not a list"))),
                };
                if i < 0.0 || i.fract() != 0.0 || i as usize > list.len() {
                    return Err(Error::script(
                        &idx.span,
                        format!(
                            "index {i} out of range for list '{name}' of length {}",
                            list.len()
                        ),
                    ));
                }
                let i = i as usize;
                if i == list.len() {
                    list.push(x);
                } else {
                    list[i] = apply_op(op, list[i], x);
                }
            }
        }
        Ok(())
    }

    // ---- model operations --------------------------------------------------

    /// `Coherence Mesh;`: merge nodes that coincide (within Geometry.Tolerance of the model size).
    fn coherence(&mut self) {
        let diag = weld::bbox_diagonal(self.model.nodes.iter());
        let tol = self.model.options.num("Geometry.Tolerance") * diag;
        let w = weld::weld(&self.model.nodes, tol);
        let removed = self.model.nodes.len() - w.nodes.len();
        let map = w.corner_to_node;
        for s in self.model.surfaces.values_mut() {
            for t in s.triangles.iter_mut() {
                *t = t.map(|n| map[n as usize]);
            }
        }
        for c in self.model.curves.values_mut() {
            for n in c.nodes.iter_mut() {
                *n = map[*n as usize];
            }
        }
        self.model.nodes = w.nodes;
        log::info(&format!(
            "Coherence Mesh: {removed} duplicate node(s) merged"
        ));
    }

    // ---- expressions -------------------------------------------------------

    /// A variable's value (for tests and the CLI).
    pub fn var(&self, name: &str) -> Option<&Value> {
        self.vars.get(name)
    }
}

fn check_value_size(v: &Value, sp: &Span) -> Result<()> {
    match v {
        Value::Num(_) => Ok(()),
        Value::List(l) => limits::check_size(l.len(), 0, sp),
        Value::Str(s) => limits::check_size(0, s.len(), sp),
    }
}

fn to_tag(x: f64, sp: &Span) -> Result<Tag> {
    if x.fract() != 0.0 || x.abs() > i32::MAX as f64 || x == 0.0 {
        return Err(Error::script(
            sp,
            format!("{x} is not a valid tag (tags are non-zero integers)"),
        ));
    }
    Ok(x as Tag)
}

/// The tag an entity, loop, field or group is defined with: a positive
/// integer (a sign only orients a reference to one).
fn defined_tag(x: f64, sp: &Span) -> Result<Tag> {
    let t = to_tag(x, sp)?;
    if t < 0 {
        return Err(Error::script(
            sp,
            format!("{t} is not a valid tag here: a defined tag is a positive integer"),
        )
        .with_hint(
            "a minus sign orients a surface where it is used, e.g. Surface Loop(1) = {-2, 3};",
        ));
    }
    Ok(t)
}

fn apply_op(op: AssignOp, old: f64, x: f64) -> f64 {
    match op {
        AssignOp::Set => x,
        AssignOp::Add => old + x,
        AssignOp::Sub => old - x,
        AssignOp::Mul => old * x,
        AssignOp::Div => old / x,
    }
}

/// `a:b:s` inclusive of `b` (with a little tolerance for floating-point steps).
fn range_values(a: f64, b: f64, s: f64) -> std::result::Result<Vec<f64>, String> {
    if s == 0.0 || !s.is_finite() {
        return Err("a range step must be non-zero".into());
    }
    let n = ((b - a) / s + 1e-10).floor();
    if n < 0.0 {
        return Ok(Vec::new());
    }
    if n >= MAX_LOOP_ITERATIONS as f64 {
        return Err(format!(
            "range {a}:{b}:{s} has more than {MAX_LOOP_ITERATIONS} values"
        ));
    }
    Ok((0..=n as usize).map(|i| a + i as f64 * s).collect())
}

/// Check a MathEval expression now, so that its errors point at the script.
fn check_math_eval(f: &str, value: &Expr) -> Result<()> {
    let relocate = |err: Error| match err {
        Error::Script {
            span,
            message,
            hint,
        } => {
            // point inside the string literal when the value is a literal
            let offset = if matches!(value.kind, ExprKind::Str(_)) {
                value.span.start + 1
            } else {
                value.span.start
            };
            Error::Script {
                span: Span {
                    file: value.span.file.clone(),
                    start: offset + span.start.min(f.len()),
                    end: offset + span.end.min(f.len()),
                },
                message: format!("in MathEval expression: {message}"),
                hint,
            }
        }
        other => other,
    };
    super::matheval::MathEval::compile(f)
        .map(|_| ())
        .map_err(relocate)
}

/// A script's text: UTF-8, or else read as Latin-1 (as Gmsh reads any bytes),
/// with a warning naming the first line that is not UTF-8.
fn decode_script(path: &Path, bytes: Vec<u8>) -> String {
    match String::from_utf8(bytes) {
        Ok(text) => text,
        Err(e) => {
            let bytes = e.into_bytes();
            let bad = std::str::from_utf8(&bytes)
                .err()
                .map_or(0, |e| e.valid_up_to());
            let line = 1 + bytes[..bad].iter().filter(|&&b| b == b'\n').count();
            log::warn(&format!(
                "{}:{line}: not UTF-8; the script is read as Latin-1",
                path.display()
            ));
            bytes.iter().map(|&b| b as char).collect()
        }
    }
}

/// Tags as "1, 2, 3".
fn join_tags(tags: &[Tag]) -> String {
    tags.iter()
        .map(|t| t.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}
