//! A small software renderer: orthographic camera fitted to the bounding box,
//! z-buffer, flat two-sided shading, one-pixel triangle edges when the
//! triangles are large enough to see them, colour by element quality (κ,
//! red = bad, the worst 1 % ringed) or by entity. `principal_views` looks along the shape's principal axes, so
//! each view shows a different side of it, framed to fill the picture.

use super::canvas::{lerp, quality_colour, Canvas, Rgb, BLACK, WHITE};
use super::raster;
use crate::mesh::quality::kappa;
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dot, sub};

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Camera {
    /// Looking from `eye` (a direction from the object), `up` up the screen.
    Along {
        eye: Point,
        up: Point,
        name: &'static str,
    },
    Iso,
    Front,
    Back,
    Left,
    Right,
    Top,
    Bottom,
}

impl Camera {
    pub fn from_name(s: &str) -> Option<Camera> {
        Some(match s {
            "iso" => Camera::Iso,
            "front" => Camera::Front,
            "back" => Camera::Back,
            "left" => Camera::Left,
            "right" => Camera::Right,
            "top" => Camera::Top,
            "bottom" => Camera::Bottom,
            _ => return None,
        })
    }
    /// Direction from the object towards the eye, and the screen's up direction.
    fn frame(self) -> (Point, Point) {
        match self {
            Camera::Along { eye, up, .. } => (eye, up),
            Camera::Iso => ([1.0, -1.2, 0.9], [0.0, 0.0, 1.0]),
            Camera::Front => ([0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
            Camera::Back => ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
            Camera::Left => ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            Camera::Right => ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            Camera::Top => ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
            Camera::Bottom => ([0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Camera::Along { name, .. } => name,
            Camera::Iso => "ISO",
            Camera::Front => "FRONT",
            Camera::Back => "BACK",
            Camera::Left => "LEFT",
            Camera::Right => "RIGHT",
            Camera::Top => "TOP",
            Camera::Bottom => "BOTTOM",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colouring {
    /// κ of each triangle: red (0) → yellow → green (1).
    Quality,
    /// One colour per elementary entity (charts of `harmesh atlas` are entities).
    Entity,
}

/// Four views from the principal axes of the points (largest extent first):
/// across the two largest extents (the broadest side), then along the
/// middle one, along the largest one, and from between all three.
pub fn principal_views(points: &[Point]) -> Vec<Camera> {
    let Some(b) = crate::mesh::obb::obb(points) else {
        return vec![Camera::Iso];
    };
    let [a1, a2, a3] = b.axes;
    let iso = [0, 1, 2].map(|k| a1[k] + 0.8 * a2[k] + 0.6 * a3[k]);
    vec![
        Camera::Along {
            eye: a3,
            up: a2,
            name: "BROADEST SIDE",
        },
        Camera::Along {
            eye: a2,
            up: a3,
            name: "EDGE ON",
        },
        Camera::Along {
            eye: a1,
            up: a3,
            name: "END ON",
        },
        Camera::Along {
            eye: iso,
            up: a3,
            name: "OBLIQUE",
        },
    ]
}

/// The worst `percent` % of `values` (at least one), as marks, and the
/// largest value marked.
pub fn worst_percent(values: &[f64], percent: usize) -> (Vec<bool>, f64) {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let n = (values.len() * percent)
        .div_ceil(100)
        .clamp(1, values.len().max(1));
    let mut marks = vec![false; values.len()];
    for &i in order.iter().take(n) {
        marks[i] = true;
    }
    let below = order.get(n.saturating_sub(1)).map_or(0.0, |&i| values[i]);
    (marks, below)
}

/// The colour of the rings around the worst triangles.
pub const MARK: Rgb = [200, 30, 200];

fn unit(a: Point) -> Point {
    let l = dot(a, a).sqrt();
    a.map(|x| x / l)
}

/// Base colour of every triangle.
pub fn triangle_colours(
    nodes: &[Point],
    tris: &[[u32; 3]],
    entity: &[i32],
    how: Colouring,
) -> Vec<Rgb> {
    match how {
        Colouring::Quality => tris
            .iter()
            .map(|t| {
                quality_colour(kappa(
                    nodes[t[0] as usize],
                    nodes[t[1] as usize],
                    nodes[t[2] as usize],
                ))
            })
            .collect(),
        Colouring::Entity => {
            let mut ids: Vec<i32> = entity.to_vec();
            ids.sort_unstable();
            ids.dedup();
            entity
                .iter()
                .map(|e| super::canvas::palette(ids.binary_search(e).unwrap_or(0)))
                .collect()
        }
    }
}

/// Render the triangles into the rectangle (x0, y0, w, h) of `canvas`.
pub fn draw(
    canvas: &mut Canvas,
    rect: (usize, usize, usize, usize),
    nodes: &[Point],
    tris: &[[u32; 3]],
    colours: &[Rgb],
    marks: &[bool],
    camera: Camera,
) {
    let (x0, y0, w, h) = rect;
    let (eye, up) = camera.frame();
    let back = unit(eye); // towards the viewer
    let right = unit(cross(up, back));
    let up = cross(back, right);
    let project = |p: Point| (dot(p, right), dot(p, up), dot(p, back));
    let used: Vec<usize> = {
        let mut u: Vec<usize> = tris.iter().flatten().map(|&i| i as usize).collect();
        u.sort_unstable();
        u.dedup();
        u
    };
    if used.is_empty() {
        return;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for &i in &used {
        let (u, v, _) = project(nodes[i]);
        lo = [lo[0].min(u), lo[1].min(v)];
        hi = [hi[0].max(u), hi[1].max(v)];
    }
    let margin = 0.06;
    let scale = ((w as f64 * (1.0 - 2.0 * margin)) / (hi[0] - lo[0]).max(1e-300))
        .min((h as f64 * (1.0 - 2.0 * margin)) / (hi[1] - lo[1]).max(1e-300));
    let cx = (lo[0] + hi[0]) / 2.0;
    let cy = (lo[1] + hi[1]) / 2.0;
    let screen = |p: Point| {
        let (u, v, d) = project(p);
        (
            x0 as f64 + w as f64 / 2.0 + (u - cx) * scale,
            y0 as f64 + h as f64 / 2.0 - (v - cy) * scale,
            d,
        )
    };
    // edges on every triangle or on none, so that a view does not speckle
    let show_edges = crate::mesh::stats::median_edge(nodes, tris) * scale > 7.0;
    let light = unit([
        back[0] + 0.3 * right[0] + 0.4 * up[0],
        back[1] + 0.3 * right[1] + 0.4 * up[1],
        back[2] + 0.3 * right[2] + 0.4 * up[2],
    ]);
    let mut depth = vec![f64::NEG_INFINITY; w * h];
    for (t, colour) in tris.iter().zip(colours) {
        let p = t.map(|i| nodes[i as usize]);
        let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
        let nl = dot(n, n).sqrt();
        if nl == 0.0 {
            continue;
        }
        let shade = 0.35 + 0.65 * (dot(n, light) / nl).abs();
        let base = colour.map(|c| (c as f64 * shade).round().min(255.0) as u8);
        let s = p.map(screen);
        let s2 = s.map(|q| (q.0, q.1));
        let area = raster::signed_area(s2);
        if area.abs() < 1e-12 {
            continue;
        }
        let clip = (
            x0 as i64,
            y0 as i64,
            (x0 + w) as i64 - 1,
            (y0 + h) as i64 - 1,
        );
        raster::rasterise(
            s2,
            area,
            raster::edge_lengths(s2),
            clip,
            |px, py, l, dist| {
                let d = l[0] * s[0].2 + l[1] * s[1].2 + l[2] * s[2].2;
                let k = (py as usize - y0) * w + (px as usize - x0);
                if d <= depth[k] {
                    return;
                }
                depth[k] = d;
                // half a pixel on each side of a shared edge: a one-pixel line
                let c = if show_edges && dist <= 0.5 {
                    lerp(base, BLACK, 0.55)
                } else {
                    base
                };
                canvas.set(px, py, c);
            },
        );
    }
    // a ring around each marked triangle whose centre is in sight
    for (t, _) in tris.iter().zip(marks).filter(|(_, m)| **m) {
        let s = t.map(|i| screen(nodes[i as usize]));
        let (cx, cy, d) = (
            (s[0].0 + s[1].0 + s[2].0) / 3.0,
            (s[0].1 + s[1].1 + s[2].1) / 3.0,
            (s[0].2 + s[1].2 + s[2].2) / 3.0,
        );
        let (px, py) = (cx.floor() as i64, cy.floor() as i64);
        if px < x0 as i64 || py < y0 as i64 || px >= (x0 + w) as i64 || py >= (y0 + h) as i64 {
            continue;
        }
        let k = (py as usize - y0) * w + (px as usize - x0);
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        if depth[k] > d + 1e-3 * span {
            continue;
        }
        for a in 0..48 {
            let phi = a as f64 / 48.0 * std::f64::consts::TAU;
            for r in [6.0, 7.0] {
                let (x, y) = (cx + r * phi.cos(), cy + r * phi.sin());
                if x >= x0 as f64 && y >= y0 as f64 && x < (x0 + w) as f64 && y < (y0 + h) as f64 {
                    canvas.set(x as i64, y as i64, MARK);
                }
            }
        }
    }
}

/// A picture with a title, one or four views, and a κ colour bar when colouring by quality.
pub fn picture(
    title: &str,
    nodes: &[Point],
    tris: &[[u32; 3]],
    entity: &[i32],
    how: Colouring,
    cameras: &[Camera],
    size: (usize, usize),
) -> Canvas {
    let (colours, marks, scale) = match how {
        Colouring::Quality => {
            let k = crate::mesh::quality::triangle_kappas(nodes, tris);
            let (marks, below) = worst_percent(&k, 1);
            let note = format!("RINGS: THE WORST 1% (KAPPA <= {below:.3})");
            let colours = k.iter().map(|&q| quality_colour(q)).collect();
            (colours, marks, Some(("TRIANGLE KAPPA", note)))
        }
        Colouring::Entity => (
            triangle_colours(nodes, tris, entity, how),
            vec![false; tris.len()],
            None,
        ),
    };
    let scale = scale.as_ref().map(|(l, n)| (*l, n.as_str()));
    picture_of(title, nodes, tris, &colours, &marks, scale, cameras, size)
}

/// A picture of triangles in the colours given, the marked ones ringed;
/// with `scale` = (label, note), a 0-to-1 quality colour bar under it.
#[allow(clippy::too_many_arguments)]
pub fn picture_of(
    title: &str,
    nodes: &[Point],
    tris: &[[u32; 3]],
    colours: &[Rgb],
    marks: &[bool],
    scale: Option<(&str, &str)>,
    cameras: &[Camera],
    size: (usize, usize),
) -> Canvas {
    let (w, h) = size;
    let mut c = Canvas::new(w, h, WHITE);
    let header = 40;
    let footer = if scale.is_some() { 70 } else { 10 };
    let (cols, rows) = if cameras.len() > 1 {
        (2, cameras.len().div_ceil(2))
    } else {
        (1, 1)
    };
    let (cw, ch) = (w / cols, (h - header - footer) / rows);
    for (i, cam) in cameras.iter().enumerate() {
        let (cx, cy) = ((i % cols) * cw, header + (i / cols) * ch);
        draw(&mut c, (cx, cy, cw, ch), nodes, tris, colours, marks, *cam);
        if cameras.len() > 1 {
            c.text(cx as i64 + 8, cy as i64 + 4, cam.name(), 2, [90, 90, 90]);
        }
    }
    c.text(12, 12, title, 2, BLACK);
    if let Some((label, note)) = scale {
        // colour bar from 0 to 1, ticks every 0.1, the 0.7 target marked
        let (bx, by, bw) = (w as i64 / 2 - 200, h as i64 - 62, 400);
        for i in 0..bw {
            let col = quality_colour(i as f64 / (bw - 1) as f64);
            c.line(bx + i, by, bx + i, by + 14, col);
        }
        for t in 0..=10 {
            let x = bx + (bw - 1) * t / 10;
            c.line(x, by + 14, x, by + 18, BLACK);
            if t % 2 == 0 {
                let label = format!("{:.1}", t as f64 / 10.0);
                c.text(
                    x - Canvas::text_width(&label, 2) / 2,
                    by + 20,
                    &label,
                    2,
                    BLACK,
                );
            }
        }
        let target = bx + (bw - 1) * 7 / 10;
        c.line(target, by - 4, target, by + 14, BLACK);
        c.text(
            bx - 12 - Canvas::text_width(label, 2),
            by + 1,
            label,
            2,
            BLACK,
        );
        c.text(
            w as i64 / 2 - Canvas::text_width(note, 2) / 2,
            by + 38,
            note,
            2,
            MARK,
        );
    }
    c
}

/// A camera looking along `normal` at the plane across it.
pub fn facing(normal: Point) -> Camera {
    let n = unit(normal);
    // up: the world axis least along the normal, made square to it
    let axis = (0..3)
        .min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
        .unwrap_or(2);
    let mut up = [0.0; 3];
    up[axis] = 1.0;
    let along = dot(up, n);
    let up = unit([0, 1, 2].map(|k| up[k] - along * n[k]));
    Camera::Along {
        eye: n,
        up,
        name: "CUT",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn a_sphere_covers_the_middle_and_not_the_corners() {
        let s = shapes::icosphere(1.0, 2);
        let ent = vec![1; s.triangles.len()];
        let c = picture(
            "T",
            &s.nodes,
            &s.triangles,
            &ent,
            Colouring::Entity,
            &[Camera::Front],
            (200, 200),
        );
        let mid = c.get(100, 110);
        assert_ne!(mid, WHITE);
        assert_eq!(c.get(2, 198), WHITE);
        assert_eq!(c.get(198, 60), WHITE);
    }

    #[test]
    fn the_worst_percent_is_ringed_and_the_views_are_the_principal_axes() {
        // a flat box 4 x 2 x 1: the broadest side looks along z
        let mut s = shapes::icosphere(1.0, 3);
        s.nodes
            .iter_mut()
            .for_each(|p| *p = [4.0 * p[0], 2.0 * p[1], p[2]]);
        let views = principal_views(&s.nodes);
        let Camera::Along { eye, .. } = views[0] else {
            panic!("principal views")
        };
        assert!(eye[2].abs() > 0.99, "{eye:?}");
        let Camera::Along { eye, .. } = views[2] else {
            panic!("principal views")
        };
        assert!(eye[0].abs() > 0.99, "{eye:?}");
        // one sliver among good triangles: it alone is marked, and ringed
        let nodes = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 0.866, 0.0],
            [2.0, 0.0, 0.0],
            [1.5, 0.02, 0.0],
        ];
        let tris = [[0, 1, 2], [1, 3, 4]];
        let (marks, below) =
            worst_percent(&crate::mesh::quality::triangle_kappas(&nodes, &tris), 1);
        assert_eq!(marks, vec![false, true]);
        assert!(below < 0.1);
        let c = picture(
            "T",
            &nodes,
            &tris,
            &[1, 1],
            Colouring::Quality,
            &[Camera::Top],
            (400, 400),
        );
        let rings = (0..400)
            .flat_map(|y| (0..400).map(move |x| (x, y)))
            .filter(|&(x, y)| c.get(x, y) == MARK && y < 300)
            .count();
        assert!(rings > 20, "{rings} ring pixels");
    }

    /// A flat n × n grid of unit squares, each cut into two triangles.
    fn grid(n: u32) -> (Vec<Point>, Vec<[u32; 3]>) {
        let nodes = (0..=n)
            .flat_map(|j| (0..=n).map(move |i| [i as f64, j as f64, 0.0]))
            .collect();
        let v = |i: u32, j: u32| j * (n + 1) + i;
        let tris = (0..n)
            .flat_map(|j| {
                (0..n).flat_map(move |i| {
                    [
                        [v(i, j), v(i + 1, j), v(i + 1, j + 1)],
                        [v(i, j), v(i + 1, j + 1), v(i, j + 1)],
                    ]
                })
            })
            .collect();
        (nodes, tris)
    }

    #[test]
    fn edges_are_one_pixel_lines_on_large_triangles_and_absent_on_small_ones() {
        let dark = |n: u32| {
            let (nodes, tris) = grid(n);
            let colours = vec![WHITE; tris.len()];
            let mut c = Canvas::new(400, 400, BLACK);
            draw(
                &mut c,
                (0, 0, 400, 400),
                &nodes,
                &tris,
                &colours,
                &vec![false; tris.len()],
                Camera::Top,
            );
            // the shaded white most pixels have; edges darken it
            let mut counts = std::collections::HashMap::new();
            for p in &c.pixels {
                *counts.entry(*p).or_insert(0) += 1;
            }
            let lit = counts
                .into_iter()
                .filter(|(p, _)| *p != BLACK)
                .max_by_key(|(_, k)| *k)
                .unwrap()
                .0;
            (0..400)
                .flat_map(|y| (0..400).map(move |x| (x, y)))
                .filter(|&(x, y)| {
                    let p = c.get(x, y);
                    p != BLACK && (p[0] as i32) + 40 < lit[0] as i32
                })
                .count()
        };
        // 4 × 4 squares of 94 px: 5 + 5 grid lines and 16 diagonals, each a
        // line one or two pixels wide (376 px long), not a band
        let coarse = dark(4);
        assert!(
            (10 * 376..20 * 376).contains(&coarse),
            "{coarse} edge pixels"
        );
        // 100 × 100 squares of under 4 px: no lines at all rather than a smudge
        assert_eq!(dark(100), 0);
    }

    #[test]
    fn slivers_are_red_in_quality_colouring() {
        let nodes = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.01, 0.0]];
        let col = triangle_colours(&nodes, &[[0, 1, 2]], &[1], Colouring::Quality);
        assert!(col[0][0] > 200 && col[0][1] < 60, "{:?}", col[0]);
    }
}
