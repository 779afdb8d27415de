//! STL input (our own reader) and output.
//!
//! Why not `stl_io` for reading: it misreads binary files whose 80-byte header
//! starts with `solid`, which real segmentation tools write. Here a file is
//! binary exactly when its size is `84 + 50·n` for the count `n` in its header,
//! and ASCII otherwise if it starts with `solid`; everything else is an error
//! that says what is wrong and where.

use std::path::Path;

use crate::diag::{Error, Result};
use crate::mesh::vec3::Point;

/// One `solid` of an STL file: a triangle soup.
#[derive(Debug, Clone, Default)]
pub struct StlSolid {
    /// The solid's name (ASCII), or empty.
    pub name: String,
    /// The triangles' corners, as the file gives them.
    pub triangles: Vec<[Point; 3]>,
}

/// The two encodings of STL.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StlFormat {
    /// 80-byte header, a count, 50 bytes per triangle.
    Binary,
    /// `solid ... facet normal ... endsolid` text.
    Ascii,
}

/// Read an STL file: one solid for binary files, one per `solid ... endsolid` for ASCII.
pub fn read_stl(path: &Path) -> Result<(Vec<StlSolid>, StlFormat)> {
    let data = std::fs::read(path).map_err(|e| {
        Error::input(path, None, format!("cannot read the file: {e}"))
            .with_hint("check the path; Merge paths are relative to the script")
    })?;
    parse_stl(&data).map_err(|(loc, msg)| Error::input(path, loc, msg))
}

type ParseErr = (Option<String>, String);

/// Parse STL bytes (binary or ASCII).
pub fn parse_stl(data: &[u8]) -> std::result::Result<(Vec<StlSolid>, StlFormat), ParseErr> {
    if data.is_empty() {
        return Err((
            None,
            "empty file: an STL file needs at least one triangle".into(),
        ));
    }
    if data.len() >= 84 {
        let n = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as u64;
        if 84 + 50 * n == data.len() as u64 {
            return parse_binary(data, n as usize).map(|s| (vec![s], StlFormat::Binary));
        }
    }
    if looks_ascii(data) {
        return parse_ascii(data).map(|s| (s, StlFormat::Ascii));
    }
    if data.len() < 84 {
        return Err((
            None,
            format!(
                "not an STL file: {} bytes, too short for a binary STL (80-byte header + 4-byte count) and not ASCII (no leading 'solid')",
                data.len()
            ),
        ));
    }
    let n = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as u64;
    Err((
        Some("byte 80".into()),
        format!(
            "binary STL header says {n} triangles, which needs {} bytes, but the file has {} bytes: it is truncated or not an STL file",
            84 + 50 * n,
            data.len()
        ),
    ))
}

/// ASCII when it starts with `solid` (any case) and its first kilobyte has no NUL byte.
fn looks_ascii(data: &[u8]) -> bool {
    let start = data
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(data.len());
    let head = &data[start..];
    head.len() >= 5
        && head[..5].eq_ignore_ascii_case(b"solid")
        && !data[..data.len().min(1024)].contains(&0)
}

fn parse_binary(data: &[u8], n: usize) -> std::result::Result<StlSolid, ParseErr> {
    let header = String::from_utf8_lossy(&data[..80]);
    let name = header
        .trim_end_matches(['\0', ' '])
        .strip_prefix("solid")
        .map(|s| s.trim().to_string())
        .unwrap_or_default();
    let mut triangles = Vec::with_capacity(n);
    for i in 0..n {
        let rec = &data[84 + 50 * i..84 + 50 * (i + 1)];
        let mut tri = [[0.0f64; 3]; 3];
        for (v, corner) in tri.iter_mut().enumerate() {
            for (c, coord) in corner.iter_mut().enumerate() {
                let o = 12 + 12 * v + 4 * c;
                let x = f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]);
                if !x.is_finite() {
                    return Err((
                        Some(format!("byte {}", 84 + 50 * i + o)),
                        format!(
                            "triangle {} vertex {} has a non-finite coordinate ({x})",
                            i + 1,
                            v + 1
                        ),
                    ));
                }
                *coord = x as f64;
            }
        }
        triangles.push(tri);
    }
    Ok(StlSolid { name, triangles })
}

