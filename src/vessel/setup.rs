//! `Field[n].run;` for a Centerline field: the entities and groups Gmsh 2.x
//! makes, added to the model graph (the meshing stages fill them later).
//!
//! - `reMesh = 1`: every merged surface not yet in a compound is remeshed in
//!   place (one compound each), with the field as its size.
//! - `closeVolume = 1`: every boundary curve of the wall gets a curve loop
//!   and a Plane Surface (a cap); the cap nearest the root of the centerline
//!   tree is the inlet. A Surface Loop over wall and caps bounds the lumen
//!   Volume. Physical groups: Surface "wall" (1), "inlet" (2), "outlets" (3),
//!   Volume "lumenVolume" (4).
//! - `extrudeWall = 1`: prisms outward from the wall, `nbElemLayer` layers
//!   of `hLayer` × the radius in all (then `nbElemSecondLayer` of
//!   `hSecondLayer`), with Surface "outerWall" (5), Volume "wallVolume" (6),
//!   Surface "inletRing" (7) and "outletRings" (8).
//! - `LumenLayers = n` (harmesh): n prism layers inward from the wall, of
//!   `LumenLayerThickness` × the radius in all, growing by `LumenLayerRatio`
//!   from the wall; the tetrahedra fill the rest of the lumen, and the
//!   layer's sides at each end join the cap's group.

use crate::diag::{Error, Result};
use crate::fields::centerline::num;
use crate::mesh::vec3::dist;
use crate::model::{Compound, CompoundStyle, Model, PhysicalGroup, PlaneSurface, PrismLayers, Tag};

