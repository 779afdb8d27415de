//! Checks made before any meshing, so that a run that cannot succeed, or
//! would make an absurd mesh, stops at once with the reason instead of after
//! minutes of work, or never:
//!
//! - the model's coordinates are within the range harmesh computes with;
//! - the surface meshes the sizes ask for are estimated (area over the area of
//!   an equilateral triangle of the local size, summed over the input's
//!   triangles) and refused above `Mesh.RemeshMaxTriangles`, with the
//!   estimate and the option that raises it;
//! - for volumes, the tetrahedra are estimated the same way (enclosed volume
//!   over a regular tetrahedron of the size) against `Mesh.MaxTetrahedra`, and
//!   TetGen and the temporary directory must exist.

use crate::diag::{Error, Result};
use crate::mesh::vec3::{cross, dot, norm, sub};
use crate::model::{Model, Point, Tag};
use crate::remesh::size::{short, SizeField};

/// Model sizes harmesh meshes: squared lengths of such coordinates stay
/// far from overflow and underflow.
const LARGEST_EXTENT: f64 = 1e100;
const SMALLEST_EXTENT: f64 = 1e-100;

/// Area of an equilateral triangle of side 1.
const EQUILATERAL_AREA: f64 = 0.433_012_701_892_219_3;
/// Volume of a regular tetrahedron of edge 1.
const REGULAR_TET_VOLUME: f64 = 0.117_851_130_197_757_9;

/// Refuse what cannot be meshed (see the module doc) before meshing to `dim`.
pub fn check(model: &Model, dim: u8) -> Result<()> {
    check_extent(model)?;
    if dim < 2 || model.compounds.is_empty() {
        return check_volume_tools(model, dim);
    }
    let size = crate::remesh::size::for_model(model)?;
    let remeshed: Vec<Tag> = model
        .compounds
        .values()
        .flat_map(|c| c.members.iter().copied())
        .collect();
    check_size_field(model, &remeshed, size.as_ref())?;
    let triangles = estimated_triangles(model, &remeshed, size.as_ref());
    let limit = model.options.num("Mesh.RemeshMaxTriangles");
    if triangles > limit {
        return Err(Error::other(format!(
            "the mesh sizes ask for about {} triangles (surface area over the area of a triangle of the local size), more than Mesh.RemeshMaxTriangles = {}",
            round(triangles),
            round(limit)
        ))
        .with_hint(size_hint(model, size.as_ref(), "Mesh.RemeshMaxTriangles")));
    }
    if dim >= 3 {
        let tets = estimated_tetrahedra(model, size.as_ref());
        let limit = model.options.num("Mesh.MaxTetrahedra");
        if tets > limit {
            return Err(Error::other(format!(
                "the mesh sizes ask for about {} tetrahedra (volume over a tetrahedron of the local size), more than Mesh.MaxTetrahedra = {}",
                round(tets),
                round(limit)
            ))
            .with_hint(size_hint(model, size.as_ref(), "Mesh.MaxTetrahedra")));
        }
    }
    check_volume_tools(model, dim)
}

fn round(x: f64) -> String {
    if x >= 1e6 {
        format!("{:.3e}", x)
    } else {
        format!("{}", x.round())
    }
}

fn size_hint(model: &Model, size: &dyn SizeField, option: &str) -> String {
    let diag = crate::mesh::weld::bbox_diagonal(model.nodes.iter());
    let at = size
        .uniform()
        .map(|d| {
            format!(
                "the size is {} against a diagonal of {}",
                short(d),
                short(diag)
            )
        })
        .unwrap_or_else(|| format!("the diagonal is {}", short(diag)));
    format!("{at}: give a larger size (-clmax, Mesh.MeshSizeMin/Max/Factor, the size field), or raise {option} if this mesh is meant")
}

/// A background field must give a positive size: where it does not (a value
/// of 0 or less, or undefined, such as `Sqrt(-1)` or `x/0`) the default size
/// applies, which is said once; nowhere positive is an error.
fn check_size_field(model: &Model, surfaces: &[Tag], size: &dyn SizeField) -> Result<()> {
    let Some(tag) = model.background_field else {
        return Ok(());
    };
    let mut nodes: Vec<u32> = surfaces
        .iter()
        .filter_map(|t| model.surfaces.get(t))
        .flat_map(|s| s.triangles.iter().flatten().copied())
        .collect();
    nodes.sort_unstable();
    nodes.dedup();
    let bad: Vec<(u32, f64)> = nodes
        .iter()
        .map(|&v| (v, size.raw(model.nodes[v as usize])))
        .filter(|(_, x)| !(x.is_finite() && *x > 0.0))
        .collect();
    let Some(&(first, value)) = bad.first() else {
        return Ok(());
    };
    let p = model.nodes[first as usize];
    let place = format!("(value {value} at ({:.6}, {:.6}, {:.6}))", p[0], p[1], p[2]);
    if bad.len() == nodes.len() {
        return Err(Error::other(format!(
            "Field[{tag}], the background field, is not a positive size anywhere on the surfaces {place}"
        ))
        .with_hint("a size field must give a positive length at every point, e.g. Field[1].F = \"0.1 + 0.01*x\";"));
    }
    crate::log::warn(&format!(
        "Field[{tag}], the background field, is not a positive size at {} of {} surface nodes, the first {place}: the default size applies there",
        bad.len(),
        nodes.len()
    ));
    Ok(())
}

fn check_extent(model: &Model) -> Result<()> {
    check_coordinates(
        model
            .surfaces
            .values()
            .flat_map(|s| s.triangles.iter().flatten())
            .map(|&v| &model.nodes[v as usize]),
    )
}

