//! Compounds whose surfaces meet at junctions: edges of three or more
//! triangles, where solids share a wall (`multi_solid.stl`: two solids and
//! the wall between them, given once for each). One compound over all of
//! them cannot be a manifold, so it is remeshed in parts: members that meet
//! at ordinary (two-triangle) edges go in one part, each part is remeshed as
//! a compound of its own, and the junction lines, bounding several parts,
//! are discretised once by `shared_lines.rs`, so the parts meet node to node
//! there and every closed shell among them stays watertight. A member made
//! of the same triangles as an earlier one (one wall given twice) is meshed
//! once; in an in-place compound it then takes that member's triangles,
//! oriented as its own were. A member that meets itself so (one STL
//! holding both solids and the wall between them given once: the rims
//! `mesh::clean` keeps) is first cut into its sheets, the triangles joined
//! across two-triangle edges, each a surface of the copy; its output is
//! their meshes together.
//!
//! Input: the model. Output (`split`): a copy of it in which each such
//! compound is replaced by its parts (fresh tags, `part_of` the compound)
//! and the repeated members are left out, or `None` when no compound meets
//! itself at a junction. A compound whose parts would not all end at its
//! junctions (a part holding two of the triangles there: a closed shell
//! another surface touches along a line, or solids that overlap in a face)
//! is left whole, for `remesh_compound` to refuse with its place.

use std::collections::HashMap;

use crate::log;
use crate::mesh::topology::{sheets, EdgeTopology};
use crate::model::{Compound, CompoundStyle, DiscreteSurface, Model, Tag};

/// The model to mesh when some compound meets itself at junctions.
pub struct Junctions {
    /// The model with those compounds replaced by their parts and their
    /// repeated members removed.
    pub model: Model,
    /// For each compound remeshed in parts: the parts' tags in `model`.
    pub parts: HashMap<Tag, Vec<Tag>>,
    /// Members left out because they repeat another: (the member it
    /// repeats, whether its triangles face the other way).
    pub repeats: HashMap<Tag, (Tag, bool)>,
    /// Members whose own triangles meet at the rims of walls that solids
    /// share (one surface holding both solids and the wall): the surfaces,
    /// one per sheet, that replace them in `model`.
    pub sheets: HashMap<Tag, Vec<Tag>>,
}

impl Junctions {
    /// The output entities of compound `whole` from its parts' meshes, by
    /// member (`meshed`): a 2.x compound gets them all, once; an in-place
    /// one gives each member its own, and a repeated member its original's.
    pub fn assemble(
        &self,
        whole: &Compound,
        meshed: &HashMap<Tag, Vec<[u32; 3]>>,
    ) -> Vec<(Tag, Vec<[u32; 3]>)> {
        let own = |m: Tag| -> Vec<[u32; 3]> {
            match self.repeats.get(&m) {
                None => meshed.get(&m).cloned().unwrap_or_default(),
                Some(&(original, reversed)) => {
                    let tris = meshed.get(&original).cloned().unwrap_or_default();
                    if reversed {
                        tris.into_iter().map(|[a, b, c]| [a, c, b]).collect()
                    } else {
                        tris
                    }
                }
            }
        };
        let of = |m: Tag| -> Vec<[u32; 3]> {
            match self.sheets.get(&m) {
                Some(sheets) => sheets.iter().flat_map(|&s| own(s)).collect(),
                None => own(m),
            }
        };
        match whole.style {
            CompoundStyle::NewEntity => vec![(
                whole.tag,
                whole
                    .members
                    .iter()
                    .filter(|m| !self.repeats.contains_key(m))
                    .flat_map(|&m| of(m))
                    .collect(),
            )],
            CompoundStyle::InPlace => whole.members.iter().map(|&m| (m, of(m))).collect(),
        }
    }
}

