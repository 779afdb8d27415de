//! A reader for ASCII MSH 4.1 and 2.2 (nodes, triangles, tetrahedra), enough to
//! compute statistics of harmesh's and Gmsh's outputs and to merge a surface
//! mesh. Every malformed line is an error with its line number: counts are
//! checked against what follows (never trusted for an allocation), node
//! coordinates must be finite, tags must fit, and an element must have all
//! its nodes.

use std::collections::HashMap;
use std::path::Path;

use crate::diag::{Error, Result};
use crate::mesh::vec3::Point;

/// The elements of a mesh file (MSH, STL or VTK) as they are.
pub struct ReadMesh {
    /// Every node; elements index into it (0-based).
    pub nodes: Vec<Point>,
    /// 2-node line elements (MSH only).
    pub lines: Vec<[u32; 2]>,
    /// 3-node triangles.
    pub triangles: Vec<[u32; 3]>,
    /// 4-node tetrahedra.
    pub tetrahedra: Vec<[u32; 4]>,
    /// 4-node quadrangles (MSH only).
    pub quadrangles: Vec<[u32; 4]>,
    /// 6-node prisms, in Gmsh's order (MSH only).
    pub prisms: Vec<[u32; 6]>,
    /// Elementary entity tag of each triangle (STL: the solid's number, from 1).
    pub triangle_entity: Vec<i32>,
    /// Elementary entity tag of each line, quadrangle, tetrahedron and prism.
    pub other_entity: OtherEntities,
    /// Physical groups: dimension, tag, name (`$PhysicalNames`), entities.
    pub physicals: Vec<crate::model::PhysicalGroup>,
    /// For STL input: distinct nodes closer than Merge's weld tolerance.
    pub near_duplicate_nodes: Option<usize>,
}

/// Whether the file starts as an MSH file does (`$MeshFormat`), whatever its name.
pub fn looks_like_msh(path: &Path) -> bool {
    use std::io::Read;
    let mut head = [0u8; 64];
    let n = std::fs::File::open(path)
        .and_then(|mut f| f.read(&mut head))
        .unwrap_or(0);
    let text = String::from_utf8_lossy(&head[..n]);
    text.trim_start().starts_with("$MeshFormat")
}

/// Read an ASCII MSH 4.1 or 2.2 file.
pub fn read_msh(path: &Path) -> Result<ReadMesh> {
    let bytes = std::fs::read(path)
        .map_err(|e| Error::input(path, None, format!("cannot read the file: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|_| {
        Error::input(
            path,
            None,
            "not an ASCII MSH file (binary MSH is not read; write ASCII)",
        )
    })?;
    parse_msh(&text).map_err(|(line, msg)| Error::input(path, Some(format!("line {line}")), msg))
}

type PErr = (usize, String);
type Result2<T> = std::result::Result<T, PErr>;

/// The lines of the file with their numbers (1-based).
struct Lines<'a> {
    it: std::iter::Enumerate<std::str::Lines<'a>>,
    line: usize,
    remaining: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Lines {
            it: text.lines().enumerate(),
            line: 0,
            remaining: text.lines().count(),
        }
    }

    fn next_line(&mut self) -> Option<&'a str> {
        let (i, l) = self.it.next()?;
        self.line = i + 1;
        self.remaining = self.remaining.saturating_sub(1);
        Some(l.trim())
    }

    fn next(&mut self) -> Result2<&'a str> {
        self.next_line()
            .ok_or((self.line, "unexpected end of file".into()))
    }

    fn err<T>(&self, m: impl Into<String>) -> Result2<T> {
        Err((self.line, m.into()))
    }

    /// The numbers of the next line (at least `min` of them).
    fn nums<T: std::str::FromStr>(&mut self, min: usize, what: &str) -> Result2<Vec<T>> {
        let l = self.next()?;
        let v: Vec<T> = l
            .split_whitespace()
            .map(|t| t.parse::<T>())
            .collect::<std::result::Result<_, _>>()
            .or_else(|_| self.err(format!("expected {what}, found '{}'", cut(l))))?;
        if v.len() < min {
            return self.err(format!("expected {what}, found '{}'", cut(l)));
        }
        Ok(v)
    }

    /// A count read from the file, of items of at least `lines_each` lines,
    /// checked against the lines left.
    fn count(&self, n: u64, lines_each: usize, what: &str) -> Result2<usize> {
        if (n as u128) * (lines_each as u128) > self.remaining as u128 {
            return self.err(format!(
                "the header says {n} {what}, more than the file holds"
            ));
        }
        Ok(n as usize)
    }
}

