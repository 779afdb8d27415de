//! A reader for legacy VTK files (`# vtk DataFile`, ASCII or BINARY, format
//! versions up to 5.1) holding POLYDATA or UNSTRUCTURED_GRID: the points, the
//! cells (lines, polylines, triangles, polygons, quads, tetrahedra, wedges)
//! and the named point and cell arrays (SCALARS and FIELD arrays). This is
//! what VMTK writes for centerlines (POLYDATA LINES with a
//! `MaximumInscribedSphereRadius` point array), what Gmsh writes (an
//! unstructured grid of line cells), and what harmesh itself writes.
//!
//! Binary data is big-endian, as the format says. Every count is checked
//! against the bytes left before anything is allocated; errors name the
//! line (ASCII) or the byte (binary).

use std::collections::HashMap;
use std::path::Path;

use crate::diag::{Error, Result};
use crate::mesh::vec3::Point;

/// VTK cell type numbers used here.
pub mod cell {
    pub const VERTEX: u8 = 1;
    pub const LINE: u8 = 3;
    pub const POLY_LINE: u8 = 4;
    pub const TRIANGLE: u8 = 5;
    pub const TRIANGLE_STRIP: u8 = 6;
    pub const POLYGON: u8 = 7;
    pub const QUAD: u8 = 9;
    pub const TETRA: u8 = 10;
    pub const WEDGE: u8 = 13;
}

#[derive(Debug, Default)]
pub struct VtkData {
    pub points: Vec<Point>,
    /// Each cell: its VTK type and point indices.
    pub cells: Vec<(u8, Vec<u32>)>,
    /// Point arrays by name: (components, values).
    pub point_data: HashMap<String, (usize, Vec<f64>)>,
    /// Cell arrays by name: (components, values).
    pub cell_data: HashMap<String, (usize, Vec<f64>)>,
    /// Arrays of the dataset itself (a FIELD before the point and cell
    /// data), by name: (components, values).
    pub field_data: HashMap<String, (usize, Vec<f64>)>,
}

impl VtkData {
    /// Physical names from the dataset's field data, as harmesh and meshio
    /// write them: an array named after the group holding (tag, dim), with
    /// `%20` for a space.
    pub fn physical_names(&self) -> HashMap<(u8, i32), String> {
        self.field_data
            .iter()
            .filter(|(_, (k, v))| *k == 2 && v.len() == 2 && (0.0..=3.0).contains(&v[1]))
            .map(|(name, (_, v))| ((v[1] as u8, v[0] as i32), name.replace("%20", " ")))
            .collect()
    }
}

/// Whether a file starts as a legacy VTK file does.
pub fn looks_like_vtk(bytes: &[u8]) -> bool {
    bytes.starts_with(b"# vtk DataFile")
}

pub fn read_vtk(path: &Path) -> Result<VtkData> {
    let bytes = std::fs::read(path)
        .map_err(|e| Error::input(path, None, format!("cannot read the file: {e}")))?;
    parse_vtk(&bytes).map_err(|(at, msg)| Error::input(path, Some(at), msg))
}

type PErr = (String, String);
type R<T> = std::result::Result<T, PErr>;

/// A cursor over the file: header lines are text, data is text or big-endian binary.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    binary: bool,
}