/// What `run` did, in words for the log.
pub fn run(model: &mut Model, field: Tag) -> Result<String> {
    let flag = |model: &Model, name: &str| num(model, field, name) != 0.0;
    let wall: Vec<Tag> = model.surfaces.keys().copied().collect();
    if wall.is_empty() {
        return Err(Error::other(
            "no surface to take as the vessel wall (Merge an STL first)",
        ));
    }
    let mut done = Vec::new();
    if flag(model, "reMesh") {
        for &s in &wall {
            if model.compound_of(s).is_none() {
                model.compounds.insert(
                    s,
                    Compound {
                        tag: s,
                        members: vec![s],
                        style: CompoundStyle::InPlace,
                        part_of: None,
                    },
                );
            }
        }
        done.push(format!("wall {:?} remeshed", wall));
    }
    let wall_entities = wall_entities(model, &wall);
    let ends: Vec<Tag> = model
        .curves
        .values()
        .filter(|c| c.surfaces.iter().any(|s| wall.contains(s)))
        .map(|c| c.tag)
        .collect();
    add_group(model, 2, 1, "wall", wall_entities.clone());
    let inlet_curve = inlet(model, field, &ends);
    let lumen_layers = num(model, field, "LumenLayers");
    if lumen_layers < 0.0 || lumen_layers.fract() != 0.0 || lumen_layers > 50.0 {
        return Err(Error::other(format!(
            "Field[{field}].LumenLayers = {lumen_layers}: a whole number of layers from 0 to 50"
        )));
    }
    if flag(model, "closeVolume") {
        if ends.is_empty() {
            return Err(Error::other(
                "closeVolume: the wall has no open end to cap (it is closed already)",
            ));
        }
        let mut caps = Vec::new();
        let mut inlet_cap = None;
        for &c in &ends {
            let lp = next_tag(model.curve_loops.keys().copied());
            model.curve_loops.insert(lp, vec![c]);
            let cap = model.next_surface_tag();
            model.plane_surfaces.insert(
                cap,
                PlaneSurface {
                    tag: cap,
                    curve_loop: lp,
                },
            );
            if Some(c) == inlet_curve {
                inlet_cap = Some(cap);
            }
            caps.push(cap);
        }
        let outlets: Vec<Tag> = caps
            .iter()
            .copied()
            .filter(|c| Some(*c) != inlet_cap)
            .collect();
        add_group(model, 2, 2, "inlet", inlet_cap.into_iter().collect());
        add_group(model, 2, 3, "outlets", outlets.clone());
        let mut lumen_boundary: Vec<Tag> = wall_entities.clone();
        if lumen_layers > 0.0 {
            // the tetrahedra are bounded by the layer's far side, not the wall
            let layers = prism_layers(
                model,
                field,
                &wall_entities,
                &ends,
                false,
                lumen_layers as usize,
            )?;
            lumen_boundary = vec![layers.far_surface];
            let (inlet_rings, outlet_rings) = split_rings(&layers, inlet_curve);
            extend_group(model, 2, "inlet", &inlet_rings);
            extend_group(model, 2, "outlets", &outlet_rings);
            add_group(model, 3, 4, "lumenVolume", vec![layers.volume]);
            done.push(format!(
                "{} lumen layer(s) of {} x radius",
                lumen_layers,
                num(model, field, "LumenLayerThickness")
            ));
            model.prism_layers.push(layers);
        }
        lumen_boundary.extend(caps.iter().copied());
        let sl = next_tag(model.surface_loops.keys().copied());
        model.surface_loops.insert(sl, lumen_boundary);
        let v = model.next_volume_tag();
        model.volumes.insert(v, vec![sl]);
        extend_group_or_add(model, 3, 4, "lumenVolume", &[v]);
        done.push(format!(
            "{} cap(s) (inlet {}, outlets {:?}), lumen volume {v}",
            caps.len(),
            inlet_cap.map_or("none".into(), |c| c.to_string()),
            outlets
        ));
    }
    if flag(model, "extrudeWall") {
        let n = num(model, field, "nbElemLayer");
        if n < 1.0 || n.fract() != 0.0 || n > 50.0 {
            return Err(Error::other(format!(
                "Field[{field}].nbElemLayer = {n}: a whole number of layers from 1 to 50"
            )));
        }
        let layers = prism_layers(model, field, &wall_entities, &ends, true, n as usize)?;
        let (inlet_rings, outlet_rings) = split_rings(&layers, inlet_curve);
        add_group(model, 2, 5, "outerWall", vec![layers.far_surface]);
        add_group(model, 3, 6, "wallVolume", vec![layers.volume]);
        add_group(model, 2, 7, "inletRing", inlet_rings);
        add_group(model, 2, 8, "outletRings", outlet_rings);
        done.push(format!(
            "wall extruded outward in {} layer(s)",
            layers.stacks.iter().map(|s| s.0).sum::<usize>()
        ));
        model.prism_layers.push(layers);
    }
    if done.is_empty() {
        done.push("nothing to do (set reMesh, closeVolume or extrudeWall to 1)".into());
    }
    Ok(done.join("; "))
}

/// The entities the wall's mesh ends up in: a 2.x compound's own tag, or
/// the surfaces themselves.
fn wall_entities(model: &Model, wall: &[Tag]) -> Vec<Tag> {
    let mut out = Vec::new();
    for &s in wall {
        let t = match model.compound_of(s) {
            Some(c) if c.style == CompoundStyle::NewEntity => c.tag,
            _ => s,
        };
        if !out.contains(&t) {
            out.push(t);
        }
    }
    out
}

/// The boundary curve nearest the root of the centerline tree (the inlet),
/// or, without centerlines, the one enclosing the largest opening.
fn inlet(model: &Model, field: Tag, ends: &[Tag]) -> Option<Tag> {
    let centre = |c: Tag| {
        let nodes = &model.curves[&c].nodes;
        let sum = nodes.iter().fold([0.0; 3], |a, &v| {
            crate::mesh::vec3::add(a, model.nodes[v as usize])
        });
        crate::mesh::vec3::scale(sum, 1.0 / nodes.len().max(1) as f64)
    };
    match model.centerlines.get(&field) {
        Some(lines) => ends
            .iter()
            .copied()
            .min_by(|&a, &b| dist(centre(a), lines.root).total_cmp(&dist(centre(b), lines.root))),
        None => ends
            .iter()
            .copied()
            .max_by(|&a, &b| opening_area(model, a).total_cmp(&opening_area(model, b))),
    }
}