/// At most 60 characters of a line, for messages.
fn cut(l: &str) -> String {
    if l.chars().count() > 60 {
        format!("{}...", l.chars().take(60).collect::<String>())
    } else {
        l.to_string()
    }
}

fn entity_tag(lines: &Lines<'_>, t: i64) -> Result2<i32> {
    i32::try_from(t).or_else(|_| lines.err(format!("entity tag {t} is out of range")))
}

fn finite_point(lines: &Lines<'_>, c: &[f64]) -> Result2<Point> {
    let p = [c[0], c[1], c[2]];
    if p.iter().any(|x| !x.is_finite()) {
        return lines.err(format!(
            "node coordinates ({}, {}, {}) are not finite numbers",
            p[0], p[1], p[2]
        ));
    }
    Ok(p)
}

/// The elementary entity of each element of the other types, in order.
#[derive(Debug, Default, Clone)]
pub struct OtherEntities {
    /// Of each line.
    pub lines: Vec<i32>,
    /// Of each quadrangle.
    pub quadrangles: Vec<i32>,
    /// Of each tetrahedron.
    pub tetrahedra: Vec<i32>,
    /// Of each prism.
    pub prisms: Vec<i32>,
}

/// Raw elements with the line they were on, before node tags are resolved.
#[derive(Default)]
struct Raw {
    lines: Vec<([u64; 2], usize)>,
    triangles: Vec<([u64; 3], usize)>,
    tetrahedra: Vec<([u64; 4], usize)>,
    quadrangles: Vec<([u64; 4], usize)>,
    prisms: Vec<([u64; 6], usize)>,
    triangle_entity: Vec<i32>,
    other: OtherEntities,
    /// (dimension, physical tag, entity) of MSH 2.2 element tags.
    physical_of: std::collections::BTreeSet<(u8, i32, i32)>,
}

/// Physical groups from (dimension, physical tag, entity) triples, each
/// entity once per group, ordered by dimension and tag, named from `names`.
pub(crate) fn physical_groups(
    triples: impl IntoIterator<Item = (u8, i32, i32)>,
    names: &HashMap<(u8, i32), String>,
) -> Vec<crate::model::PhysicalGroup> {
    let mut groups: std::collections::BTreeMap<(u8, i32), Vec<i32>> = Default::default();
    for (dim, physical, entity) in triples {
        let list = groups.entry((dim, physical)).or_default();
        if !list.contains(&entity) {
            list.push(entity);
        }
    }
    groups
        .into_iter()
        .map(|((dim, tag), entities)| crate::model::PhysicalGroup {
            dim,
            tag,
            name: names.get(&(dim, tag)).cloned(),
            entities,
        })
        .collect()
}

/// The dimension of an MSH element type harmesh reads.
fn element_dim(etype: i64) -> Option<u8> {
    match etype {
        1 => Some(1),
        2 | 3 => Some(2),
        4 | 6 => Some(3),
        _ => None,
    }
}

impl Raw {
    fn push(&mut self, lines: &Lines<'_>, etype: i64, nodes: &[u64], entity: i32) -> Result2<()> {
        let (need, name) = match etype {
            1 => (2, "line"),
            2 => (3, "triangle"),
            3 => (4, "quadrangle"),
            4 => (4, "tetrahedron"),
            6 => (6, "prism"),
            _ => return Ok(()),
        };
        if nodes.len() < need {
            return lines.err(format!(
                "a {name} has {} nodes, {need} expected",
                nodes.len()
            ));
        }
        match etype {
            1 => {
                self.lines.push(([nodes[0], nodes[1]], lines.line));
                self.other.lines.push(entity);
            }
            2 => {
                self.triangles
                    .push(([nodes[0], nodes[1], nodes[2]], lines.line));
                self.triangle_entity.push(entity);
            }
            3 => {
                self.quadrangles
                    .push(([nodes[0], nodes[1], nodes[2], nodes[3]], lines.line));
                self.other.quadrangles.push(entity);
            }
            6 => {
                self.prisms.push((
                    [nodes[0], nodes[1], nodes[2], nodes[3], nodes[4], nodes[5]],
                    lines.line,
                ));
                self.other.prisms.push(entity);
            }
            _ => {
                self.tetrahedra
                    .push(([nodes[0], nodes[1], nodes[2], nodes[3]], lines.line));
                self.other.tetrahedra.push(entity);
            }
        }
        Ok(())
    }
}