fn parse_ascii(data: &[u8]) -> std::result::Result<Vec<StlSolid>, ParseErr> {
    let text = String::from_utf8_lossy(data);
    let mut tokens = Tokens::new(&text);
    let mut solids = Vec::new();
    while let Some((tok, line)) = tokens.next() {
        if !tok.eq_ignore_ascii_case("solid") {
            if !solids.is_empty() {
                // Gmsh ignores what follows the last solid; so do we, but say so.
                crate::log::warn(&format!(
                    "STL: ignoring text after the last 'endsolid' (line {line}: '{tok} ...')"
                ));
                break;
            }
            return Err(at(line, format!("expected 'solid', found '{tok}'")));
        }
        let name = tokens.rest_of_line().trim().to_string();
        let mut solid = StlSolid {
            name,
            triangles: Vec::new(),
        };
        loop {
            let (tok, line) = tokens.next().ok_or_else(|| {
                at(
                    tokens.line,
                    "unexpected end of file: expected 'facet' or 'endsolid'".into(),
                )
            })?;
            if tok.eq_ignore_ascii_case("endsolid") {
                tokens.rest_of_line();
                // Some writers put a stray `endsolid` inside a solid; like Gmsh,
                // facets that follow it without a new `solid` stay in this solid.
                let mut ahead = tokens;
                match ahead.next() {
                    Some((t, _)) if t.eq_ignore_ascii_case("facet") => continue,
                    _ => break,
                }
            }
            if !tok.eq_ignore_ascii_case("facet") {
                return Err(at(
                    line,
                    format!("expected 'facet' or 'endsolid', found '{tok}'"),
                ));
            }
            tokens.expect("normal")?;
            for _ in 0..3 {
                tokens.number()?; // the normal is recomputed, never trusted
            }
            tokens.expect("outer")?;
            tokens.expect("loop")?;
            let mut tri = [[0.0; 3]; 3];
            for corner in tri.iter_mut() {
                tokens.expect("vertex")?;
                for c in corner.iter_mut() {
                    let (x, line) = tokens.number()?;
                    if !x.is_finite() {
                        return Err(at(line, format!("non-finite vertex coordinate ({x})")));
                    }
                    *c = x;
                }
            }
            tokens.expect("endloop")?;
            tokens.expect("endfacet")?;
            solid.triangles.push(tri);
        }
        solids.push(solid);
    }
    if solids.is_empty() {
        return Err((None, "no 'solid' in the file".into()));
    }
    Ok(solids)
}

fn at(line: usize, msg: String) -> ParseErr {
    (Some(format!("line {line}")), msg)
}

/// Whitespace-separated tokens with line numbers.
#[derive(Clone, Copy)]
struct Tokens<'a> {
    rest: &'a str,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str) -> Self {
        Tokens {
            rest: text,
            line: 1,
        }
    }

    fn next(&mut self) -> Option<(&'a str, usize)> {
        let start = self.rest.find(|c: char| !c.is_whitespace())?;
        self.line += self.rest[..start].matches('\n').count();
        self.rest = &self.rest[start..];
        let end = self
            .rest
            .find(char::is_whitespace)
            .unwrap_or(self.rest.len());
        let tok = &self.rest[..end];
        self.rest = &self.rest[end..];
        Some((tok, self.line))
    }

    fn rest_of_line(&mut self) -> &'a str {
        let end = self.rest.find('\n').unwrap_or(self.rest.len());
        let s = &self.rest[..end];
        self.rest = &self.rest[end..];
        s
    }

    fn expect(&mut self, kw: &str) -> std::result::Result<(), ParseErr> {
        match self.next() {
            Some((t, _)) if t.eq_ignore_ascii_case(kw) => Ok(()),
            Some((t, line)) => Err(at(line, format!("expected '{kw}', found '{t}'"))),
            None => Err(at(
                self.line,
                format!("unexpected end of file: expected '{kw}'"),
            )),
        }
    }

    fn number(&mut self) -> std::result::Result<(f64, usize), ParseErr> {
        match self.next() {
            Some((t, line)) => t
                .parse::<f64>()
                .map(|x| (x, line))
                .map_err(|_| at(line, format!("expected a number, found '{t}'"))),
            None => Err(at(
                self.line,
                "unexpected end of file: expected a number".into(),
            )),
        }
    }
}

/// A shape as binary STL bytes.
pub fn to_bytes(s: &crate::mesh::shapes::Shape) -> Vec<u8> {
    let mut out = Vec::new();
    write_binary_stl(&mut out, &s.nodes, s.triangles.iter().copied()).expect("writing to memory");
    out
}