impl<'a> Cursor<'a> {
    fn line_number(&self) -> usize {
        1 + self.bytes[..self.pos.min(self.bytes.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
    }

    fn at(&self) -> String {
        if self.binary {
            format!("byte {}", self.pos)
        } else {
            format!("line {}", self.line_number())
        }
    }

    fn err<T>(&self, m: impl Into<String>) -> R<T> {
        Err((self.at(), m.into()))
    }

    /// The next non-empty text line, trimmed.
    fn line(&mut self) -> Option<&'a str> {
        while self.pos < self.bytes.len() {
            let start = self.pos;
            let end = self.bytes[start..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(self.bytes.len(), |i| start + i);
            self.pos = (end + 1).min(self.bytes.len());
            let text = std::str::from_utf8(&self.bytes[start..end])
                .unwrap_or("")
                .trim();
            if !text.is_empty() {
                return Some(text);
            }
        }
        None
    }

    /// The next whitespace-separated ASCII token.
    fn token(&mut self) -> Option<&'a str> {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        (self.pos > start).then(|| std::str::from_utf8(&self.bytes[start..self.pos]).unwrap_or(""))
    }

    /// `n` numbers of VTK type `ty` (text or binary).
    fn numbers(&mut self, n: usize, ty: &str) -> R<Vec<f64>> {
        let size = type_size(ty).ok_or_else(|| (self.at(), format!("unknown data type '{ty}'")))?;
        if self.binary {
            // the data starts after the header line's newline
            let need = n.saturating_mul(size);
            if self.bytes.len() - self.pos.min(self.bytes.len()) < need {
                return self.err(format!(
                    "{n} values of {ty} do not fit in the rest of the file"
                ));
            }
            let data = &self.bytes[self.pos..self.pos + need];
            self.pos += need;
            Ok(data
                .chunks_exact(size)
                .map(|c| decode_big_endian(c, ty))
                .collect())
        } else {
            // at least one byte per number
            if n > self.bytes.len() - self.pos.min(self.bytes.len()) {
                return self.err(format!("{n} values announced, more than the file holds"));
            }
            let mut out = Vec::with_capacity(n);
            for _ in 0..n {
                let t = self
                    .token()
                    .ok_or_else(|| (self.at(), format!("expected {n} values, the file ends")))?;
                let v = t
                    .parse::<f64>()
                    .or_else(|_| self.err(format!("expected a number, found '{}'", cut(t))))?;
                out.push(v);
            }
            Ok(out)
        }
    }

    /// After binary data, skip to the start of the next text line.
    fn end_of_data(&mut self) {
        if self.binary {
            while self.pos < self.bytes.len() && self.bytes[self.pos] == b'\n' {
                self.pos += 1;
            }
        }
    }
}

fn cut(t: &str) -> String {
    t.chars().take(40).collect()
}

fn type_size(ty: &str) -> Option<usize> {
    Some(match ty.to_ascii_lowercase().as_str() {
        "bit" | "unsigned_char" | "char" => 1,
        "unsigned_short" | "short" => 2,
        "unsigned_int" | "int" | "float" => 4,
        "unsigned_long" | "long" | "double" | "vtktypeint64" | "vtktypeuint64" => 8,
        _ => return None,
    })
}

fn decode_big_endian(c: &[u8], ty: &str) -> f64 {
    match (ty.to_ascii_lowercase().as_str(), c.len()) {
        ("float", 4) => f32::from_be_bytes(c.try_into().unwrap()) as f64,
        ("double", 8) => f64::from_be_bytes(c.try_into().unwrap()),
        ("char", 1) => c[0] as i8 as f64,
        ("short", 2) => i16::from_be_bytes(c.try_into().unwrap()) as f64,
        ("int", 4) => i32::from_be_bytes(c.try_into().unwrap()) as f64,
        ("long" | "vtktypeint64", 8) => i64::from_be_bytes(c.try_into().unwrap()) as f64,
        (_, 1) => c[0] as f64,
        (_, 2) => u16::from_be_bytes(c.try_into().unwrap()) as f64,
        (_, 4) => u32::from_be_bytes(c.try_into().unwrap()) as f64,
        (_, 8) => u64::from_be_bytes(c.try_into().unwrap()) as f64,
        _ => f64::NAN,
    }
}

fn count(c: &Cursor<'_>, t: Option<&str>, what: &str) -> R<usize> {
    t.and_then(|t| t.parse::<usize>().ok())
        .ok_or_else(|| (c.at(), format!("expected the number of {what}")))
}

fn index(c: &Cursor<'_>, v: f64, points: usize) -> R<u32> {
    if v < 0.0 || v.fract() != 0.0 || v as usize >= points {
        return c.err(format!("point index {v} is not one of the {points} points"));
    }
    Ok(v as u32)
}

pub fn parse_vtk(bytes: &[u8]) -> R<VtkData> {
    let mut c = Cursor {
        bytes,
        pos: 0,
        binary: false,
    };
    let first = c.line().unwrap_or("");
    if !first.starts_with("# vtk DataFile") {
        return Err((
            "line 1".into(),
            "not a legacy VTK file (no '# vtk DataFile' line)".into(),
        ));
    }
    let new_cells = first
        .rsplit(' ')
        .next()
        .and_then(|v| v.parse::<f64>().ok())
        .is_some_and(|v| v >= 5.0);
    let _title = c.line();
    match c.line() {
        Some(f) if f.eq_ignore_ascii_case("ascii") => {}
        Some(f) if f.eq_ignore_ascii_case("binary") => c.binary = true,
        _ => return c.err("expected ASCII or BINARY"),
    }
    let mut data = VtkData::default();
    // which arrays the next section fills, and for how many entries
    let mut attach: Option<(bool, usize)> = None;
    // UNSTRUCTURED_GRID cells wait for their CELL_TYPES
    let mut grid_cells: Vec<Vec<u32>> = Vec::new();
    let mut polydata = false;
    while let Some(line) = c.line() {
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or("").to_ascii_uppercase();
        match key.as_str() {
            "DATASET" => {
                let kind = words.next().unwrap_or("").to_ascii_uppercase();
                match kind.as_str() {
                    "POLYDATA" => polydata = true,
                    "UNSTRUCTURED_GRID" => polydata = false,
                    other => {
                        return c.err(format!(
                            "DATASET {other} is not read (POLYDATA and UNSTRUCTURED_GRID are)"
                        ))
                    }
                }
            }
            "POINTS" => {
                let n = count(&c, words.next(), "points")?;
                let ty = words.next().unwrap_or("float").to_string();
                let v = c.numbers(n.saturating_mul(3), &ty)?;
                c.end_of_data();
                data.points = v.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
                if let Some(p) = data
                    .points
                    .iter()
                    .find(|p| p.iter().any(|x| !x.is_finite()))
                {
                    return c.err(format!(
                        "a point ({}, {}, {}) is not finite",
                        p[0], p[1], p[2]
                    ));
                }
            }
            "VERTICES" | "LINES" | "POLYGONS" | "TRIANGLE_STRIPS" | "CELLS" => {
                let n = count(&c, words.next(), "cells")?;
                let size = count(&c, words.next(), "cell entries")?;
                let lists = if new_cells {
                    read_offsets_cells(&mut c, n)?
                } else {
                    let flat = c.numbers(size, "int")?;
                    c.end_of_data();
                    split_counted(&c, &flat, n)?
                };
                let np = data.points.len();
                let mut checked = Vec::with_capacity(lists.len());
                for l in lists {
                    checked.push(
                        l.iter()
                            .map(|&v| index(&c, v, np))
                            .collect::<R<Vec<u32>>>()?,
                    );
                }
                if key == "CELLS" {
                    grid_cells = checked;
                } else {
                    let t = match key.as_str() {
                        "VERTICES" => cell::VERTEX,
                        "LINES" => cell::POLY_LINE,
                        "POLYGONS" => cell::POLYGON,
                        _ => cell::TRIANGLE_STRIP,
                    };
                    data.cells.extend(checked.into_iter().map(|l| (t, l)));
                }
            }
            "CELL_TYPES" => {
                let n = count(&c, words.next(), "cell types")?;
                if n != grid_cells.len() {
                    return c.err(format!(
                        "CELL_TYPES lists {n} types for {} cells",
                        grid_cells.len()
                    ));
                }
                let types = c.numbers(n, "int")?;
                c.end_of_data();
                for (t, l) in types.into_iter().zip(std::mem::take(&mut grid_cells)) {
                    data.cells.push((t as u8, l));
                }
            }
            "POINT_DATA" | "CELL_DATA" => {
                let n = count(&c, words.next(), "data entries")?;
                attach = Some((key == "POINT_DATA", n));
            }
            "SCALARS" | "VECTORS" | "NORMALS" => {
                let name = words.next().unwrap_or("").to_string();
                let ty = words.next().unwrap_or("float").to_string();
                let comps = match key.as_str() {
                    "SCALARS" => words.next().and_then(|x| x.parse().ok()).unwrap_or(1),
                    _ => 3,
                };
                let Some((on_points, n)) = attach else {
                    return c.err(format!("{key} before POINT_DATA or CELL_DATA"));
                };
                if key == "SCALARS" {
                    // an optional LOOKUP_TABLE line
                    let save = c.pos;
                    match c.line() {
                        Some(l) if l.to_ascii_uppercase().starts_with("LOOKUP_TABLE") => {}
                        _ => c.pos = save,
                    }
                }
                let v = c.numbers(n.saturating_mul(comps), &ty)?;
                c.end_of_data();
                let target = if on_points {
                    &mut data.point_data
                } else {
                    &mut data.cell_data
                };
                target.insert(name, (comps, v));
            }
            "FIELD" => {
                let _field_name = words.next();
                let arrays = count(&c, words.next(), "arrays")?;
                for _ in 0..arrays {
                    let Some(head) = c.line() else {
                        return c.err("the file ends inside a FIELD");
                    };
                    let w: Vec<&str> = head.split_whitespace().collect();
                    if w.len() < 4 {
                        return c.err(format!(
                            "expected 'name components tuples type', found '{}'",
                            cut(head)
                        ));
                    }
                    let comps: usize = w[1].parse().or_else(|_| c.err("bad component count"))?;
                    let tuples: usize = w[2].parse().or_else(|_| c.err("bad tuple count"))?;
                    let v = c.numbers(comps.saturating_mul(tuples), w[3])?;
                    c.end_of_data();
                    let target = match attach {
                        Some((true, _)) => &mut data.point_data,
                        Some((false, _)) => &mut data.cell_data,
                        None => &mut data.field_data,
                    };
                    target.insert(w[0].to_string(), (comps, v));
                }
            }
            "LOOKUP_TABLE" => {
                let n = count(&c, words.nth(1), "table entries")?;
                c.numbers(n.saturating_mul(4), "float")?;
                c.end_of_data();
            }
            "METADATA" => {
                // a block of text ended by an empty line
                while let Some(l) = next_raw_line(&mut c) {
                    if l.trim().is_empty() {
                        break;
                    }
                }
            }
            _ => {
                if polydata || !data.points.is_empty() {
                    return c.err(format!("unexpected '{}' in the file", cut(line)));
                }
            }
        }
    }
    if !grid_cells.is_empty() {
        return c.err("CELLS without CELL_TYPES");
    }
    Ok(data)
}

fn next_raw_line<'a>(c: &mut Cursor<'a>) -> Option<&'a str> {
    if c.pos >= c.bytes.len() {
        return None;
    }
    let start = c.pos;
    let end = c.bytes[start..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(c.bytes.len(), |i| start + i);
    c.pos = (end + 1).min(c.bytes.len());
    std::str::from_utf8(&c.bytes[start..end]).ok()
}

