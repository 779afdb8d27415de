//! The picture of `harmesh atlas --png`: the charts on the shape in 3-D
//! (left) and each chart's map onto the unit disk (right), in the same
//! colours, so a person can see where the surface was cut and how each
//! piece lies in its disk. Triangles whose image is turned over (negative
//! area in the disk) are drawn red: the map is meant to be one-to-one.

use super::canvas::{lerp, palette, Canvas, Rgb, BLACK, GREY, WHITE};
use super::raster;
use super::view::{self, Colouring};
use crate::mesh::vec3::Point;

/// One chart's map: its tag (the entity of its triangles in the 3-D
/// picture), its triangles over its own vertices, and their disk positions.
pub struct DiskMap<'a> {
    pub tag: i32,
    pub tris: &'a [[u32; 3]],
    pub uv: &'a [[f64; 2]],
}

/// At most this many disks are drawn (the charts with most triangles).
pub const MAX_DISKS: usize = 48;

/// Red of turned-over triangles in a disk.
pub const FLIPPED: Rgb = [215, 25, 28];

/// The atlas picture: the principal views of `tris` coloured by `entity` on
/// the left, the disks on the right, `size` = (width, height) in pixels.
pub fn picture(
    title: &str,
    nodes: &[Point],
    tris: &[[u32; 3]],
    entity: &[i32],
    disks: &[DiskMap],
    size: (usize, usize),
) -> Canvas {
    let (w, h) = size;
    let header = 40;
    let left = w / 2;
    let shape = view::picture(
        "",
        nodes,
        tris,
        entity,
        Colouring::Entity,
        &view::principal_views(nodes),
        (left, h),
    );
    let mut c = Canvas::new(w, h, WHITE);
    for y in 0..h {
        for x in 0..left {
            c.set(x as i64, y as i64, shape.get(x, y));
        }
    }
    c.line(left as i64, header as i64, left as i64, h as i64 - 10, GREY);
    c.text(12, 12, title, 2, BLACK);

    // the same colour for a chart as in `view::triangle_colours`
    let mut ids: Vec<i32> = entity.to_vec();
    ids.sort_unstable();
    ids.dedup();
    let colour_of = |tag: i32| palette(ids.binary_search(&tag).unwrap_or(0));

    let mut order: Vec<usize> = (0..disks.len()).collect();
    order.sort_by_key(|&i| (std::cmp::Reverse(disks[i].tris.len()), disks[i].tag));
    let shown = &order[..order.len().min(MAX_DISKS)];
    let (rx, ry, rw, rh) = (left + 10, header, w - left - 20, h - header - 10);
    c.text(
        rx as i64,
        ry as i64 - 24,
        &if shown.len() < disks.len() {
            format!("DISK MAPS ({} LARGEST OF {})", shown.len(), disks.len())
        } else {
            "DISK MAPS".to_string()
        },
        2,
        [90, 90, 90],
    );
    if shown.is_empty() {
        return c;
    }
    let (cols, rows) = grid(shown.len(), rw as f64 / rh as f64);
    let cell = (rw / cols).min(rh / rows);
    for (k, &i) in shown.iter().enumerate() {
        let (cx, cy) = (rx + (k % cols) * cell, ry + (k / cols) * cell);
        draw_disk(&mut c, (cx, cy, cell), &disks[i], colour_of(disks[i].tag));
    }
    c
}

/// Columns and rows for `n` square cells in a rectangle of the given
/// width / height, as large as they can be.
fn grid(n: usize, aspect: f64) -> (usize, usize) {
    (1..=n)
        .map(|cols| (cols, n.div_ceil(cols)))
        .max_by(|a, b| {
            let size = |(c, r): (usize, usize)| (aspect / c as f64).min(1.0 / r as f64);
            size(*a).total_cmp(&size(*b))
        })
        .unwrap_or((1, 1))
}