/// Write triangles as a binary STL (normals computed from the vertices).
pub fn write_binary_stl<W: std::io::Write + ?Sized>(
    w: &mut W,
    nodes: &[Point],
    triangles: impl ExactSizeIterator<Item = [u32; 3]>,
) -> std::io::Result<()> {
    let mut header = [0u8; 80];
    let h = b"binary STL written by harmesh";
    header[..h.len()].copy_from_slice(h);
    w.write_all(&header)?;
    w.write_all(&(triangles.len() as u32).to_le_bytes())?;
    for t in triangles {
        let [a, b, c] = t.map(|i| nodes[i as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let mut n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len > 0.0 {
            n = n.map(|x| x / len);
        }
        for x in n.iter().chain(a.iter()).chain(b.iter()).chain(c.iter()) {
            w.write_all(&(*x as f32).to_le_bytes())?;
        }
        w.write_all(&[0, 0])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary(n_header: u32, tris: &[[[f32; 3]; 3]], header_text: &[u8]) -> Vec<u8> {
        let mut d = vec![0u8; 80];
        d[..header_text.len()].copy_from_slice(header_text);
        d.extend_from_slice(&n_header.to_le_bytes());
        for t in tris {
            d.extend_from_slice(&[0u8; 12]);
            for v in t {
                for x in v {
                    d.extend_from_slice(&x.to_le_bytes());
                }
            }
            d.extend_from_slice(&[0, 0]);
        }
        d
    }

    const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

    #[test]
    fn binary_with_solid_header_is_read_as_binary() {
        let d = binary(2, &[TRI, TRI], b"solid 11 written by a segmentation tool");
        let (s, f) = parse_stl(&d).unwrap();
        assert_eq!(f, StlFormat::Binary);
        assert_eq!(s[0].triangles.len(), 2);
        assert_eq!(s[0].triangles[1][1], [1.0, 0.0, 0.0]);
    }

    #[test]
    fn truncated_binary_names_the_counts() {
        let mut d = binary(3, &[TRI, TRI, TRI], b"x");
        d.truncate(d.len() - 7);
        let (loc, msg) = parse_stl(&d).unwrap_err();
        assert_eq!(loc.as_deref(), Some("byte 80"));
        assert!(msg.contains("says 3 triangles"), "{msg}");
    }

    #[test]
    fn huge_count_in_small_file_is_an_error_not_an_allocation() {
        let mut d = binary(1, &[TRI], b"x");
        d[80..84].copy_from_slice(&40_000_000u32.to_le_bytes());
        assert!(parse_stl(&d).unwrap_err().1.contains("40000000"));
    }

    #[test]
    fn nan_coordinate_is_located() {
        let mut t = TRI;
        t[2][1] = f32::NAN;
        let d = binary(1, &[t], b"x");
        let (loc, msg) = parse_stl(&d).unwrap_err();
        assert_eq!(loc.as_deref(), Some(&*format!("byte {}", 84 + 12 + 24 + 4)));
        assert!(msg.contains("triangle 1 vertex 3"), "{msg}");
    }

    #[test]
    fn ascii_multi_solid_crlf_tabs_and_case() {
        let text = "solid a\r\n facet normal 0 0 1\r\n\touter loop\r\n vertex 0 0 0\r\n vertex 1 0 0\r\n vertex 0 1 0\r\n endloop\r\n endfacet\r\nendsolid a\r\n\
                    SOLID b\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 0 0 1.0E+00\nVERTEX 1 0 1\nVERTEX 0 1 1\nENDLOOP\nENDFACET\nENDSOLID\n";
        let (s, f) = parse_stl(text.as_bytes()).unwrap();
        assert_eq!(f, StlFormat::Ascii);
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].name, "a");
        assert_eq!(s[1].triangles[0][0], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn stray_endsolid_inside_a_solid_keeps_the_solid() {
        let f = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
        let text = format!("solid\n{f}endsolid\n{f}{f}endsolid\nsolid b\n{f}endsolid b\n");
        let (s, _) = parse_stl(text.as_bytes()).unwrap();
        assert_eq!(
            s.iter().map(|x| x.triangles.len()).collect::<Vec<_>>(),
            vec![3, 1]
        );
    }

    #[test]
    fn ascii_missing_endloop_names_the_line() {
        let text = "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendfacet\nendsolid\n";
        let (loc, msg) = parse_stl(text.as_bytes()).unwrap_err();
        assert_eq!(loc.as_deref(), Some("line 7"));
        assert!(msg.contains("expected 'endloop'"), "{msg}");
    }

    #[test]
    fn empty_and_garbage() {
        assert!(parse_stl(b"").unwrap_err().1.contains("empty"));
        assert!(parse_stl(b"hello").unwrap_err().1.contains("not an STL"));
    }

    #[test]
    fn binary_round_trip() {
        let nodes = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let mut buf = Vec::new();
        write_binary_stl(&mut buf, &nodes, vec![[0u32, 1, 2]].into_iter()).unwrap();
        let (s, f) = parse_stl(&buf).unwrap();
        assert_eq!(f, StlFormat::Binary);
        assert_eq!(s[0].triangles[0][2], [0.0, 1.0, 0.0]);
    }
}