/// "n i0 i1 ... " lists (format < 5).
fn split_counted(c: &Cursor<'_>, flat: &[f64], n: usize) -> R<Vec<Vec<f64>>> {
    let mut out = Vec::with_capacity(n.min(flat.len()));
    let mut k = 0usize;
    for _ in 0..n {
        let m = *flat
            .get(k)
            .ok_or_else(|| (c.at(), "fewer cell entries than announced".to_string()))?;
        if m < 0.0 || m.fract() != 0.0 || k + 1 + m as usize > flat.len() {
            return c.err("a cell's point count runs past its list");
        }
        out.push(flat[k + 1..k + 1 + m as usize].to_vec());
        k += 1 + m as usize;
    }
    Ok(out)
}

/// Format 5.x cells: `OFFSETS type` and `CONNECTIVITY type` arrays.
fn read_offsets_cells(c: &mut Cursor<'_>, n: usize) -> R<Vec<Vec<f64>>> {
    let read_array = |c: &mut Cursor<'_>, name: &str, len: usize| -> R<Vec<f64>> {
        let head = c.line().unwrap_or("");
        let mut w = head.split_whitespace();
        if !w.next().is_some_and(|k| k.eq_ignore_ascii_case(name)) {
            return c.err(format!("expected {name}, found '{}'", cut(head)));
        }
        let ty = w.next().unwrap_or("vtktypeint64").to_string();
        let v = c.numbers(len, &ty)?;
        c.end_of_data();
        Ok(v)
    };
    // n is the number of offsets (cells + 1)
    let offsets = read_array(c, "OFFSETS", n)?;
    let total = offsets.last().copied().unwrap_or(0.0).max(0.0) as usize;
    let conn = read_array(c, "CONNECTIVITY", total)?;
    let mut out = Vec::new();
    for w in offsets.windows(2) {
        let (a, b) = (w[0] as usize, w[1] as usize);
        if a > b || b > conn.len() {
            return c.err("cell offsets out of order");
        }
        out.push(conn[a..b].to_vec());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const POLY: &str = "# vtk DataFile Version 3.0\nvtk output\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n0 0 0 1 0 0 2 0 0\n3 0 0\nLINES 1 5\n4 0 1 2 3\n\nPOINT_DATA 4\nFIELD FieldData 1\nMaximumInscribedSphereRadius 1 4 double\n0.5 0.5 0.6 0.7\n";

    #[test]
    fn a_vmtk_polyline_with_its_radius_array_is_read() {
        let d = parse_vtk(POLY.as_bytes()).unwrap();
        assert_eq!(d.points.len(), 4);
        assert_eq!(d.cells, vec![(cell::POLY_LINE, vec![0, 1, 2, 3])]);
        assert_eq!(
            d.point_data["MaximumInscribedSphereRadius"].1,
            vec![0.5, 0.5, 0.6, 0.7]
        );
    }

    #[test]
    fn an_unstructured_grid_of_lines_is_read() {
        let text = "# vtk DataFile Version 2.0\nt, Created by Gmsh\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 double\n0 0 0\n1 0 0\n2 0 0\n\nCELLS 2 6\n2 0 1\n2 1 2\n\nCELL_TYPES 2\n3\n3\n";
        let d = parse_vtk(text.as_bytes()).unwrap();
        assert_eq!(
            d.cells,
            vec![(cell::LINE, vec![0, 1]), (cell::LINE, vec![1, 2])]
        );
    }

    #[test]
    fn a_binary_file_is_read_big_endian() {
        let mut b =
            b"# vtk DataFile Version 3.0\nt\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 float\n"
                .to_vec();
        for x in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            b.extend_from_slice(&x.to_be_bytes());
        }
        b.extend_from_slice(b"\nCELLS 1 4\n");
        for x in [3i32, 0, 1, 2] {
            b.extend_from_slice(&x.to_be_bytes());
        }
        b.extend_from_slice(b"\nCELL_TYPES 1\n");
        b.extend_from_slice(&5i32.to_be_bytes());
        b.extend_from_slice(b"\n");
        let d = parse_vtk(&b).unwrap();
        assert_eq!(d.points[1], [1.0, 0.0, 0.0]);
        assert_eq!(d.cells, vec![(cell::TRIANGLE, vec![0, 1, 2])]);
    }

    #[test]
    fn format_5_offsets_and_connectivity_are_read() {
        let text = "# vtk DataFile Version 5.1\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 2 3\nOFFSETS vtktypeint64\n0 3\nCONNECTIVITY vtktypeint64\n0 1 2\n";
        let d = parse_vtk(text.as_bytes()).unwrap();
        assert_eq!(d.cells, vec![(cell::POLYGON, vec![0, 1, 2])]);
    }

    #[test]
    fn bad_files_are_errors_not_panics() {
        for text in [
            "not vtk",
            "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 1000000000000 float\n0 0 0\n",
            "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n0 0 0 1 0 0\nLINES 1 3\n2 0 7\n",
            "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 5 double\n\x00\x01",
            "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 1 float\nnan 0 0\n",
            "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\n",
        ] {
            assert!(parse_vtk(text.as_bytes()).is_err(), "{text}");
        }
    }
}
