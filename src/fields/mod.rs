//! Size fields as Gmsh defines them (`Field[n] = Type; Field[n].Option = ...;`):
//! each field is a function of the point, built from its options and the
//! model; `Background Field = n;` makes one of them the mesh size
//! (`remesh::size`, which clamps it to Mesh.MeshSizeMin/Max and scales it).
//!
//! - `MathEval`: an expression in x, y, z and other fields `F<n>` (`expression.rs`).
//! - `Distance`: the distance to points, curves and surfaces (`distance.rs`).
//! - `Threshold`: a size ramped between two distances (`threshold.rs`).
//! - `Box`, `Ball`, `Cylinder`: one value inside a region, another outside
//!   (`regions.rs`).
//! - `Min`, `Max`, `Restrict`: fields combined, or limited to some entities
//!   (`combine.rs`).
//! - `Centerline`: 2πr / nbPoints, r the vessel radius at the nearest point of
//!   the vessel's centerlines (`centerline.rs`).
//!
//! Options keep Gmsh 4's names and defaults; Gmsh's older names (`IField`,
//! `LcMin`, `NodesList`, ...) are read as the new ones (`ALIASES`).
//! A field is built for a [`Context`], the entity being meshed, because a
//! `Restrict` field is its input field on some entities only.

pub(crate) mod centerline;
mod combine;
mod distance;
mod expression;
mod regions;
mod threshold;

use crate::diag::{Error, Result};
use crate::model::{FieldValue, Model, Point, Tag};

/// Gmsh's "no size here" (`MAX_LC`): the value of a region field's default
/// `VIn`/`VOut`, of `Min` over nothing and of `Restrict` off its entities.
pub const MAX_LC: f64 = 1e22;

/// A field's value at a point: a length, or any number for a field that
/// only feeds another; not necessarily positive or finite.
pub trait Field: Sync + Send {
    fn value(&self, p: Point) -> f64;
}

/// What is being meshed where a field is evaluated.
#[derive(Debug, Clone, PartialEq)]
pub enum Context {
    /// No entity in particular (Gmsh evaluates a `Restrict` field's input
    /// there): the size checks and estimates.
    Anywhere,
    /// Surfaces (discrete surfaces, the compound over them, a plane surface).
    Surfaces(Vec<Tag>),
    /// A line bounding these surfaces.
    BoundaryOf(Vec<Tag>),
}

/// An option of a field type: name, default, what it does.
pub type FieldOption = (&'static str, &'static str, &'static str);

const MATH_EVAL: &[FieldOption] = &[(
    "F",
    "",
    "the size as an expression in x, y, z and F1, F2, ... (other fields)",
)];

/// The field types harmesh knows, with their options.
pub const KNOWN: &[(&str, &[FieldOption])] = &[
    ("MathEval", MATH_EVAL),
    ("Distance", distance::OPTIONS),
    ("Threshold", threshold::OPTIONS),
    ("Box", regions::BOX),
    ("Ball", regions::BALL),
    ("Cylinder", regions::CYLINDER),
    ("Min", combine::MIN_MAX),
    ("Max", combine::MIN_MAX),
    ("Restrict", combine::RESTRICT),
    ("Centerline", centerline::OPTIONS),
];

/// Older option names Gmsh still reads: (field type, old name, name).
pub const ALIASES: &[(&str, &str, &str)] = &[
    ("Distance", "NodesList", "PointsList"),
    ("Distance", "EdgesList", "CurvesList"),
    ("Distance", "FacesList", "SurfacesList"),
    ("Distance", "NNodesByEdge", "Sampling"),
    ("Distance", "NumPointsPerCurve", "Sampling"),
    ("Threshold", "IField", "InField"),
    ("Threshold", "LcMin", "SizeMin"),
    ("Threshold", "LcMax", "SizeMax"),
    ("Restrict", "IField", "InField"),
    ("Restrict", "VerticesList", "PointsList"),
    ("Restrict", "EdgesList", "CurvesList"),
    ("Restrict", "FacesList", "SurfacesList"),
    ("Restrict", "RegionsList", "VolumesList"),
];

/// The option names of a field type, if harmesh knows the type.
pub fn options_of(kind: &str) -> Option<Vec<&'static str>> {
    KNOWN
        .iter()
        .find(|(k, _)| *k == kind)
        .map(|(_, o)| o.iter().map(|o| o.0).collect())
}

/// The name an option is stored under: its own, or the one an older name
/// stands for (`None` for an option the type does not have).
pub fn canonical_option(kind: &str, name: &str) -> Option<&'static str> {
    let own = options_of(kind)?.into_iter().find(|o| *o == name);
    own.or_else(|| {
        ALIASES
            .iter()
            .find(|(k, old, _)| *k == kind && *old == name)
            .map(|a| a.2)
    })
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

/// The numeric default of option `name` among a field type's `options`
/// (a name that has none is a bug of the tables, not of the script).
pub(crate) fn default_num(options: &[FieldOption], name: &str) -> f64 {
    options
        .iter()
        .find(|o| o.0 == name)
        .and_then(|o| o.1.parse().ok())
        .unwrap_or_else(|| panic!("field option {name} has no numeric default"))
}

