//! The model graph built by a script: discrete surfaces from merged STL files,
//! discrete curves from `CreateTopology`, compounds, surface loops, volumes,
//! physical groups, size fields and the option table. Insertion order is kept
//! (`IndexMap`) so that output is deterministic and follows the script.

use std::path::PathBuf;

use indexmap::IndexMap;

use crate::options::Options;

/// The number of an entity (`Surface(100)`), negative for the reversed
/// orientation where a loop refers to it.
pub type Tag = i32;
pub use crate::mesh::vec3::Point;

/// A triangulated surface read from an input file (one STL solid).
#[derive(Debug, Clone)]
pub struct DiscreteSurface {
    /// Its tag, in merge order from 1.
    pub tag: Tag,
    /// Triangles as indices into `Model::nodes`.
    pub triangles: Vec<[u32; 3]>,
    /// The file it was merged from.
    pub source: PathBuf,
    /// The STL solid's name, or empty.
    pub solid_name: String,
    /// What cleaning on Merge fixed (and the non-manifold edges it left).
    pub clean_report: crate::mesh::clean::CleanReport,
}

/// A closed or open polyline on a discrete surface (a boundary loop found by
/// `CreateTopology`), as indices into `Model::nodes`.
#[derive(Debug, Clone)]
pub struct DiscreteCurve {
    /// Its tag.
    pub tag: Tag,
    /// The polyline's nodes in order (a closed one does not repeat the first).
    pub nodes: Vec<u32>,
    /// Whether the last node joins the first.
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

/// `Compound Surface`: surfaces remeshed together as one, across the edges
/// of their input triangulations.
#[derive(Debug, Clone)]
pub struct Compound {
    /// Its tag (for the in-place style, the first member's).
    pub tag: Tag,
    /// The surfaces it joins.
    pub members: Vec<Tag>,
    /// How the script spelled it.
    pub style: CompoundStyle,
    /// Set on the parts a compound is remeshed as when its surfaces meet at
    /// junctions (`remesh/multi/junctions.rs`): the compound they belong to.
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

/// `Physical Surface("wall", 1) = {100};`: entities saved under one number
/// and name, which solvers use for boundary conditions and materials.
#[derive(Debug, Clone)]
pub struct PhysicalGroup {
    /// Dimension of its entities.
    pub dim: u8,
    /// Its number.
    pub tag: Tag,
    /// Its name, when given.
    pub name: Option<String>,
    /// The elementary entities it holds.
    pub entities: Vec<Tag>,
}

/// A surface bounded by one curve loop, meshed in the plane the loop best
/// fits (or, where the loop is not planar, as the harmonic surface over it).
#[derive(Debug, Clone)]
pub struct PlaneSurface {
    /// Its tag.
    pub tag: Tag,
    /// The curve loop it is bounded by.
    pub curve_loop: Tag,
}

/// Layers of prisms grown from a meshed wall (the Centerline field's
/// `extrudeWall`, outward; harmesh's lumen boundary layer, inward): each
/// layer's thickness is a fraction of the local vessel radius.
#[derive(Debug, Clone)]
pub struct PrismLayers {
    /// The surfaces the layers grow from.
    pub wall: Vec<Tag>,
    /// The Centerline field that gives the radius.
    pub field: Tag,
    /// Away from the centerlines (a vessel wall) or towards them (the lumen).
    pub outward: bool,
    /// (layers, total thickness as a fraction of the radius), one entry per
    /// stack (Gmsh's first and second wall layer).
    pub stacks: Vec<(usize, f64)>,
    /// Each layer this much thicker than the one before (1: all equal).
    pub growth: f64,
    /// The surface the last layer ends on (the outer wall, or the lumen's
    /// inner wall, which then bounds the tetrahedra).
    pub far_surface: Tag,
    /// Per boundary curve of the wall, the surface of the prisms' sides there
    /// (a ring of quadrangles).
    pub rings: Vec<(Tag, Tag)>,
    /// The volume of the prisms.
    pub volume: Tag,
}

/// A size field (`Field[n] = MathEval; Field[n].F = "...";`).
#[derive(Debug, Clone)]
pub struct Field {
    /// Its number, `n` in `Field[n]`.
    pub tag: Tag,
    /// Its type as the script names it (`MathEval`, `Distance`, `Threshold`, ...).
    pub kind: String,
    /// Its options as assigned (`Field[n].F = ...`), in order.
    pub options: IndexMap<String, FieldValue>,
}

/// The value of a field option.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldValue {
    /// A number.
    Num(f64),
    /// A list of numbers (entity tags, points).
    List(Vec<f64>),
    /// A string (an expression, a file name).
    Str(String),
}

/// The model graph: every entity the script defined, the options and the
/// size fields, which the pipeline meshes.
#[derive(Debug, Default, Clone)]
pub struct Model {
    /// Node pool shared by all discrete surfaces and curves.
    pub nodes: Vec<Point>,
    /// The merged surfaces.
    pub surfaces: IndexMap<Tag, DiscreteSurface>,
    /// The curves `CreateTopology` found.
    pub curves: IndexMap<Tag, DiscreteCurve>,
    /// The compound surfaces.
    pub compounds: IndexMap<Tag, Compound>,
    /// `Compound Line(tag) = {curves}`: recorded, curves keep their own meshes.
    pub compound_curves: IndexMap<Tag, Vec<Tag>>,
    /// `Curve Loop(t) = {curves}`: signed curve tags, in order around the loop.
    pub curve_loops: IndexMap<Tag, Vec<Tag>>,
    /// `Plane Surface(t) = {loop}`: a surface meshed in the plane of its
    /// boundary (a cap over an opening), after the curves it is bounded by.
    pub plane_surfaces: IndexMap<Tag, PlaneSurface>,
    /// Signed surface tags (a negative tag means reversed orientation).
    pub surface_loops: IndexMap<Tag, Vec<Tag>>,
    /// `Volume(t) = {loops}`: the outer surface loop first, then cavities.
    pub volumes: IndexMap<Tag, Vec<Tag>>,
    /// The physical groups, in script order.
    pub physicals: Vec<PhysicalGroup>,
    /// The option table (`Mesh.MeshSizeMax` and the rest).
    pub options: Options,
    /// The size fields.
    pub fields: IndexMap<Tag, Field>,
    /// `Point(t) = {x, y, z};`: places that size fields refer to.
    pub points: IndexMap<Tag, Point>,
    /// `Background Field = n;`: the field that gives the mesh size.
    pub background_field: Option<Tag>,
    /// Arguments of `ClassifySurfaces{...}` (angle, boundary, forReparametrization, curveAngle).
    pub classify: Option<Vec<f64>>,
    /// Prism layers to grow once the surfaces are meshed (`vessel::layers`).
    pub prism_layers: Vec<PrismLayers>,
    /// The centerlines read for each Centerline field (`FileName`).
    pub centerlines: IndexMap<Tag, std::sync::Arc<crate::mesh::centerline::Centerlines>>,
    /// The size where no option or field gives one, before Mesh.MeshSizeMin/
    /// Max/Factor: Gmsh's 0.1 × the diagonal when `None`; a bare mesh file on
    /// the command line sets the size of about 50,000 triangles instead.
    pub default_size: Option<f64>,
}

impl Model {
    /// An empty model with Gmsh's default options.
    pub fn new() -> Self {
        Self::default()
    }

