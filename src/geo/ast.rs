//! The syntax tree of a .geo script, produced by `parser` and walked by `eval`.
//! Every node keeps its source span so that evaluation errors point at the script.

use crate::diag::Span;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EntityKind {
    Point,
    Curve,
    Surface,
    Volume,
}

impl EntityKind {
    pub fn dim(self) -> u8 {
        match self {
            EntityKind::Point => 0,
            EntityKind::Curve => 1,
            EntityKind::Surface => 2,
            EntityKind::Volume => 3,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            EntityKind::Point => "Point",
            EntityKind::Curve => "Curve",
            EntityKind::Surface => "Surface",
            EntityKind::Volume => "Volume",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    Or,
    And,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Add,
    Sub,
    Mul,
    Div,
    Mod,
    Pow,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnOp {
    Neg,
    Pos,
    Not,
}

#[derive(Debug, Clone)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Debug, Clone)]
pub enum ExprKind {
    Num(f64),
    Str(String),
    /// `{a, b:c, d:e:f}`
    List(Vec<ListItem>),
    Var(String),
    /// `name[args]` or `name(args)`: a built-in function or a list access.
    /// `args` is empty for `l[]`.
    Apply {
        name: String,
        args: Vec<Expr>,
    },
    /// `#l[]`
    ListLen(String),
    /// `Mesh.MeshSizeFactor` used as a value.
    OptionRef(String),
    /// `Surface{:}` (None) or `Surface{1,2}`.
    Selector(EntityKind, Option<Vec<Expr>>),
    /// `DefineNumber[default, attributes...]`: the attributes only matter to a GUI.
    DefineNumber(Box<Expr>),
    Unary(UnOp, Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Ternary(Box<Expr>, Box<Expr>, Box<Expr>),
}

#[derive(Debug, Clone)]
pub enum ListItem {
    Single(Expr),
    Range(Expr, Expr, Option<Expr>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AssignOp {
    Set,
    Add,
    Sub,
    Mul,
    Div,
}

/// The left-hand side of a variable assignment.
#[derive(Debug, Clone)]
pub enum AssignTarget {
    /// `x = ...`
    Plain,
    /// `x[] = ...` or `x() = ...`
    WholeList,
    /// `x[i] = ...`
    Element(Expr),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PhysicalOp {
    Set,
    Add,
    Remove,
}

#[derive(Debug, Clone)]
pub struct Stmt {
    pub kind: StmtKind,
    pub span: Span,
}

#[derive(Debug, Clone)]
pub enum StmtKind {
    Merge(Expr),
    Include(Expr),
    /// `Compound Surface(tag) = {list}` (tag Some) or `Compound Surface{list}` (tag None).
    Compound {
        kind: EntityKind,
        tag: Option<Expr>,
        members: Expr,
    },
    SurfaceLoop {
        tag: Expr,
        surfaces: Expr,
    },
    Volume {
        tag: Expr,
        loops: Expr,
    },
    Physical {
        kind: EntityKind,
        /// a number, a string, or (string, number)
        id: Expr,
        id2: Option<Expr>,
        op: PhysicalOp,
        entities: Expr,
    },
    CreateTopology,
    ClassifySurfaces(Vec<Expr>),
    CreateGeometry,
    CoherenceMesh,
    FieldDefine {
        id: Expr,
        field_type: String,
    },
    FieldOption {
        id: Expr,
        option: String,
        value: Expr,
    },
    BackgroundField(Expr),
    /// `Field[n].run;`: run a field's actions (the Centerline field's caps and layers).
    FieldRun(Expr),
    /// `Curve Loop(tag) = {curves};` (also `Line Loop`).
    CurveLoop {
        tag: Expr,
        curves: Expr,
    },
    /// `Point(tag) = {x, y, z};` or `{x, y, z, lc}`.
    PointDef {
        tag: Expr,
        coords: Expr,
    },
    /// `Plane Surface(tag) = {curve loops};`
    PlaneSurface {
        tag: Expr,
        loops: Expr,
    },
    OptionAssign {
        name: String,
        op: AssignOp,
        value: Expr,
    },
    Mesh(Expr),
    Save(Expr),
    Printf {
        args: Vec<Expr>,
        redirect: Option<(bool, Expr)>,
    },
    Exit,
    DefineConstant(Vec<(String, Expr)>),
    Assign {
        name: String,
        target: AssignTarget,
        op: AssignOp,
        value: Expr,
    },
    Increment {
        name: String,
        delta: f64,
    },
    ForRange {
        start: Expr,
        end: Expr,
        step: Option<Expr>,
        body: Vec<Stmt>,
    },
    ForIn {
        var: String,
        list: Expr,
        body: Vec<Stmt>,
    },
    If {
        branches: Vec<(Expr, Vec<Stmt>)>,
        otherwise: Option<Vec<Stmt>>,
    },
    /// A Gmsh construct harmesh recognises but does not implement.
    Unsupported(String),
}
