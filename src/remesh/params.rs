//! Every threshold of the remesher, once, with the reason for its value, by
//! stage: the charts, the first mesh, the size field, the loop that judges
//! each mesh, the optimiser. Lengths are in units of δ (the local mesh
//! size) unless said; κ is the brief's triangle quality, γ the tetrahedron
//! quality.

/// The κ the brief asks of every output triangle (its minimum target): the
/// moves that may lower a face's κ keep it at least this high, and faces
/// still below it get the last repair.
pub(crate) const KAPPA_TARGET: f64 = 0.7;

/// The κ a split may leave for the moves after it to mend: lower, one face
/// stays poor after every later move.
pub(crate) const KAPPA_TEMPORARY: f64 = 0.3;

// -- charts: features and the coarse copy (`charts/`) ---------------------

/// The cell of the closest-point grid over the input, × δ: small enough
/// that a query near a node looks at a few input triangles.
pub(crate) const PROJECTOR_CELL: f64 = 0.125;
/// Sharp edges whose length × δ covers more than this share of the area are
/// not creases but noise at a finer scale than δ (the staircase of marching
/// cubes has a 90° edge on every voxel step).
pub(crate) const MAX_FEATURE_COVER: f64 = 0.2;
/// A crease shorter than this × δ is left open: the rim of a thin plate
/// hovering about the feature angle breaks into dozens of fragments of a
/// few δ, and joining those makes a net of lines whose corners cost κ; a
/// rounded crease of a few δ costs less.
pub(crate) const MIN_CREASE: f64 = 20.0;
/// A crease's gap is closed only along a path at most this × its length.
pub(crate) const CREASE_MAX_GAP: f64 = 0.5;
/// Inputs of fewer triangles are charted as they are (their atlas costs
/// less than a copy would).
pub(crate) const COARSE_MIN_TRIANGLES: usize = 20_000;
/// The copy's edges are at most this × δ: its faces then bend away from the
/// surface by a quarter of what the output's own faces do.
pub(crate) const COARSE_EDGE: f64 = 1.0;
/// The copy stands within this × the Hausdorff target of the input's
/// planes: a segmentation's staircase (a voxel high) may become its mean
/// surface, a thin wall's two sides stay apart.
pub(crate) const COARSE_ERROR: f64 = 0.25;
/// A copy keeping more than this fraction of the triangles is not used:
/// it saves little of the atlas's time, and a first mesh seeded on a copy
/// needs more of the optimiser than one seeded on the input.
pub(crate) const COARSE_MAX_KEPT: f64 = 0.5;

// -- the first mesh (`initial/`) ------------------------------------------

/// Poisson-disk samples stand at least this × δ apart: a maximal sampling
/// then has its neighbours about δ apart, the first mesh's edges near the
/// target.
pub(crate) const SAMPLE_SPACING: f64 = 0.8;
/// Candidates per δ² of area: enough for a nearly maximal sampling.
pub(crate) const SAMPLE_CANDIDATE_DENSITY: f64 = 12.0;
/// Rounds of `initial::unfold_samples` before the mesh is taken as it is.
pub(crate) const MAX_UNFOLD_ROUNDS: usize = 4;

// -- the size field (`size/`) ---------------------------------------------

/// Gmsh's size where no option or field gives one: this × the diagonal
/// of the model's bounding box.
pub(crate) const GMSH_DEFAULT_SIZE: f64 = 0.1;
/// Curvature and wall thickness never ask for less than this × δ before a
/// corrective pass (a noisy input's curvature would otherwise refine
/// without end).
pub(crate) const CURVATURE_FLOOR: f64 = 0.25;
/// A corrective pass (thin walls, missed input) may go down to this × δ:
/// a pit of the input one voxel wide and most of δ deep is followed deep
/// enough only by triangles smaller than δ/4.
pub(crate) const REFINE_FLOOR: f64 = 0.125;
/// Triangles a bare mesh file is remeshed to when no size is given.
pub(crate) const BARE_FILE_TRIANGLES: f64 = 50_000.0;
/// Largest growth of the size per unit distance.
pub(crate) const SIZE_GRADATION: f64 = 0.3;
/// `shrink_at` changes a node only when the size drops below this × the
/// current one (a smaller step would remesh for nothing).
pub(crate) const SHRINK_AT_LEAST: f64 = 0.95;
/// Hits on triangles whose normal makes cos > this with the node's normal
/// are not the far face of a wall.
pub(crate) const WALL_FACING_BACK_COS: f64 = -0.5;
/// The mesh keeps to the input as it would at δ = this × the input's
/// bounding-box diagonal where δ is larger (`optimise::Optimiser::fidelity_size`).
pub(crate) const FIDELITY_DIAGONAL_FRACTION: f64 = 0.01;
/// The passes never aim closer than this × δ: at a size far above 1 % of
/// the diagonal (Gmsh's default, 10 %), half a percent of the diagonal
/// would be δ/20, and every curved surface would be meshed at δ/4, far
/// finer than asked.
pub(crate) const FIDELITY_CLOSEST: f64 = 0.2;
/// Where the input stands off by more than this fraction of the Hausdorff
/// target, the size is lowered to bring it there, so that the judge's
/// samples between the measured points stay within the target.
pub(crate) const FIDELITY_TOLERANCE: f64 = 0.8;
/// At most this many lattice steps along an input triangle's edge (a huge
/// triangle on a flat face need not be sampled finely).
pub(crate) const FIDELITY_MAX_LATTICE: usize = 16;
/// `surely_close` vouches for a triangle only within this fraction of the
/// tolerance at its corner, so that a tolerance falling by up to a tenth
/// across one input triangle (a graded size field) is still kept.
pub(crate) const SURELY_CLOSE_MARGIN: f64 = 0.9;