    /// Does an elementary entity of this dimension and tag exist?
    pub fn has_entity(&self, dim: u8, tag: Tag) -> bool {
        match dim {
            0 => self.points.contains_key(&tag),
            1 => self.curves.contains_key(&tag) || self.compound_curves.contains_key(&tag),
            2 => {
                self.surfaces.contains_key(&tag)
                    || self.compounds.contains_key(&tag)
                    || self.plane_surfaces.contains_key(&tag)
                    || self.layer_surfaces().contains(&tag)
            }
            _ => {
                self.volumes.contains_key(&tag) || self.prism_layers.iter().any(|l| l.volume == tag)
            }
        }
    }

    /// The surfaces prism layers make (far sides and rings).
    pub fn layer_surfaces(&self) -> Vec<Tag> {
        self.prism_layers
            .iter()
            .flat_map(|l| std::iter::once(l.far_surface).chain(l.rings.iter().map(|r| r.1)))
            .collect()
    }

    /// The next free volume tag.
    pub fn next_volume_tag(&self) -> Tag {
        self.volumes
            .keys()
            .copied()
            .chain(self.prism_layers.iter().map(|l| l.volume))
            .max()
            .unwrap_or(0)
            + 1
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
        out.extend(self.plane_surfaces.keys().copied());
        out.extend(self.layer_surfaces());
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

    /// One more than the largest surface tag in use.
    pub fn next_surface_tag(&self) -> Tag {
        self.surfaces
            .keys()
            .chain(self.compounds.keys())
            .chain(self.plane_surfaces.keys())
            .copied()
            .chain(self.layer_surfaces())
            .max()
            .unwrap_or(0)
            + 1
    }

    /// One more than the largest curve tag in use.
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
