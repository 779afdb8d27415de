//! A reader for ASCII MSH 4.1 and 2.2 (nodes, triangles, tetrahedra), enough to
//! compute statistics of harmesh's and Gmsh's outputs.

use std::collections::HashMap;
use std::path::Path;

use crate::diag::{Error, Result};
use crate::model::Point;

pub struct ReadMesh {
    pub nodes: Vec<Point>,
    pub triangles: Vec<[u32; 3]>,
    pub tetrahedra: Vec<[u32; 4]>,
    /// Elementary entity tag of each triangle (STL: the solid's number, from 1).
    pub triangle_entity: Vec<i32>,
    /// For STL input: distinct nodes closer than Merge's weld tolerance.
    pub near_duplicate_nodes: Option<usize>,
}

pub fn read_msh(path: &Path) -> Result<ReadMesh> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Error::input(
            path,
            None,
            format!("cannot read the file (ASCII MSH expected): {e}"),
        )
    })?;
    parse_msh(&text).map_err(|(line, msg)| Error::input(path, Some(format!("line {line}")), msg))
}

type PErr = (usize, String);

struct Lines<'a> {
    it: std::iter::Enumerate<std::str::Lines<'a>>,
    line: usize,
}

impl<'a> Lines<'a> {
    fn next(&mut self) -> Result2<&'a str> {
        match self.it.next() {
            Some((i, l)) => {
                self.line = i + 1;
                Ok(l.trim())
            }
            None => Err((self.line, "unexpected end of file".into())),
        }
    }
    fn nums<T: std::str::FromStr>(&mut self) -> Result2<Vec<T>> {
        let l = self.next()?;
        l.split_whitespace()
            .map(|t| {
                t.parse::<T>()
                    .map_err(|_| (self.line, format!("expected numbers, found '{l}'")))
            })
            .collect()
    }
}

type Result2<T> = std::result::Result<T, PErr>;

pub fn parse_msh(text: &str) -> Result2<ReadMesh> {
    let mut ls = Lines {
        it: text.lines().enumerate(),
        line: 0,
    };
    let mut version = 0.0f64;
    let mut node_index: HashMap<u64, u32> = HashMap::new();
    let mut nodes = Vec::new();
    let mut raw_tris: Vec<[u64; 3]> = Vec::new();
    let mut tri_entity: Vec<i32> = Vec::new();
    let mut raw_tets: Vec<[u64; 4]> = Vec::new();
    while let Some((i, l)) = ls.it.next() {
        ls.line = i + 1;
        match l.trim() {
            "$MeshFormat" => {
                let v = ls.next()?;
                let mut p = v.split_whitespace();
                version = p.next().and_then(|x| x.parse().ok()).unwrap_or(0.0);
                if p.next() != Some("0") {
                    return Err((
                        ls.line,
                        "binary MSH files are not supported; write ASCII".into(),
                    ));
                }
                if !(2.0..5.0).contains(&version) {
                    return Err((ls.line, format!("unsupported MSH version {version}")));
                }
            }
            "$Nodes" if version >= 4.0 => {
                let h: Vec<u64> = ls.nums()?;
                let nblocks = *h
                    .first()
                    .ok_or((ls.line, "empty $Nodes header".to_string()))?;
                for _ in 0..nblocks {
                    let b: Vec<f64> = ls.nums()?;
                    if b.len() < 4 {
                        return Err((ls.line, "bad node block header".into()));
                    }
                    let (param, n) = (b[2] as u64, b[3] as usize);
                    let mut tags = Vec::with_capacity(n);
                    for _ in 0..n {
                        tags.push(ls.nums::<u64>()?[0]);
                    }
                    for t in tags {
                        let c: Vec<f64> = ls.nums()?;
                        if c.len() < 3 || (param != 0 && c.len() < 4) {
                            return Err((ls.line, "bad node coordinates".into()));
                        }
                        node_index.insert(t, nodes.len() as u32);
                        nodes.push([c[0], c[1], c[2]]);
                    }
                }
            }
            "$Nodes" => {
                let n = ls.nums::<usize>()?[0];
                for _ in 0..n {
                    let c: Vec<f64> = ls.nums()?;
                    if c.len() < 4 {
                        return Err((ls.line, "bad node line".into()));
                    }
                    node_index.insert(c[0] as u64, nodes.len() as u32);
                    nodes.push([c[1], c[2], c[3]]);
                }
            }
            "$Elements" if version >= 4.0 => {
                let h: Vec<u64> = ls.nums()?;
                for _ in 0..h[0] {
                    let b: Vec<u64> = ls.nums()?;
                    if b.len() < 4 {
                        return Err((ls.line, "bad element block header".into()));
                    }
                    let (etype, n) = (b[2], b[3] as usize);
                    for _ in 0..n {
                        let e: Vec<u64> = ls.nums()?;
                        push_element(etype, &e[1..], &mut raw_tris, &mut raw_tets);
                        if etype == 2 {
                            tri_entity.push(b[1] as i32);
                        }
                    }
                }
            }
            "$Elements" => {
                let n = ls.nums::<usize>()?[0];
                for _ in 0..n {
                    let e: Vec<u64> = ls.nums()?;
                    if e.len() < 3 {
                        return Err((ls.line, "bad element line".into()));
                    }
                    let ntags = e[2] as usize;
                    if e.len() < 3 + ntags {
                        return Err((ls.line, "bad element line".into()));
                    }
                    push_element(e[1], &e[3 + ntags..], &mut raw_tris, &mut raw_tets);
                    if e[1] == 2 {
                        tri_entity.push(if ntags >= 2 { e[4] as i32 } else { 0 });
                    }
                }
            }
            _ => {}
        }
    }
    if version == 0.0 {
        return Err((1, "no $MeshFormat section: not an MSH file".into()));
    }
    let map = |t: u64| {
        node_index
            .get(&t)
            .copied()
            .ok_or((0usize, format!("element refers to unknown node {t}")))
    };
    let triangles = raw_tris
        .iter()
        .map(|t| Ok([map(t[0])?, map(t[1])?, map(t[2])?]))
        .collect::<Result2<Vec<_>>>()?;
    let tetrahedra = raw_tets
        .iter()
        .map(|t| Ok([map(t[0])?, map(t[1])?, map(t[2])?, map(t[3])?]))
        .collect::<Result2<Vec<_>>>()?;
    Ok(ReadMesh {
        nodes,
        triangles,
        tetrahedra,
        triangle_entity: tri_entity,
        near_duplicate_nodes: None,
    })
}

fn push_element(etype: u64, nodes: &[u64], tris: &mut Vec<[u64; 3]>, tets: &mut Vec<[u64; 4]>) {
    match etype {
        2 if nodes.len() >= 3 => tris.push([nodes[0], nodes[1], nodes[2]]),
        4 if nodes.len() >= 4 => tets.push([nodes[0], nodes[1], nodes[2], nodes[3]]),
        _ => {}
    }
}