/// The area of the opening a closed curve bounds (the norm of its vector area).
pub(crate) fn opening_area(model: &Model, curve: Tag) -> f64 {
    let nodes = &model.curves[&curve].nodes;
    let p: Vec<_> = nodes.iter().map(|&v| model.nodes[v as usize]).collect();
    let mut a = [0.0; 3];
    for i in 0..p.len() {
        let c = crate::mesh::vec3::cross(p[i], p[(i + 1) % p.len()]);
        for k in 0..3 {
            a[k] += 0.5 * c[k];
        }
    }
    crate::mesh::vec3::norm(a)
}

fn prism_layers(
    model: &Model,
    field: Tag,
    wall: &[Tag],
    ends: &[Tag],
    outward: bool,
    layers: usize,
) -> Result<PrismLayers> {
    let stacks = if outward {
        let mut s = vec![(layers, num(model, field, "hLayer"))];
        let second = num(model, field, "nbElemSecondLayer");
        if second >= 1.0 {
            s.push((second as usize, num(model, field, "hSecondLayer")));
        }
        s
    } else {
        vec![(layers, num(model, field, "LumenLayerThickness"))]
    };
    for &(_, h) in &stacks {
        let limit = if outward { 2.0 } else { 0.5 };
        if !(h.is_finite() && h > 0.0 && h <= limit) {
            return Err(Error::other(format!(
                "Field[{field}]: a layer thickness of {h} x radius; it must be above 0 and at most {limit}"
            )));
        }
    }
    let growth = if outward {
        1.0
    } else {
        num(model, field, "LumenLayerRatio")
    };
    if !(1.0..=3.0).contains(&growth) {
        return Err(Error::other(format!(
            "Field[{field}].LumenLayerRatio = {growth}: from 1 to 3"
        )));
    }
    // the far side, then one ring per boundary curve, in free surface tags
    let far_surface = model.next_surface_tag();
    let rings = ends
        .iter()
        .enumerate()
        .map(|(i, &c)| (c, far_surface + 1 + i as Tag))
        .collect();
    let volume = model.next_volume_tag();
    Ok(PrismLayers {
        wall: wall.to_vec(),
        field,
        outward,
        stacks,
        growth,
        far_surface,
        rings,
        volume,
    })
}

/// The ring surfaces at the inlet's curve, and those at the other curves.
fn split_rings(layers: &PrismLayers, inlet_curve: Option<Tag>) -> (Vec<Tag>, Vec<Tag>) {
    let at = |inlet: bool| {
        layers
            .rings
            .iter()
            .filter(|(c, _)| (Some(*c) == inlet_curve) == inlet)
            .map(|r| r.1)
            .collect()
    };
    (at(true), at(false))
}

fn next_tag(tags: impl Iterator<Item = Tag>) -> Tag {
    tags.max().unwrap_or(0) + 1
}

/// A physical group with Gmsh's tag for it, or the next free one if a group
/// of that dimension already has the tag.
fn add_group(model: &mut Model, dim: u8, tag: Tag, name: &str, entities: Vec<Tag>) {
    if entities.is_empty() {
        return;
    }
    let taken = model.physicals.iter().any(|p| p.dim == dim && p.tag == tag);
    let tag = if taken {
        model.next_physical_tag()
    } else {
        tag
    };
    model.physicals.push(PhysicalGroup {
        dim,
        tag,
        name: Some(name.to_string()),
        entities,
    });
}

fn extend_group(model: &mut Model, dim: u8, name: &str, more: &[Tag]) {
    if let Some(g) = model
        .physicals
        .iter_mut()
        .find(|p| p.dim == dim && p.name.as_deref() == Some(name))
    {
        g.entities.extend_from_slice(more);
    }
}

fn extend_group_or_add(model: &mut Model, dim: u8, tag: Tag, name: &str, more: &[Tag]) {
    if model
        .physicals
        .iter()
        .any(|p| p.dim == dim && p.name.as_deref() == Some(name))
    {
        extend_group(model, dim, name, more);
    } else {
        add_group(model, dim, tag, name, more.to_vec());
    }
}