/// Split every compound whose members meet at junctions into manifold
/// parts (see the module doc); `None` when there is none.
pub fn split(model: &Model) -> Option<Junctions> {
    let mut next_tag = model
        .surfaces
        .keys()
        .chain(model.compounds.keys())
        .copied()
        .max()
        .unwrap_or(0)
        + 1;
    let walls = split_walls(model, &mut next_tag);
    let (model, sheets) = match &walls {
        Some((copy, sheets)) => (copy, sheets.clone()),
        None => (model, HashMap::new()),
    };
    let mut parts: HashMap<Tag, Vec<Tag>> = HashMap::new();
    let mut repeats: HashMap<Tag, (Tag, bool)> = HashMap::new();
    let mut compounds = indexmap::IndexMap::new();
    for c in model.compounds.values() {
        match parts_of(model, c) {
            None => {
                compounds.insert(c.tag, c.clone());
            }
            Some((groups, repeated)) => {
                let mut tags = Vec::new();
                for members in groups {
                    let part = Compound {
                        tag: next_tag,
                        members,
                        style: CompoundStyle::InPlace,
                        part_of: Some(c.tag),
                    };
                    next_tag += 1;
                    tags.push(part.tag);
                    compounds.insert(part.tag, part);
                }
                parts.insert(c.tag, tags);
                repeats.extend(repeated);
            }
        }
    }
    if parts.is_empty() && sheets.is_empty() {
        return None;
    }
    let mut split = model.clone();
    split.compounds = compounds;
    split.surfaces.retain(|t, _| !repeats.contains_key(t));
    Some(Junctions {
        model: split,
        parts,
        repeats,
        sheets,
    })
}

/// A copy of the model in which every compound member whose own triangles
/// meet at the rims of walls (`CleanReport::wall_rims`) is replaced, in the
/// surfaces and in every compound, by its sheets (the triangles joined
/// across two-triangle edges), each a surface with a fresh tag; with the
/// sheets' tags of each such member. None when no member has a rim.
fn split_walls(model: &Model, next_tag: &mut Tag) -> Option<(Model, HashMap<Tag, Vec<Tag>>)> {
    let mut walled: Vec<Tag> = model
        .compounds
        .values()
        .flat_map(|c| c.members.iter().copied())
        .filter(|m| !model.surfaces[m].clean_report.wall_rims.is_empty())
        .collect();
    walled.sort_unstable();
    walled.dedup();
    if walled.is_empty() {
        return None;
    }
    let mut copy = model.clone();
    let mut sheets_of: HashMap<Tag, Vec<Tag>> = HashMap::new();
    for m in walled {
        let surface = &model.surfaces[&m];
        let topo = EdgeTopology::build(&surface.triangles);
        let (sheet, count) = sheets(surface.triangles.len(), &topo);
        let mut tris = vec![Vec::new(); count];
        for (t, &k) in surface.triangles.iter().zip(&sheet) {
            tris[k as usize].push(*t);
        }
        let mut tags = Vec::with_capacity(count);
        for triangles in tris {
            let tag = *next_tag;
            *next_tag += 1;
            copy.surfaces.insert(
                tag,
                DiscreteSurface {
                    tag,
                    triangles,
                    source: surface.source.clone(),
                    solid_name: surface.solid_name.clone(),
                    clean_report: Default::default(),
                },
            );
            tags.push(tag);
        }
        copy.surfaces.shift_remove(&m);
        let p = surface.clean_report.wall_rims[0];
        log::info(&format!(
            "Surface {m}: {} edge(s) are rims of walls that solids share, the first at ({:.6}, {:.6}, {:.6}): its {count} sheets are remeshed as parts that meet there",
            surface.clean_report.wall_rims.len(),
            p[0],
            p[1],
            p[2]
        ));
        sheets_of.insert(m, tags);
    }
    for c in copy.compounds.values_mut() {
        c.members = c
            .members
            .iter()
            .flat_map(|m| sheets_of.get(m).cloned().unwrap_or_else(|| vec![*m]))
            .collect();
    }
    Some((copy, sheets_of))
}

/// A compound's parts (members, in the compound's order) and its repeated
/// members, when its members meet at junctions and parts make it manifold.
type Parts = (Vec<Vec<Tag>>, Vec<(Tag, (Tag, bool))>);