/// Refuse points outside the range harmesh computes with (also on Merge,
/// before any repair measures areas with them).
pub fn check_coordinates<'a>(points: impl Iterator<Item = &'a Point>) -> Result<()> {
    let (lo, hi) = crate::mesh::vec3::bounds(points.copied());
    if lo[0] > hi[0] {
        return Ok(());
    }
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let largest = (0..3)
        .map(|k| lo[k].abs().max(hi[k].abs()))
        .fold(0.0, f64::max);
    if !(extent.is_finite() && largest < LARGEST_EXTENT)
        || (extent > 0.0 && extent < SMALLEST_EXTENT)
    {
        return Err(Error::other(format!(
            "the model spans {extent:e} with coordinates up to {largest:e}, outside what harmesh meshes ({SMALLEST_EXTENT:e} to {LARGEST_EXTENT:e})"
        ))
        .with_hint("rescale the input to ordinary units (mm, m); Mesh.ScalingFactor scales the output"));
    }
    Ok(())
}

fn check_volume_tools(model: &Model, dim: u8) -> Result<()> {
    if dim < 3 || model.volumes.is_empty() {
        return Ok(());
    }
    let program =
        crate::volume::tetgen::tetgen_program(&model.options.string("General.TetgenPath"));
    crate::volume::tetgen::locate_tetgen(&program)?;
    crate::volume::tetgen::temp_root()?;
    Ok(())
}

/// Σ over the triangles of `surfaces` of area / (area of an equilateral
/// triangle of the size at the centroid).
pub(crate) fn estimated_triangles(model: &Model, surfaces: &[Tag], size: &dyn SizeField) -> f64 {
    use rayon::prelude::*;
    surfaces
        .iter()
        .filter_map(|t| model.surfaces.get(t))
        .map(|s| {
            s.triangles
                .par_iter()
                .map(|t| {
                    let [a, b, c] = t.map(|v| model.nodes[v as usize]);
                    let area = 0.5 * norm(cross(sub(b, a), sub(c, a)));
                    let h = size.size(centroid(a, b, c));
                    area / (EQUILATERAL_AREA * h * h)
                })
                .sum::<f64>()
        })
        .sum()
}

/// Σ over the volumes of the enclosed volume / (a regular tetrahedron of the
/// surface's mean size): the enclosed volume by the divergence theorem over
/// the input triangles of each loop's surfaces.
fn estimated_tetrahedra(model: &Model, size: &dyn SizeField) -> f64 {
    let mut total = 0.0;
    for loops in model.volumes.values() {
        for &l in loops {
            let Some(surfaces) = model.surface_loops.get(&l.abs()) else {
                continue;
            };
            let mut volume = 0.0;
            let mut area = 0.0;
            let mut size_area = 0.0;
            for &s in surfaces {
                let members: Vec<Tag> = match model.compounds.get(&s.abs()) {
                    Some(c) => c.members.clone(),
                    None => vec![s.abs()],
                };
                for m in members {
                    let Some(surface) = model.surfaces.get(&m) else {
                        continue;
                    };
                    for t in &surface.triangles {
                        let [a, b, c] = t.map(|v| model.nodes[v as usize]);
                        volume += dot(a, cross(b, c)) / 6.0;
                        let ta = 0.5 * norm(cross(sub(b, a), sub(c, a)));
                        area += ta;
                        size_area += ta * size.size(centroid(a, b, c));
                    }
                }
            }
            if area > 0.0 {
                let h = size_area / area;
                total += volume.abs() / (REGULAR_TET_VOLUME * h * h * h);
            }
        }
    }
    total
}

fn centroid(a: Point, b: Point, c: Point) -> Point {
    [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::remesh::size::Uniform;

    fn unit_cube_model() -> Model {
        let mut m = Model::new();
        let (s, _) = crate::mesh::shapes::box_surface([0.0; 3], [1.0; 3], 2);
        m.nodes = s.nodes;
        m.surfaces.insert(
            1,
            crate::model::DiscreteSurface {
                tag: 1,
                triangles: s.triangles,
                source: "cube.stl".into(),
                solid_name: String::new(),
                clean_report: Default::default(),
            },
        );
        m
    }

    #[test]
    fn the_triangle_estimate_of_a_cube_is_its_area_over_an_equilateral_triangle() {
        let m = unit_cube_model();
        let n = estimated_triangles(&m, &[1], &Uniform(0.1));
        assert!(
            (n - 6.0 / (EQUILATERAL_AREA * 0.01)).abs() < 1e-6 * n,
            "{n}"
        );
    }

    #[test]
    fn the_tetrahedron_estimate_of_a_cube_is_its_volume_over_a_regular_tetrahedron() {
        let mut m = unit_cube_model();
        m.surface_loops.insert(1, vec![1]);
        m.volumes.insert(1, vec![1]);
        let n = estimated_tetrahedra(&m, &Uniform(0.1));
        assert!(
            (n - 1.0 / (REGULAR_TET_VOLUME * 1e-3)).abs() < 1e-6 * n,
            "{n}"
        );
    }

    #[test]
    fn coordinates_beyond_the_range_are_refused() {
        let mut m = unit_cube_model();
        assert!(check_extent(&m).is_ok());
        for p in m.nodes.iter_mut() {
            *p = p.map(|x| x * 1e200);
        }
        assert!(check_extent(&m).is_err());
        let mut m = unit_cube_model();
        for p in m.nodes.iter_mut() {
            *p = p.map(|x| x * 1e-300);
        }
        assert!(check_extent(&m).is_err());
    }
}
