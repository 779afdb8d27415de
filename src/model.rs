//! The model graph built by a script: discrete surfaces from merged STL files,
//! discrete curves from `CreateTopology`, compounds, surface loops, volumes,
//! physical groups, size fields and the option table. Insertion order is kept
//! (`IndexMap`) so that output is deterministic and follows the script.

use std::path::PathBuf;

use indexmap::IndexMap;

use crate::options::Options;

pub type Tag = i32;
pub type Point = [f64; 3];

/// A triangulated surface read from an input file (one STL solid).
#[derive(Debug, Clone)]
pub struct DiscreteSurface {
    pub tag: Tag,
    /// Triangles as indices into `Model::nodes`.
    pub triangles: Vec<[u32; 3]>,
    pub source: PathBuf,
    pub solid_name: String,
    /// What cleaning on Merge fixed (and the non-manifold edges it left).
    pub clean_report: crate::mesh::clean::CleanReport,
}

/// A closed or open polyline on a discrete surface (a boundary loop found by
/// `CreateTopology`), as indices into `Model::nodes`.
#[derive(Debug, Clone)]
pub struct DiscreteCurve {
    pub tag: Tag,
    pub nodes: Vec<u32>,
    pub closed: bool,
    /// The discrete surfaces this curve bounds.
    pub surfaces: Vec<Tag>,
}

/// How the script spelled the compound, which decides which entity carries the new mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompoundStyle {
    /// `Compound Surface(100) = {1, 2};` (Gmsh 2.x): a new entity 100 replaces its members.
    NewEntity,
    /// `Compound Surface{1, 2};` or `ClassifySurfaces; CreateGeometry;` (Gmsh 4.x):
    /// the members are remeshed together and keep their tags.
    InPlace,
}

#[derive(Debug, Clone)]
pub struct Compound {
    pub tag: Tag,
    pub members: Vec<Tag>,
    pub style: CompoundStyle,
    /// Set on the parts a compound is remeshed as when its surfaces meet at
    /// junctions (`remesh/junctions.rs`): the compound they belong to.
    pub part_of: Option<Tag>,
}

impl Compound {
    /// How messages name it: `Compound Surface 100`, or for a part,
    /// `Compound Surface 100 (part {2})`.
    pub fn name(&self) -> String {
        match self.part_of {
            None => format!("Compound Surface {}", self.tag),
            Some(whole) => format!(
                "Compound Surface {whole} (part {{{}}})",
                self.members
                    .iter()
                    .map(Tag::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }
}

#[derive(Debug, Clone)]
pub struct PhysicalGroup {
    pub dim: u8,
    pub tag: Tag,
    pub name: Option<String>,
    pub entities: Vec<Tag>,
}

/// A size field (`Field[n] = MathEval; Field[n].F = "...";`).
#[derive(Debug, Clone)]
pub struct Field {
    pub tag: Tag,
    pub kind: String,
    pub options: IndexMap<String, FieldValue>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum FieldValue {
    Num(f64),
    List(Vec<f64>),
    Str(String),
}

#[derive(Debug, Default, Clone)]
pub struct Model {
    /// Node pool shared by all discrete surfaces and curves.
    pub nodes: Vec<Point>,
    pub surfaces: IndexMap<Tag, DiscreteSurface>,
    pub curves: IndexMap<Tag, DiscreteCurve>,
    pub compounds: IndexMap<Tag, Compound>,
    /// `Compound Line(tag) = {curves}`: recorded, curves keep their own meshes.
    pub compound_curves: IndexMap<Tag, Vec<Tag>>,
    /// Signed surface tags (a negative tag means reversed orientation).
    pub surface_loops: IndexMap<Tag, Vec<Tag>>,
    pub volumes: IndexMap<Tag, Vec<Tag>>,
    pub physicals: Vec<PhysicalGroup>,
    pub options: Options,
    pub fields: IndexMap<Tag, Field>,
    pub background_field: Option<Tag>,
    /// Arguments of `ClassifySurfaces{...}` (angle, boundary, forReparametrization, curveAngle).
    pub classify: Option<Vec<f64>>,
    /// The size where no option or field gives one, before Mesh.MeshSizeMin/
    /// Max/Factor: Gmsh's 0.1 × the diagonal when `None`; a bare mesh file on
    /// the command line sets the size of about 50,000 triangles instead.
    pub default_size: Option<f64>,
}

impl Model {
    pub fn new() -> Self {
        Self::default()
    }

    /// Does an elementary entity of this dimension and tag exist?
    pub fn has_entity(&self, dim: u8, tag: Tag) -> bool {
        match dim {
            0 => false,
            1 => self.curves.contains_key(&tag) || self.compound_curves.contains_key(&tag),
            2 => self.surfaces.contains_key(&tag) || self.compounds.contains_key(&tag),
            _ => self.volumes.contains_key(&tag),
        }
    }

    /// Tags of the surfaces a user sees: discrete surfaces not absorbed into a
    /// Gmsh 2.x compound, and the compounds themselves (what `Surface{:}` returns).
    pub fn visible_surfaces(&self) -> Vec<Tag> {
        let hidden: Vec<Tag> = self
            .compounds
            .values()
            .filter(|c| c.style == CompoundStyle::NewEntity)
            .flat_map(|c| c.members.iter().copied())
            .collect();
        let mut out: Vec<Tag> = self
            .surfaces
            .keys()
            .copied()
            .filter(|t| !hidden.contains(t))
            .collect();
        out.extend(
            self.compounds
                .values()
                .filter(|c| c.style == CompoundStyle::NewEntity)
                .map(|c| c.tag),
        );
        out
    }

    /// All tags in use for a dimension (for `Curve{:}` etc.).
    pub fn entity_tags(&self, dim: u8) -> Vec<Tag> {
        match dim {
            0 => Vec::new(),
            1 => self
                .curves
                .keys()
                .chain(self.compound_curves.keys())
                .copied()
                .collect(),
            2 => self.visible_surfaces(),
            _ => self.volumes.keys().copied().collect(),
        }
    }

    pub fn next_surface_tag(&self) -> Tag {
        self.surfaces
            .keys()
            .chain(self.compounds.keys())
            .copied()
            .max()
            .unwrap_or(0)
            + 1
    }

    pub fn next_curve_tag(&self) -> Tag {
        self.curves
            .keys()
            .chain(self.compound_curves.keys())
            .copied()
            .max()
            .unwrap_or(0)
            + 1
    }

    /// The next free physical tag (Gmsh numbers named groups after the largest tag in use).
    pub fn next_physical_tag(&self) -> Tag {
        self.physicals.iter().map(|p| p.tag).max().unwrap_or(0) + 1
    }

    /// Which compound (if any) a discrete surface belongs to.
    pub fn compound_of(&self, surface: Tag) -> Option<&Compound> {
        self.compounds
            .values()
            .find(|c| c.members.contains(&surface))
    }
}
