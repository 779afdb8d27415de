//! A small software renderer: orthographic camera fitted to the bounding box,
//! z-buffer, flat two-sided shading, triangle edges where they are large enough
//! to see, colour by element quality (κ, red = bad) or by entity.

use super::canvas::{lerp, quality_colour, Canvas, Rgb, BLACK, WHITE};
use crate::mesh::quality::kappa;
use crate::mesh::vec3::{cross, dot, sub};
use crate::model::Point;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Camera {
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
        let area = (s[1].0 - s[0].0) * (s[2].1 - s[0].1) - (s[2].0 - s[0].0) * (s[1].1 - s[0].1);
        if area.abs() < 1e-12 {
            continue;
        }
        let edge_len =
            |a: usize, b: usize| ((s[a].0 - s[b].0).powi(2) + (s[a].1 - s[b].1).powi(2)).sqrt();
        let lens = [edge_len(1, 2), edge_len(2, 0), edge_len(0, 1)];
        let show_edges = lens.iter().sum::<f64>() / 3.0 > 5.0;
        let bx0 = s
            .iter()
            .map(|q| q.0)
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(x0 as f64) as usize;
        let bx1 = s
            .iter()
            .map(|q| q.0)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min((x0 + w - 1) as f64) as usize;
        let by0 = s
            .iter()
            .map(|q| q.1)
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(y0 as f64) as usize;
        let by1 = s
            .iter()
            .map(|q| q.1)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min((y0 + h - 1) as f64) as usize;
        if bx0 > bx1 || by0 > by1 {
            continue;
        }
        for py in by0..=by1 {
            for px in bx0..=bx1 {
                let (fx, fy) = (px as f64 + 0.5, py as f64 + 0.5);
                let l0 = ((s[1].0 - fx) * (s[2].1 - fy) - (s[2].0 - fx) * (s[1].1 - fy)) / area;
                let l1 = ((s[2].0 - fx) * (s[0].1 - fy) - (s[0].0 - fx) * (s[2].1 - fy)) / area;
                let l2 = 1.0 - l0 - l1;
                if l0 < 0.0 || l1 < 0.0 || l2 < 0.0 {
                    continue;
                }
                let d = l0 * s[0].2 + l1 * s[1].2 + l2 * s[2].2;
                let k = (py - y0) * w + (px - x0);
                if d <= depth[k] {
                    continue;
                }
                depth[k] = d;
                // distance in pixels to the nearest edge: λ_i · 2A / |edge_i|
                let dist = [l0, l1, l2]
                    .iter()
                    .zip(&lens)
                    .map(|(l, len)| l * area.abs() / len.max(1e-12))
                    .fold(f64::INFINITY, f64::min);
                let c = if show_edges && dist < 0.7 {
                    lerp(base, BLACK, 0.55)
                } else {
                    base
                };
                canvas.set(px as i64, py as i64, c);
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
    let (w, h) = size;
    let mut c = Canvas::new(w, h, WHITE);
    let colours = triangle_colours(nodes, tris, entity, how);
    let header = 40;
    let footer = if how == Colouring::Quality { 50 } else { 10 };
    let (cols, rows) = if cameras.len() > 1 {
        (2, cameras.len().div_ceil(2))
    } else {
        (1, 1)
    };
    let (cw, ch) = (w / cols, (h - header - footer) / rows);
    for (i, cam) in cameras.iter().enumerate() {
        let (cx, cy) = ((i % cols) * cw, header + (i / cols) * ch);
        draw(&mut c, (cx, cy, cw, ch), nodes, tris, &colours, *cam);
        if cameras.len() > 1 {
            c.text(cx as i64 + 8, cy as i64 + 4, cam.name(), 2, [90, 90, 90]);
        }
    }
    c.text(12, 12, title, 2, BLACK);
    if how == Colouring::Quality {
        // colour bar from 0 to 1
        let (bx, by, bw) = (w as i64 / 2 - 200, h as i64 - 40, 400);
        for i in 0..bw {
            let col = quality_colour(i as f64 / (bw - 1) as f64);
            c.line(bx + i, by, bx + i, by + 14, col);
        }
        c.text(bx - 40, by + 1, "0.0", 2, BLACK);
        c.text(bx + bw + 8, by + 1, "1.0", 2, BLACK);
        c.text(bx + bw / 2 - 90, by + 18, "TRIANGLE KAPPA", 2, BLACK);
    }
    c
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
    fn slivers_are_red_in_quality_colouring() {
        let nodes = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.01, 0.0]];
        let col = triangle_colours(&nodes, &[[0, 1, 2]], &[1], Colouring::Quality);
        assert!(col[0][0] > 200 && col[0][1] < 60, "{:?}", col[0]);
    }
}
