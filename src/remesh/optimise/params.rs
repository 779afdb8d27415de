//! Every threshold of the surface optimiser, once, with the reason for its
//! value. Lengths are in units of δ (the local mesh size) unless said;
//! κ is the brief's triangle quality, γ the tetrahedron quality.

/// The κ the brief asks of every output triangle (its minimum target): the
/// moves that may lower a face's κ keep it at least this high, and faces
/// still below it get the last repair.
pub(crate) const KAPPA_TARGET: f64 = 0.7;

/// The κ a split may leave for the moves after it to mend: lower, one face
/// stays poor after every later move.
pub(super) const KAPPA_TEMPORARY: f64 = 0.3;

// -- fidelity: splits and snaps towards input the mesh cuts off --------

/// An input point this far from the mesh, with no node to snap to it, gets
/// a node nearer by: the face above it is split (the Hausdorff budget is
/// δ/2, and this leaves a margin).
pub(super) const SPLIT_FOR_FAR_INPUT: f64 = 0.45;
/// At most this many such splits per mesh face and round, so that a round
/// stays a local change.
pub(super) const FAR_SPLITS_PER_FACE: f64 = 0.0005;
/// The new faces of such a split keep at least this κ.
pub(super) const FAR_SPLIT_MIN_KAPPA: f64 = KAPPA_TEMPORARY;

/// Faces whose centroid or edge midpoints stand this far (× the fidelity
/// size, where δ exceeds it) off the input are split
/// (`split_deviating_faces`).
pub(super) const SPLIT_FOR_DEVIATION: f64 = 0.45;
/// At most this many such splits per face and round.
pub(super) const DEVIATION_SPLITS_PER_FACE: f64 = 0.01;
/// Deviating faces are split only where δ exceeds the fidelity size by
/// this factor (below it, the sizing rounds keep the faces close).
pub(super) const FIDELITY_MARGIN: f64 = 1.1;
/// The new faces of such a split keep at least this κ.
pub(super) const DEVIATION_SPLIT_MIN_KAPPA: f64 = KAPPA_TEMPORARY;
/// New faces meet their neighbours at no wedge sharper than 60° (the
/// cosine of the angle between the normals of two faces that share an
/// edge): sharper wedges make slivers in the volume.
pub(super) const SHARP_WEDGE_COS: f64 = -0.5;

/// A snap to a far input node must leave its star at least this good.
pub(super) const SNAP_MIN_KAPPA: f64 = KAPPA_TARGET;
/// How far a snapped node may move from the input point it was pulled
/// onto: that point then stays within this distance of the mesh.
pub(super) const TETHER: f64 = 0.2;

// -- untangling ----------------------------------------------------------

/// `dissolve_crossings`: how many forced collapses it may try ...
pub(super) const DISSOLVE_ATTEMPTS: usize = 40;
/// ... the κ the merged node's faces must keep (a last resort: lower than
/// any other move's floor) ...
pub(super) const DISSOLVE_MIN_KAPPA: f64 = 0.2;
/// ... and how far the nodes around a dissolved crossing may move afterwards.
pub(super) const DISSOLVE_TETHER: f64 = 0.05;

// -- every move ------------------------------------------------------------

/// Faces of a new configuration keep (roughly) the orientation of the old:
/// the cosine between old and new normals stays above this.
pub(super) const MIN_NORMAL_COS: f64 = 0.5;
/// A new face faces the way the input does under it: the cosine between
/// its normal and the summed input normals of its free corners
/// (`Optimiser::input_cos`) stays at least this (0: not turned over).
pub(super) const MIN_INPUT_NORMAL_COS: f64 = 0.0;
/// A flip may not make an edge whose midpoint stands off the input by more
/// than this × δ as asked (the chordal error the size field allows,
/// `Mesh.RemeshChordalError`'s default), unless the edge it replaces stood
/// off by more (`flip_keeps_to_input`).
pub(super) const FLIP_STANDOFF: f64 = 0.1;

// -- quality -------------------------------------------------------------

/// A node of valence 3 whose tetrahedron with its ring has γ below this is
/// removed (`remove_valence_three`): TetGen fills the rest with γ above
/// the volume target.
pub(super) const SHARP_CORNER_GAMMA: f64 = 0.3;
/// Below this star κ, quality smoothing also tries moving a node towards
/// the apex that makes its worst face equilateral; above it, such moves
/// trade the other faces for the worst and lower the mean.
pub(super) const WORST_FACE_KAPPA: f64 = KAPPA_TARGET;

// -- inserting input points the mesh misses (`far_insert.rs`) -------------

/// The new faces of an insertion keep at least this κ (a margin over the
/// minimum of 0.65 for the moves that follow).
pub(super) const INSERT_MIN_KAPPA: f64 = KAPPA_TARGET;
/// New faces meet their neighbours at no wedge sharper than 20° (cosine of
/// the angle between their normals): the walls of a crevice narrower than
/// δ meet at its bottom at less than the other moves' 60°.
pub(super) const INSERT_WEDGE_COS: f64 = -0.94;
/// No node of the mesh may lie within this × the local size of a new one:
/// two pits pressed into a wall from both sides would leave it too thin
/// between them for any good tetrahedron.
pub(super) const MIN_GAP: f64 = 0.25;
/// At most this many rounds of measuring and inserting.
pub(super) const INSERT_ROUNDS: usize = 6;
/// An insertion whose worst new face is below `INSERT_MIN_KAPPA` but at
/// least this is tried with a repair of its ring (relaxation and flips).
pub(super) const REPAIR_MIN_KAPPA: f64 = KAPPA_TEMPORARY;
/// Relaxation and flip sweeps over the ring of a repaired insertion.
pub(super) const REPAIR_ROUNDS: usize = 3;

// -- the last repair of the worst faces (`worst_repair.rs`) ---------------

/// Faces below this κ get the repair (a face just above the minimum of
/// 0.65 is worth mending too).
pub(crate) const REPAIR_BELOW: f64 = KAPPA_TARGET;
/// Sweeps over the bad faces (each repairs what it can, worst first).
pub(super) const WORST_REPAIR_ROUNDS: usize = 3;
/// The distances a repair may reach, as a fraction of the Hausdorff
/// target: room for the samples the judge takes and this step does not
/// (those here are a quarter of the target apart).
pub(super) const WORST_REPAIR_MARGIN: f64 = 0.9;
/// Input points are measured against the rest of the mesh up to this ×
/// the target (where two walls of a thin part are closer than the target,
/// the faces that keep a point close may be on the other wall).
pub(super) const WORST_REPAIR_FAR: f64 = 2.0;
/// A repair must lower the shortfall of the faces around the bad one
/// (`Measure::deficit`) by this much.
pub(super) const WORST_REPAIR_GAIN: f64 = 1e-4;