/// Parse the text of an ASCII MSH 4.1 or 2.2 file; an error gives its line.
pub fn parse_msh(text: &str) -> Result2<ReadMesh> {
    let mut ls = Lines::new(text);
    let mut version = 0.0f64;
    let mut node_index: HashMap<u64, u32> = HashMap::new();
    let mut nodes = Vec::new();
    let mut raw = Raw::default();
    let mut names: HashMap<(u8, i32), String> = HashMap::new();
    // MSH 4: the physical tags of each (dimension, entity) from $Entities
    let mut entity_physicals: Vec<(u8, i32, i32)> = Vec::new();
    while let Some(l) = ls.next_line() {
        match l {
            "$PhysicalNames" => {
                let n = ls.nums::<u64>(1, "the number of physical names")?[0];
                for _ in 0..ls.count(n, 1, "physical names")? {
                    let line = ls.next()?;
                    let mut p = line.splitn(3, char::is_whitespace);
                    let dim = p.next().and_then(|x| x.parse::<u8>().ok());
                    let tag = p.next().and_then(|x| x.parse::<i32>().ok());
                    let name = p.next().map(|x| x.trim().trim_matches('"').to_string());
                    match (dim, tag, name) {
                        (Some(d), Some(t), Some(n)) if d <= 3 => {
                            names.insert((d, t), n);
                        }
                        _ => return ls.err("a physical name line is not: dim tag \"name\""),
                    }
                }
            }
            "$Entities" if version >= 4.0 => {
                let h: Vec<u64> =
                    ls.nums(4, "the $Entities header (points curves surfaces volumes)")?;
                for dim in 0..4u8 {
                    for _ in 0..ls.count(h[dim as usize], 1, "entities")? {
                        let e: Vec<f64> =
                            ls.nums(if dim == 0 { 5 } else { 8 }, "an entity line")?;
                        let at = if dim == 0 { 4 } else { 7 };
                        let n = e[at].max(0.0) as usize;
                        if e.len() < at + 1 + n {
                            return ls.err("an entity line with fewer physical tags than it says");
                        }
                        let tag = entity_tag(&ls, e[0] as i64)?;
                        for &p in &e[at + 1..at + 1 + n] {
                            entity_physicals.push((dim, p as i32, tag));
                        }
                    }
                }
            }
            "$MeshFormat" => {
                let v = ls.next()?;
                let mut p = v.split_whitespace();
                version = p.next().and_then(|x| x.parse().ok()).unwrap_or(0.0);
                if p.next() != Some("0") {
                    return ls.err("binary MSH files are not supported; write ASCII");
                }
                if !(2.0..5.0).contains(&version) {
                    return ls.err(format!("unsupported MSH version {version}"));
                }
            }
            "$Nodes" | "$Elements" if version == 0.0 => {
                return ls.err(format!("{l} before $MeshFormat"));
            }
            "$Nodes" if version >= 4.0 => {
                let h: Vec<u64> =
                    ls.nums(1, "the $Nodes header (blocks, nodes, min tag, max tag)")?;
                let nblocks = ls.count(h[0], 1, "node blocks")?;
                for _ in 0..nblocks {
                    let b: Vec<i64> =
                        ls.nums(4, "a node block header (dim, tag, parametric, count)")?;
                    let (param, n) = (b[2], ls.count(b[3].max(0) as u64, 2, "nodes in a block")?);
                    let mut tags = Vec::with_capacity(n);
                    for _ in 0..n {
                        tags.push(ls.nums::<u64>(1, "a node tag")?[0]);
                    }
                    let need = if param != 0 { 4 } else { 3 };
                    for t in tags {
                        let c: Vec<f64> = ls.nums(need, "node coordinates x y z")?;
                        let p = finite_point(&ls, &c)?;
                        if node_index.insert(t, nodes.len() as u32).is_some() {
                            return ls.err(format!("node {t} is defined twice"));
                        }
                        nodes.push(p);
                    }
                }
            }
            "$Nodes" => {
                let n = ls.nums::<u64>(1, "the number of nodes")?[0];
                let n = ls.count(n, 1, "nodes")?;
                for _ in 0..n {
                    let c: Vec<f64> = ls.nums(4, "a node line (tag x y z)")?;
                    let p = finite_point(&ls, &c[1..])?;
                    if c[0] < 0.0 || c[0].fract() != 0.0 {
                        return ls.err(format!("{} is not a node tag", c[0]));
                    }
                    if node_index.insert(c[0] as u64, nodes.len() as u32).is_some() {
                        return ls.err(format!("node {} is defined twice", c[0]));
                    }
                    nodes.push(p);
                }
            }
            "$Elements" if version >= 4.0 => {
                let h: Vec<u64> = ls.nums(
                    1,
                    "the $Elements header (blocks, elements, min tag, max tag)",
                )?;
                let nblocks = ls.count(h[0], 1, "element blocks")?;
                for _ in 0..nblocks {
                    let b: Vec<i64> =
                        ls.nums(4, "an element block header (dim, tag, type, count)")?;
                    let entity = entity_tag(&ls, b[1])?;
                    let n = ls.count(b[3].max(0) as u64, 1, "elements in a block")?;
                    for _ in 0..n {
                        let e: Vec<u64> = ls.nums(1, "an element line (tag and nodes)")?;
                        raw.push(&ls, b[2], &e[1..], entity)?;
                    }
                }
            }
            "$Elements" => {
                let n = ls.nums::<u64>(1, "the number of elements")?[0];
                let n = ls.count(n, 1, "elements")?;
                for _ in 0..n {
                    let e: Vec<i64> =
                        ls.nums(3, "an element line (tag type ntags tags... nodes...)")?;
                    let ntags = e[2].max(0) as usize;
                    if e.len() < 3 + ntags {
                        return ls.err("an element line with fewer tags than it says");
                    }
                    let entity = if ntags >= 2 {
                        entity_tag(&ls, e[4])?
                    } else {
                        0
                    };
                    if let (Some(dim), true) = (element_dim(e[1]), ntags >= 2) {
                        if e[3] != 0 {
                            raw.physical_of
                                .insert((dim, entity_tag(&ls, e[3])?, entity));
                        }
                    }
                    let nodes: Vec<u64> = e[3 + ntags..].iter().map(|&v| v.max(0) as u64).collect();
                    raw.push(&ls, e[1], &nodes, entity)?;
                }
            }
            _ => {}
        }
    }
    if version == 0.0 {
        return Err((1, "no $MeshFormat section: not an MSH file".into()));
    }
    let map = |t: u64, line: usize| {
        node_index
            .get(&t)
            .copied()
            .ok_or((line, format!("element refers to unknown node {t}")))
    };
    let segments = raw
        .lines
        .iter()
        .map(|(t, l)| Ok([map(t[0], *l)?, map(t[1], *l)?]))
        .collect::<Result2<Vec<_>>>()?;
    let triangles = raw
        .triangles
        .iter()
        .map(|(t, l)| Ok([map(t[0], *l)?, map(t[1], *l)?, map(t[2], *l)?]))
        .collect::<Result2<Vec<_>>>()?;
    let tetrahedra = raw
        .tetrahedra
        .iter()
        .map(|(t, l)| {
            Ok([
                map(t[0], *l)?,
                map(t[1], *l)?,
                map(t[2], *l)?,
                map(t[3], *l)?,
            ])
        })
        .collect::<Result2<Vec<_>>>()?;
    let resolve = |list: &[(Vec<u64>, usize)]| -> Result2<Vec<Vec<u32>>> {
        list.iter()
            .map(|(t, l)| t.iter().map(|&v| map(v, *l)).collect())
            .collect()
    };
    let quads: Vec<(Vec<u64>, usize)> = raw
        .quadrangles
        .iter()
        .map(|(t, l)| (t.to_vec(), *l))
        .collect();
    let prisms: Vec<(Vec<u64>, usize)> = raw.prisms.iter().map(|(t, l)| (t.to_vec(), *l)).collect();
    let quadrangles = resolve(&quads)?
        .into_iter()
        .map(|q| [q[0], q[1], q[2], q[3]])
        .collect();
    let prisms = resolve(&prisms)?
        .into_iter()
        .map(|p| [p[0], p[1], p[2], p[3], p[4], p[5]])
        .collect();
    let physicals = physical_groups(
        raw.physical_of.iter().copied().chain(entity_physicals),
        &names,
    );
    Ok(ReadMesh {
        nodes,
        lines: segments,
        triangles,
        tetrahedra,
        quadrangles,
        prisms,
        triangle_entity: raw.triangle_entity,
        other_entity: raw.other,
        physicals,
        near_duplicate_nodes: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRIANGLE41: &str = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 3\n$EndElements\n";

    #[test]
    fn physical_groups_and_names_are_read_in_both_versions() {
        let v22 = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 5 \"inner wall\"\n$EndPhysicalNames\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n$Elements\n2\n1 2 2 5 9 1 2 3\n2 4 2 0 4 1 2 3 4\n$EndElements\n";
        let m = parse_msh(v22).unwrap();
        assert_eq!(m.physicals.len(), 1);
        let g = &m.physicals[0];
        assert_eq!(
            (g.dim, g.tag, g.name.as_deref(), g.entities.as_slice()),
            (2, 5, Some("inner wall"), &[9][..])
        );
        assert_eq!(
            (
                m.triangle_entity.as_slice(),
                m.other_entity.tetrahedra.as_slice()
            ),
            (&[9][..], &[4][..])
        );
        let v41 = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n3 7 \"core\"\n$EndPhysicalNames\n$Entities\n0 0 1 1\n9 0 0 0 1 1 0 0 0\n4 0 0 0 1 1 1 1 7 1 9\n$EndEntities\n$Nodes\n1 4 1 4\n3 4 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n$Elements\n1 1 1 1\n3 4 4 1\n1 1 2 3 4\n$EndElements\n";
        let m = parse_msh(v41).unwrap();
        assert_eq!(m.physicals.len(), 1);
        let g = &m.physicals[0];
        assert_eq!(
            (g.dim, g.tag, g.name.as_deref(), g.entities.as_slice()),
            (3, 7, Some("core"), &[4][..])
        );
    }

    #[test]
    fn a_triangle_in_msh41_is_read() {
        let m = parse_msh(TRIANGLE41).unwrap();
        assert_eq!(m.nodes.len(), 3);
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert_eq!(m.triangle_entity, vec![1]);
    }

    fn error_line(text: &str) -> (usize, String) {
        match parse_msh(text) {
            Err(e) => e,
            Ok(_) => panic!("accepted: {text}"),
        }
    }

    #[test]
    fn empty_header_lines_are_errors_with_their_line() {
        for v in ["4.1", "2.2"] {
            for section in ["$Nodes", "$Elements"] {
                let text = format!("$MeshFormat\n{v} 0 8\n$EndMeshFormat\n{section}\n\n");
                let (line, msg) = error_line(&text);
                assert_eq!(line, 5, "{msg}");
            }
        }
    }

    #[test]
    fn a_huge_count_is_refused_before_any_allocation() {
        let text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1000000000000 1 1000000000000\n2 1 0 1000000000000\n1\n";
        let (_, msg) = error_line(text);
        assert!(msg.contains("more than the file holds"), "{msg}");
    }

    #[test]
    fn non_finite_coordinates_are_refused() {
        let text = TRIANGLE41.replace("1 0 0\n", "nan 0 0\n");
        let (line, msg) = error_line(&text);
        assert_eq!(line, 11);
        assert!(msg.contains("not finite"), "{msg}");
        let text = TRIANGLE41.replace("1 0 0\n", "inf 0 0\n");
        assert!(parse_msh(&text).is_err());
    }

    #[test]
    fn a_triangle_with_two_nodes_is_refused() {
        let text = TRIANGLE41.replace("1 1 2 3\n", "1 1 2\n");
        let (line, msg) = error_line(&text);
        assert_eq!(line, 17);
        assert!(msg.contains("2 nodes"), "{msg}");
    }

    #[test]
    fn an_entity_tag_out_of_range_is_refused() {
        let text = TRIANGLE41.replace("2 1 2 1\n", "2 99999999999 2 1\n");
        let (_, msg) = error_line(&text);
        assert!(msg.contains("out of range"), "{msg}");
    }

    #[test]
    fn an_unknown_node_is_reported_at_its_element() {
        let text = TRIANGLE41.replace("1 1 2 3\n", "1 1 2 9\n");
        let (line, msg) = error_line(&text);
        assert_eq!(line, 17);
        assert!(msg.contains("unknown node 9"), "{msg}");
    }
}