// -- judging a mesh and bounding the next (`control/`) --------------------

/// Wedges between two faces sharper than this (degrees) fail a mesh.
pub(crate) const WEDGE_FLOOR_DEG: f64 = 10.0;
/// A mesh whose worst triangle is under this κ ranks below one that is not.
pub(crate) const RANK_KAPPA_FLOOR: f64 = 0.65;
/// The walls bounded after a failure are those that come within this × δ
/// of where the mesh failed.
pub(crate) const WALL_REACH: f64 = 1.0;

// -- after the optimiser (`surface.rs`) -----------------------------------

/// Input nodes farther than this × δ from the optimised mesh are snapped to.
pub(crate) const SNAP_INPUT_BEYOND: f64 = 0.3;
/// Rounds of `Optimiser::untangle` (each relaxes the crossing faces' nodes,
/// removes pocket tips and collapses their short edges).
pub(crate) const UNTANGLE_ROUNDS: usize = 4;

// -- the optimiser (`optimise/`): splits and snaps towards missed input --

/// An input point this far from the mesh, with no node to snap to it, gets
/// a node nearer by: the face above it is split (the Hausdorff budget is
/// δ/2, and this leaves a margin).
pub(crate) const SPLIT_FOR_FAR_INPUT: f64 = 0.45;
/// At most this many such splits per mesh face and round, so that a round
/// stays a local change.
pub(crate) const FAR_SPLITS_PER_FACE: f64 = 0.0005;
/// The new faces of such a split keep at least this κ.
pub(crate) const FAR_SPLIT_MIN_KAPPA: f64 = KAPPA_TEMPORARY;

/// Faces whose centroid or edge midpoints stand this far (× the fidelity
/// size, where δ exceeds it) off the input are split
/// (`split_deviating_faces`).
pub(crate) const SPLIT_FOR_DEVIATION: f64 = 0.45;
/// At most this many such splits per face and round.
pub(crate) const DEVIATION_SPLITS_PER_FACE: f64 = 0.01;
/// Deviating faces are split only where δ exceeds the fidelity size by
/// this factor (below it, the sizing rounds keep the faces close).
pub(crate) const FIDELITY_MARGIN: f64 = 1.1;
/// The new faces of such a split keep at least this κ.
pub(crate) const DEVIATION_SPLIT_MIN_KAPPA: f64 = KAPPA_TEMPORARY;
/// New faces meet their neighbours at no wedge sharper than 60° (the
/// cosine of the angle between the normals of two faces that share an
/// edge): sharper wedges make slivers in the volume.
pub(crate) const SHARP_WEDGE_COS: f64 = -0.5;

/// A snap to a far input node must leave its star at least this good.
pub(crate) const SNAP_MIN_KAPPA: f64 = KAPPA_TARGET;
/// How far a snapped node may move from the input point it was pulled
/// onto: that point then stays within this distance of the mesh.
pub(crate) const TETHER: f64 = 0.2;

// -- untangling ----------------------------------------------------------

/// `dissolve_crossings`: how many forced collapses it may try ...
pub(crate) const DISSOLVE_ATTEMPTS: usize = 40;
/// ... the κ the merged node's faces must keep (a last resort: lower than
/// any other move's floor) ...
pub(crate) const DISSOLVE_MIN_KAPPA: f64 = 0.2;
/// ... and how far the nodes around a dissolved crossing may move afterwards.
pub(crate) const DISSOLVE_TETHER: f64 = 0.05;

// -- every move ------------------------------------------------------------

/// Faces of a new configuration keep (roughly) the orientation of the old:
/// the cosine between old and new normals stays above this.
pub(crate) const MIN_NORMAL_COS: f64 = 0.5;
/// A new face faces the way the input does under it: the cosine between
/// its normal and the summed input normals of its free corners
/// (`Optimiser::input_cos`) stays at least this (0: not turned over).
pub(crate) const MIN_INPUT_NORMAL_COS: f64 = 0.0;
/// A flip may not make an edge whose midpoint stands off the input by more
/// than this × δ as asked (the chordal error the size field allows,
/// `Mesh.RemeshChordalError`'s default), unless the edge it replaces stood
/// off by more (`flip_keeps_to_input`).
pub(crate) const FLIP_STANDOFF: f64 = 0.1;