/// One disk in the square cell (x0, y0, side): the unit circle, the chart's
/// triangles in its colour (edges where they are large enough to see,
/// turned-over ones red) and the chart's tag.
fn draw_disk(c: &mut Canvas, cell: (usize, usize, usize), d: &DiskMap, colour: Rgb) {
    let (x0, y0, side) = cell;
    let r = side as f64 * 0.44;
    let (ox, oy) = (
        x0 as f64 + side as f64 / 2.0,
        y0 as f64 + side as f64 / 2.0 + 4.0,
    );
    let screen = |p: [f64; 2]| (ox + p[0] * r, oy - p[1] * r);
    let edge = lerp(colour, BLACK, 0.5);
    for t in d.tris {
        let s = t.map(|i| screen(d.uv[i as usize]));
        // screen y points down: a counter-clockwise (u, v) triangle has negative area here
        let area = raster::signed_area(s);
        if area == 0.0 {
            continue;
        }
        let fill = if area > 0.0 { FLIPPED } else { colour };
        let lens = raster::edge_lengths(s);
        let show_edges = lens.iter().sum::<f64>() / 3.0 > 6.0;
        let clip = (
            x0 as i64,
            y0 as i64,
            (x0 + side) as i64 - 1,
            (y0 + side) as i64 - 1,
        );
        raster::rasterise(s, area, lens, clip, |px, py, _, dist| {
            let on_edge = show_edges && dist < 0.5;
            c.set(px, py, if on_edge { edge } else { fill });
        });
    }
    let steps = (8.0 * r).ceil() as usize;
    for a in 0..steps {
        let phi = a as f64 / steps as f64 * std::f64::consts::TAU;
        c.set(
            (ox + (r + 1.5) * phi.cos()) as i64,
            (oy + (r + 1.5) * phi.sin()) as i64,
            GREY,
        );
    }
    let scale = if side >= 160 { 2 } else { 1 };
    c.text(
        x0 as i64 + 4,
        y0 as i64 + 2,
        &format!("{} ({})", d.tag, d.tris.len()),
        scale,
        [90, 90, 90],
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    /// A disk of `n` rings of triangles, counter-clockwise in (u, v).
    fn fan(n: usize) -> (Vec<[u32; 3]>, Vec<[f64; 2]>) {
        let mut uv = vec![[0.0, 0.0]];
        let mut tris = Vec::new();
        for k in 0..n {
            let a = k as f64 / n as f64 * std::f64::consts::TAU;
            uv.push([a.cos(), a.sin()]);
            tris.push([0, 1 + k as u32, 1 + ((k + 1) % n) as u32]);
        }
        (tris, uv)
    }

    #[test]
    fn each_disk_is_filled_in_its_chart_colour_and_white_outside_the_circle() {
        let s = shapes::icosphere(1.0, 2);
        let half = s.triangles.len() / 2;
        let entity: Vec<i32> = (0..s.triangles.len())
            .map(|t| if t < half { 1 } else { 2 })
            .collect();
        let (ta, ua) = fan(12);
        let (tb, ub) = fan(24);
        let disks = [
            DiskMap {
                tag: 1,
                tris: &ta,
                uv: &ua,
            },
            DiskMap {
                tag: 2,
                tris: &tb,
                uv: &ub,
            },
        ];
        let (w, h) = (800, 400);
        let c = picture("T", &s.nodes, &s.triangles, &entity, &disks, (w, h));
        // two cells side by side on the right half; the larger chart first
        let cell = ((w - w / 2 - 20) / 2).min(h - 50);
        // a point at half the radius, 80 degrees below the u axis: inside
        // one fan triangle of either disk, away from its edges
        let r = cell as f64 * 0.44;
        let centre = |k: usize| {
            (
                w / 2 + 10 + k * cell + cell / 2 + (0.087 * r) as usize,
                40 + cell / 2 + 4 + (0.492 * r) as usize,
            )
        };
        let (x2, y2) = centre(0);
        let (x1, y1) = centre(1);
        assert_eq!(c.get(x2, y2), palette(1), "chart 2 in its colour");
        assert_eq!(c.get(x1, y1), palette(0), "chart 1 in its colour");
        // a cell corner is outside the unit circle
        assert_eq!(c.get(w / 2 + 10 + cell - 3, 40 + cell - 3), WHITE);
        // the 3-D half shows both colours (shaded)
        let left: Vec<Rgb> = (0..h)
            .flat_map(|y| (0..w / 2).map(move |x| (x, y)))
            .map(|(x, y)| c.get(x, y))
            .collect();
        assert!(left.iter().any(|p| p[2] > p[0] + 60), "blue chart 1 in 3-D");
        assert!(
            left.iter().any(|p| p[0] > p[2] + 60),
            "orange chart 2 in 3-D"
        );
    }

    #[test]
    fn a_turned_over_triangle_is_red_in_its_disk() {
        let s = shapes::icosphere(1.0, 1);
        let entity = vec![1; s.triangles.len()];
        let (mut tris, uv) = fan(3);
        tris[0].swap(1, 2);
        let disks = [DiskMap {
            tag: 1,
            tris: &tris,
            uv: &uv,
        }];
        let c = picture("T", &s.nodes, &s.triangles, &entity, &disks, (800, 400));
        let right_red = (40..400)
            .flat_map(|y| (400..800).map(move |x| (x, y)))
            .filter(|&(x, y)| c.get(x, y) == FLIPPED)
            .count();
        assert!(right_red > 500, "{right_red} red pixels");
    }

    #[test]
    fn the_grid_makes_square_cells_as_large_as_fit() {
        assert_eq!(grid(1, 1.0), (1, 1));
        assert_eq!(grid(4, 1.0), (2, 2));
        assert_eq!(grid(2, 2.0), (2, 1));
        assert_eq!(grid(48, 800.0 / 850.0), (7, 7));
    }
}