/// The options of one field, with the defaults of its type.
pub(crate) struct Options<'a> {
    pub tag: Tag,
    kind: &'static [FieldOption],
    values: &'a indexmap::IndexMap<String, FieldValue>,
}

impl<'a> Options<'a> {
    pub fn num(&self, name: &str) -> f64 {
        match self.values.get(name) {
            Some(FieldValue::Num(x)) => *x,
            Some(FieldValue::List(l)) if l.len() == 1 => l[0],
            _ => default_num(self.kind, name),
        }
    }

    /// A list of tags (empty when not set).
    pub fn tags(&self, name: &str) -> Result<Vec<Tag>> {
        let list = match self.values.get(name) {
            None => return Ok(Vec::new()),
            Some(FieldValue::Num(x)) => vec![*x],
            Some(FieldValue::List(l)) => l.clone(),
            Some(FieldValue::Str(_)) => {
                return Err(Error::other(format!(
                    "Field[{}].{name} must be a list of tags, not a string",
                    self.tag
                )))
            }
        };
        list.iter()
            .map(|&x| {
                if x.fract() == 0.0 && x.abs() <= i32::MAX as f64 {
                    Ok(x as Tag)
                } else {
                    Err(Error::other(format!(
                        "Field[{}].{name}: {x} is not a tag",
                        self.tag
                    )))
                }
            })
            .collect()
    }

    pub fn is_set(&self, name: &str) -> bool {
        self.values.contains_key(name)
    }

    pub fn string(&self, name: &str) -> Option<&str> {
        match self.values.get(name) {
            Some(FieldValue::Str(s)) => Some(s),
            _ => None,
        }
    }
}

/// Builds fields for one context, following references between fields.
pub(crate) struct Builder<'a> {
    pub model: &'a Model,
    pub context: &'a Context,
    /// The fields being built, outermost first (a cycle is an error).
    stack: Vec<Tag>,
}

impl<'a> Builder<'a> {
    pub fn options(&self, tag: Tag) -> Result<(&'a str, Options<'a>)> {
        let field = self
            .model
            .fields
            .get(&tag)
            .ok_or_else(|| Error::other(format!("Field[{tag}] is not defined")))?;
        let kind = KNOWN
            .iter()
            .find(|(k, _)| *k == field.kind)
            .map(|(_, o)| *o)
            .ok_or_else(|| {
                Error::other(format!(
                    "Field[{tag}]: type '{}' is not supported",
                    field.kind
                ))
            })?;
        Ok((
            field.kind.as_str(),
            Options {
                tag,
                kind,
                values: &field.options,
            },
        ))
    }

    /// Build field `tag`, which field `by` refers to.
    pub fn field(&mut self, tag: Tag, by: Option<Tag>) -> Result<Box<dyn Field>> {
        if self.stack.contains(&tag) {
            let path: Vec<String> = self
                .stack
                .iter()
                .chain([&tag])
                .map(|t| format!("Field[{t}]"))
                .collect();
            return Err(Error::other(format!(
                "fields refer to each other in a cycle: {}",
                path.join(" -> ")
            )));
        }
        if !self.model.fields.contains_key(&tag) {
            return Err(Error::other(match by {
                Some(b) => format!("Field[{b}] refers to Field[{tag}], which is not defined"),
                None => format!("Field[{tag}] is not defined"),
            }));
        }
        self.stack.push(tag);
        let built = self.build(tag);
        self.stack.pop();
        built
    }

    fn build(&mut self, tag: Tag) -> Result<Box<dyn Field>> {
        let (kind, options) = self.options(tag)?;
        match kind {
            "MathEval" => expression::build(self, &options),
            "Distance" => distance::build(self.model, &options),
            "Threshold" => threshold::build(self, &options),
            "Box" => Ok(Box::new(regions::BoxField::new(&options))),
            "Ball" => Ok(Box::new(regions::Ball::new(&options))),
            "Cylinder" => Ok(Box::new(regions::Cylinder::new(&options))),
            "Min" => combine::min_max(self, &options, false),
            "Max" => combine::min_max(self, &options, true),
            "Restrict" => combine::restrict(self, &options),
            "Centerline" => Ok(Box::new(centerline::CenterlineSize::new(self.model, tag)?)),
            other => Err(Error::other(format!(
                "Field[{tag}]: type '{other}' is not supported"
            ))),
        }
    }
}

/// Build field `tag` of the model for meshing in `context`.
pub fn build(model: &Model, tag: Tag, context: &Context) -> Result<Box<dyn Field>> {
    Builder {
        model,
        context,
        stack: Vec::new(),
    }
    .field(tag, None)
}

/// A field of the same value everywhere.
pub(crate) struct Constant(pub f64);

impl Field for Constant {
    fn value(&self, _: Point) -> f64 {
        self.0
    }
}