// -- quality -------------------------------------------------------------

/// A node of valence 3 whose tetrahedron with its ring has γ below this is
/// removed (`remove_valence_three`): TetGen fills the rest with γ above
/// the volume target.
pub(crate) const SHARP_CORNER_GAMMA: f64 = 0.3;
/// Below this star κ, quality smoothing also tries moving a node towards
/// the apex that makes its worst face equilateral; above it, such moves
/// trade the other faces for the worst and lower the mean.
pub(crate) const WORST_FACE_KAPPA: f64 = KAPPA_TARGET;

// -- inserting input points the mesh misses (`far_insert.rs`) -------------

/// The new faces of an insertion keep at least this κ (a margin over the
/// minimum of 0.65 for the moves that follow).
pub(crate) const INSERT_MIN_KAPPA: f64 = KAPPA_TARGET;
/// New faces meet their neighbours at no wedge sharper than 20° (cosine of
/// the angle between their normals): the walls of a crevice narrower than
/// δ meet at its bottom at less than the other moves' 60°.
pub(crate) const INSERT_WEDGE_COS: f64 = -0.94;
/// No node of the mesh may lie within this × the local size of a new one:
/// two pits pressed into a wall from both sides would leave it too thin
/// between them for any good tetrahedron.
pub(crate) const MIN_GAP: f64 = 0.25;
/// At most this many rounds of measuring and inserting.
pub(crate) const INSERT_ROUNDS: usize = 6;
/// An insertion whose worst new face is below `INSERT_MIN_KAPPA` but at
/// least this is tried with a repair of its ring (relaxation and flips).
pub(crate) const REPAIR_MIN_KAPPA: f64 = KAPPA_TEMPORARY;
/// Relaxation and flip sweeps over the ring of a repaired insertion.
pub(crate) const REPAIR_ROUNDS: usize = 3;

// -- the last repair of the worst faces (`worst_repair.rs`) ---------------

/// Faces below this κ get the repair (a face just above the minimum of
/// 0.65 is worth mending too).
pub(crate) const REPAIR_BELOW: f64 = KAPPA_TARGET;
/// Sweeps over the bad faces (each repairs what it can, worst first).
pub(crate) const WORST_REPAIR_ROUNDS: usize = 3;
/// The distances a repair may reach, as a fraction of the Hausdorff
/// target: room for the samples the judge takes and this step does not
/// (those here are a quarter of the target apart).
pub(crate) const WORST_REPAIR_MARGIN: f64 = 0.9;
/// Input points are measured against the rest of the mesh up to this ×
/// the target (where two walls of a thin part are closer than the target,
/// the faces that keep a point close may be on the other wall).
pub(crate) const WORST_REPAIR_FAR: f64 = 2.0;
/// A repair must lower the shortfall of the faces around the bad one
/// (`Measure::deficit`) by this much.
pub(crate) const WORST_REPAIR_GAIN: f64 = 1e-4;

// -- the optimiser's grids and insertions ------------------------------------

/// A far point is taken to lie on the input triangle found for it when it is
/// within this fraction of the target of it.
pub(crate) const FAR_ON_INPUT: f64 = 1e-6;
/// A face whose box covers more cells than this goes to a list every
/// query returns, rather than into every cell.
pub(crate) const FACE_GRID_MAX_CELLS: i64 = 64;

// -- the optimiser's moves -------------------------------------------------

/// Edges longer than this × δ are split, shorter than the next one
/// collapsed: the pair keeps a split edge from being collapsed back
/// (4/3 and 4/5, the usual isotropic-remeshing band).
pub(crate) const SPLIT_LONGER_THAN: f64 = 4.0 / 3.0;
/// See `SPLIT_LONGER_THAN`.
pub(crate) const COLLAPSE_SHORTER_THAN: f64 = 0.8;
/// A flip (or a collapse of a worst face) must raise the worst κ of the
/// faces it touches by this: less is rounding, and two flips could undo
/// each other for ever.
pub(crate) const FLIP_GAIN: f64 = 1e-3;
/// A flip keeps the angle between its two new faces' normals within that
/// of the old pair, or within this cosine (about 25°) where the old pair
/// was flatter.
pub(crate) const FLIP_NORMAL_COS: f64 = 0.9;
/// Quality smoothing leaves nodes whose star's worst κ is at least this.
pub(crate) const SMOOTH_GOOD_ENOUGH: f64 = 0.9;
/// A quality move must raise its star's worst κ by this.
pub(crate) const SMOOTH_GAIN: f64 = 1e-4;
/// A tethered node moves within this × its reach from its anchor: room for
/// the projection onto the input that follows.
pub(crate) const TETHER_ROOM: f64 = 0.9;