fn parts_of(model: &Model, c: &Compound) -> Option<Parts> {
    let surface = |m: &Tag| &model.surfaces[m];
    // one surface meets nothing else; a member that is not a manifold by
    // itself is refused as it is
    if c.members.len() < 2
        || c.members
            .iter()
            .any(|m| !surface(m).clean_report.non_manifold_edges.is_empty())
    {
        return None;
    }
    if junction_edges(model, &c.members).is_empty() {
        return None;
    }
    let repeated = repeated_members(model, &c.members);
    let kept: Vec<Tag> = c
        .members
        .iter()
        .copied()
        .filter(|m| !repeated.iter().any(|(r, _)| r == m))
        .collect();
    // members joined across ordinary edges (one triangle of each)
    let mut root: Vec<usize> = (0..kept.len()).collect();
    fn find(root: &mut [usize], i: usize) -> usize {
        let mut i = i;
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    let mut faces: HashMap<[u32; 2], Vec<usize>> = HashMap::new();
    for (i, m) in kept.iter().enumerate() {
        for t in &surface(m).triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                faces.entry([a.min(b), a.max(b)]).or_default().push(i);
            }
        }
    }
    for of in faces.values() {
        if let [a, b] = of[..] {
            let (ra, rb) = (find(&mut root, a), find(&mut root, b));
            root[ra] = rb;
        }
    }
    let mut groups: Vec<Vec<Tag>> = Vec::new();
    let mut group_of: HashMap<usize, usize> = HashMap::new();
    for (i, &m) in kept.iter().enumerate() {
        let r = find(&mut root, i);
        let g = *group_of.entry(r).or_insert_with(|| {
            groups.push(Vec::new());
            groups.len() - 1
        });
        groups[g].push(m);
    }
    // a junction must be on the boundary of every part there (one
    // triangle each): that is where `shared_lines.rs` makes them meet; a
    // part that holds two (a closed shell that another touches along a
    // line, or solids overlapping in a face) would be meshed across it
    for of in faces.values().filter(|of| of.len() > 2) {
        let mut per_group: HashMap<usize, usize> = HashMap::new();
        for &i in of {
            *per_group.entry(find(&mut root, i)).or_default() += 1;
        }
        if per_group.values().any(|&n| n > 1) {
            return None;
        }
    }
    let junctions = junction_edges(model, &kept);
    for &(r, (original, _)) in &repeated {
        log::warn(&format!(
            "{}: Surface {r} is the same {} triangles as Surface {original} (one wall given twice): meshed once",
            c.name(),
            surface(&r).triangles.len()
        ));
    }
    if let Some(e) = junctions.first() {
        let [p, q] = e.map(|v| model.nodes[v as usize]);
        log::info(&format!(
            "{}: its surfaces meet at {} edge(s) of three or more triangles (solids sharing a wall), the first from ({:.6}, {:.6}, {:.6}) to ({:.6}, {:.6}, {:.6}): remeshed in {} parts, {}, that meet node to node there",
            c.name(),
            junctions.len(),
            p[0],
            p[1],
            p[2],
            q[0],
            q[1],
            q[2],
            groups.len(),
            groups
                .iter()
                .map(|g| format!("{g:?}").replace('[', "{").replace(']', "}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Some((groups, repeated))
}

/// Edges ([lo, hi]) of three or more triangles of these surfaces, sorted.
fn junction_edges(model: &Model, members: &[Tag]) -> Vec<[u32; 2]> {
    let mut count: HashMap<[u32; 2], u32> = HashMap::new();
    for m in members {
        for t in &model.surfaces[m].triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry([a.min(b), a.max(b)]).or_default() += 1;
            }
        }
    }
    let mut edges: Vec<[u32; 2]> = count
        .into_iter()
        .filter(|&(_, n)| n > 2)
        .map(|(e, _)| e)
        .collect();
    edges.sort_unstable();
    edges
}

/// Members made of the same triangles as an earlier member (whatever the
/// corner order), with that member and whether they face the other way.
fn repeated_members(model: &Model, members: &[Tag]) -> Vec<(Tag, (Tag, bool))> {
    let sorted = |t: &[u32; 3]| {
        let mut s = *t;
        s.sort_unstable();
        s
    };
    let key = |m: Tag| {
        let mut tris: Vec<[u32; 3]> = model.surfaces[&m].triangles.iter().map(sorted).collect();
        tris.sort_unstable();
        tris
    };
    let keys: Vec<Vec<[u32; 3]>> = members.iter().map(|&m| key(m)).collect();
    let mut out: Vec<(Tag, (Tag, bool))> = Vec::new();
    for (j, &b) in members.iter().enumerate() {
        let original = (0..j).find(|&i| {
            !keys[i].is_empty() && keys[i] == keys[j] && !out.iter().any(|(r, _)| *r == members[i])
        });
        if let Some(i) = original {
            let a = members[i];
            // the first triangle of b, as a has it: a rotation of b's corners or not
            let tb = model.surfaces[&b].triangles[0];
            let ta = model.surfaces[&a]
                .triangles
                .iter()
                .find(|t| sorted(t) == sorted(&tb))
                .expect("same triangles");
            let same_way = (0..3).any(|r| [ta[r], ta[(r + 1) % 3], ta[(r + 2) % 3]] == tb);
            out.push((b, (a, !same_way)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DiscreteSurface;

    /// Two unit cubes side by side (x in [0,1] and [1,2]) as three
    /// surfaces: the left cube's five outer faces, the wall x = 1, the
    /// right cube's five outer faces; each face two triangles. `wall_again`
    /// adds the wall a second time, reversed, as surface 4.
    fn two_cubes(wall_again: bool) -> Model {
        let mut model = Model::new();
        let mut id: HashMap<[i64; 3], u32> = HashMap::new();
        let mut node = |model: &mut Model, p: [i64; 3]| {
            *id.entry(p).or_insert_with(|| {
                model.nodes.push(p.map(|x| x as f64));
                (model.nodes.len() - 1) as u32
            })
        };
        // a square face from its four corners in order, as two triangles
        let mut quad = |model: &mut Model, q: [[i64; 3]; 4]| {
            let v = q.map(|p| node(model, p));
            [[v[0], v[1], v[2]], [v[0], v[2], v[3]]]
        };
        let mut cube_faces = |model: &mut Model, x0: i64, skip_x: i64| {
            let x1 = x0 + 1;
            let mut tris = Vec::new();
            let faces = [
                (x0, [[x0, 0, 0], [x0, 0, 1], [x0, 1, 1], [x0, 1, 0]]),
                (x1, [[x1, 0, 0], [x1, 1, 0], [x1, 1, 1], [x1, 0, 1]]),
                (-1, [[x0, 0, 0], [x1, 0, 0], [x1, 0, 1], [x0, 0, 1]]),
                (-1, [[x0, 1, 0], [x0, 1, 1], [x1, 1, 1], [x1, 1, 0]]),
                (-1, [[x0, 0, 0], [x0, 1, 0], [x1, 1, 0], [x1, 0, 0]]),
                (-1, [[x0, 0, 1], [x1, 0, 1], [x1, 1, 1], [x0, 1, 1]]),
            ];
            for (x, q) in faces {
                if x != skip_x {
                    tris.extend(quad(model, q));
                }
            }
            tris
        };
        let left = cube_faces(&mut model, 0, 1);
        let right = cube_faces(&mut model, 1, 1);
        let wall = quad(&mut model, [[1, 0, 0], [1, 1, 0], [1, 1, 1], [1, 0, 1]]).to_vec();
        let mut surfaces = vec![(1, left), (2, wall.clone()), (3, right)];
        if wall_again {
            surfaces.push((4, wall.iter().map(|&[a, b, c]| [a, c, b]).collect()));
        }
        for (tag, triangles) in surfaces {
            model.surfaces.insert(
                tag,
                DiscreteSurface {
                    tag,
                    triangles,
                    source: "two_cubes".into(),
                    solid_name: String::new(),
                    clean_report: Default::default(),
                },
            );
        }
        model
    }

    fn compound_of_all(model: &mut Model, style: CompoundStyle) {
        let members: Vec<Tag> = model.surfaces.keys().copied().collect();
        model.compounds.insert(
            100,
            Compound {
                tag: 100,
                members,
                style,
                part_of: None,
            },
        );
    }

    #[test]
    fn solids_sharing_a_wall_are_remeshed_in_one_part_per_sheet() {
        let mut model = two_cubes(false);
        // the wall's rim: 4 edges of the left cube, the wall and the right cube
        assert_eq!(junction_edges(&model, &[1, 2, 3]).len(), 4);
        compound_of_all(&mut model, CompoundStyle::NewEntity);
        let j = split(&model).expect("split");
        let parts = &j.parts[&100];
        let members: Vec<Vec<Tag>> = parts
            .iter()
            .map(|p| j.model.compounds[p].members.clone())
            .collect();
        assert_eq!(members, vec![vec![1], vec![2], vec![3]]);
        assert!(
            parts
                .iter()
                .all(|p| j.model.compounds[p].part_of == Some(100)
                    && !model.compounds.contains_key(p))
        );
        assert!(j.repeats.is_empty());
        assert_eq!(
            j.model.compounds[&parts[1]].name(),
            "Compound Surface 100 (part {2})"
        );
    }

    #[test]
    fn a_wall_given_twice_is_meshed_once_and_copied_facing_its_own_way() {
        let mut model = two_cubes(true);
        compound_of_all(&mut model, CompoundStyle::InPlace);
        let j = split(&model).expect("split");
        assert_eq!(j.repeats, HashMap::from([(4, (2, true))]));
        assert!(!j.model.surfaces.contains_key(&4));
        // pretend meshes: each member's own triangles
        let meshed: HashMap<Tag, Vec<[u32; 3]>> = [1, 2, 3]
            .map(|m| (m, model.surfaces[&m].triangles.clone()))
            .into();
        let out = j.assemble(&model.compounds[&100], &meshed);
        assert_eq!(out.len(), 4);
        assert_eq!(out[3], (4, model.surfaces[&4].triangles.clone()));
        // a 2.x compound has the wall once
        model.compounds[&100].style = CompoundStyle::NewEntity;
        let out = j.assemble(&model.compounds[&100], &meshed);
        assert_eq!(out[0].1.len(), 10 + 2 + 10);
    }

    #[test]
    fn a_compound_without_junctions_is_not_split() {
        let mut model = two_cubes(false);
        model.surfaces.shift_remove(&2);
        model.surfaces.shift_remove(&3);
        compound_of_all(&mut model, CompoundStyle::NewEntity);
        assert!(split(&model).is_none());
    }

    /// Move the wall's triangles into surface 3; the compound over
    /// surfaces 1 and 3 meets at the wall's rim and cannot be split.
    fn wall_joins_the_right_surface_and_is_left_whole(mut model: Model) {
        let wall = model.surfaces[&2].triangles.clone();
        model.surfaces[&3].triangles.extend(wall);
        model.surfaces.shift_remove(&2);
        compound_of_all(&mut model, CompoundStyle::NewEntity);
        assert_eq!(junction_edges(&model, &[1, 3]).len(), 4);
        assert!(split(&model).is_none());
    }

    #[test]
    fn an_open_box_on_a_closed_cube_is_left_whole() {
        // the wall joins the right cube's faces: a closed cube, and the
        // left box (open at x = 1) meets it along the wall's rim, which is
        // no boundary of the cube: the cube would be meshed across it
        wall_joins_the_right_surface_and_is_left_whole(two_cubes(false));
    }

    #[test]
    fn a_part_with_three_triangles_at_a_junction_is_left_whole() {
        // the right surface: its cube's four side faces and the wall; the
        // left surface: the left box and the right cube's far face x = 2,
        // which joins the two across ordinary edges, so one part would hold
        // all three triangles at the wall's rim
        let mut model = two_cubes(false);
        let far: Vec<[u32; 3]> = model.surfaces[&3]
            .triangles
            .iter()
            .copied()
            .filter(|t| t.iter().all(|&v| model.nodes[v as usize][0] == 2.0))
            .collect();
        assert_eq!(far.len(), 2);
        model.surfaces[&3].triangles.retain(|t| !far.contains(t));
        model.surfaces[&1].triangles.extend(far);
        wall_joins_the_right_surface_and_is_left_whole(model);
    }
}
