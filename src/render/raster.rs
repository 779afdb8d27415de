//! Scan conversion of one triangle in screen coordinates, shared by the
//! shaded views and the disk maps: which pixel centres it covers, their
//! barycentric coordinates, and how far each lies from the nearest edge
//! (what draws the one-pixel mesh lines).

/// Twice the signed area of the screen triangle `s` (positive when it
/// runs clockwise on the screen, whose y axis points down).
pub(crate) fn signed_area(s: [(f64, f64); 3]) -> f64 {
    (s[1].0 - s[0].0) * (s[2].1 - s[0].1) - (s[2].0 - s[0].0) * (s[1].1 - s[0].1)
}

/// The lengths in pixels of the edges opposite each corner.
pub(crate) fn edge_lengths(s: [(f64, f64); 3]) -> [f64; 3] {
    [(1, 2), (2, 0), (0, 1)]
        .map(|(a, b)| ((s[a].0 - s[b].0).powi(2) + (s[a].1 - s[b].1).powi(2)).sqrt())
}

/// Visit every pixel (x, y) in [x0, x1] × [y0, y1] whose centre lies in the
/// triangle `s`, with `area` = `signed_area(s)` (not 0) and `lens` =
/// `edge_lengths(s)`: `visit(x, y, barycentric, distance to the nearest
/// edge in pixels)`.
pub(crate) fn rasterise(
    s: [(f64, f64); 3],
    area: f64,
    lens: [f64; 3],
    clip: (i64, i64, i64, i64),
    mut visit: impl FnMut(i64, i64, [f64; 3], f64),
) {
    let (x0, y0, x1, y1) = clip;
    let lo = |k: fn(&(f64, f64)) -> f64| s.iter().map(k).fold(f64::INFINITY, f64::min);
    let hi = |k: fn(&(f64, f64)) -> f64| s.iter().map(k).fold(f64::NEG_INFINITY, f64::max);
    let (bx0, bx1) = (
        (lo(|q| q.0).floor() as i64).max(x0),
        (hi(|q| q.0).ceil() as i64).min(x1),
    );
    let (by0, by1) = (
        (lo(|q| q.1).floor() as i64).max(y0),
        (hi(|q| q.1).ceil() as i64).min(y1),
    );
    for py in by0..=by1 {
        for px in bx0..=bx1 {
            let (fx, fy) = (px as f64 + 0.5, py as f64 + 0.5);
            let l0 = ((s[1].0 - fx) * (s[2].1 - fy) - (s[2].0 - fx) * (s[1].1 - fy)) / area;
            let l1 = ((s[2].0 - fx) * (s[0].1 - fy) - (s[0].0 - fx) * (s[2].1 - fy)) / area;
            let l2 = 1.0 - l0 - l1;
            if l0 < 0.0 || l1 < 0.0 || l2 < 0.0 {
                continue;
            }
            // distance in pixels to the nearest edge: λ_i · 2A / |edge_i|
            let dist = [l0, l1, l2]
                .iter()
                .zip(&lens)
                .map(|(l, len)| l * area.abs() / len.max(1e-12))
                .fold(f64::INFINITY, f64::min);
            visit(px, py, [l0, l1, l2], dist);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_right_triangle_covers_half_its_square_and_its_edge_distances_are_right() {
        let s = [(0.0, 0.0), (10.0, 0.0), (0.0, 10.0)];
        let (area, lens) = (signed_area(s), edge_lengths(s));
        assert_eq!(area, 100.0);
        let mut covered = 0;
        let mut corner = None;
        rasterise(s, area, lens, (0, 0, 20, 20), |x, y, l, d| {
            covered += 1;
            assert!(l.iter().all(|&v| v >= 0.0) && (l.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            if (x, y) == (0, 0) {
                corner = Some(d);
            }
        });
        // pixel centres (i + 0.5, j + 0.5) with i + j + 1 <= 10: 55 of them
        assert_eq!(covered, 55);
        assert!((corner.unwrap() - 0.5).abs() < 1e-12);
        let mut clipped = 0;
        rasterise(s, area, lens, (0, 0, 4, 4), |x, y, _, _| {
            assert!(x <= 4 && y <= 4);
            clipped += 1;
        });
        assert_eq!(clipped, 25);
    }
}
