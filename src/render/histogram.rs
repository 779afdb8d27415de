//! Quality histograms as a PNG (like Fig. 5 of the paper): one panel per
//! measure (κ of triangles, γ of tetrahedra), 40 bins, one bar colour per
//! file (the same file the same colour in every panel), bars in percent of
//! elements so meshes of different sizes compare.

use super::canvas::{palette, Canvas, BLACK, GREY, LIGHT_GREY, WHITE};
use crate::mesh::quality::QualityStats;

/// One file's histogram for one measure.
pub struct Series<'a> {
    pub label: &'a str,
    pub stats: &'a QualityStats,
    /// The file's colour (`palette` index), the same in every panel.
    pub colour: usize,
}

/// A panel per (title, series list); panels without series are skipped.
pub fn render(panels: &[(&str, Vec<Series<'_>>)]) -> Canvas {
    let panels: Vec<&(&str, Vec<Series<'_>>)> = panels.iter().filter(|p| !p.1.is_empty()).collect();
    let (w, ph) = (960i64, 430i64);
    let mut c = Canvas::new(
        w as usize,
        (ph * panels.len().max(1) as i64) as usize,
        WHITE,
    );
    for (pi, (title, series)) in panels.iter().enumerate() {
        draw_panel(&mut c, pi as i64 * ph, w, ph, title, series);
    }
    c
}

fn draw_panel(c: &mut Canvas, top: i64, w: i64, h: i64, title: &str, series: &[Series<'_>]) {
    let (left, right) = (80, w - 30);
    let (plot_top, plot_bottom) = (top + 50, top + h - 70 - 16 * series.len() as i64);
    c.text(left, top + 15, title, 3, BLACK);
    let max_pct = series
        .iter()
        .flat_map(|s| {
            s.stats
                .histogram
                .iter()
                .map(move |&n| 100.0 * n as f64 / s.stats.count.max(1) as f64)
        })
        .fold(0.0f64, f64::max);
    // a round axis top
    let step = [1.0, 2.0, 5.0, 10.0, 20.0, 25.0, 50.0]
        .into_iter()
        .find(|s| max_pct / s <= 6.0)
        .unwrap_or(20.0);
    let ymax = (max_pct / step).ceil().max(1.0) * step;
    let y_of =
        |pct: f64| plot_bottom - ((plot_bottom - plot_top) as f64 * pct / ymax).round() as i64;
    // grid and y labels
    let mut v = 0.0;
    while v <= ymax + 1e-9 {
        let y = y_of(v);
        c.line(left, y, right, y, LIGHT_GREY);
        let label = format!("{v}%");
        c.text(
            left - 8 - Canvas::text_width(&label, 2),
            y - 7,
            &label,
            2,
            BLACK,
        );
        v += step;
    }
    // bars
    let bins = series.first().map_or(1, |s| s.stats.histogram.len().max(1));
    let bin_w = (right - left) as f64 / bins as f64;
    let n = series.len().max(1) as f64;
    for (si, s) in series.iter().enumerate() {
        let colour = palette(s.colour);
        for (b, &count) in s.stats.histogram.iter().enumerate() {
            let pct = 100.0 * count as f64 / s.stats.count.max(1) as f64;
            let x0 = left as f64 + bin_w * (b as f64 + 0.08 + 0.84 * si as f64 / n);
            let x1 = x0 + bin_w * 0.84 / n;
            c.fill_rect(
                x0.round() as i64,
                y_of(pct),
                x1.round() as i64,
                plot_bottom,
                colour,
            );
        }
    }
    // axes and x labels
    c.line(left, plot_bottom, right, plot_bottom, BLACK);
    c.line(left, plot_top, left, plot_bottom, BLACK);
    let tick_w = (right - left) as f64 / 10.0;
    for t in 0..=10 {
        let x = left + (tick_w * t as f64).round() as i64;
        c.line(x, plot_bottom, x, plot_bottom + 5, BLACK);
        let label = format!("{:.1}", t as f64 / 10.0);
        c.text(
            x - Canvas::text_width(&label, 2) / 2,
            plot_bottom + 10,
            &label,
            2,
            BLACK,
        );
    }
    // legend: colour, label, min and mean
    for (si, s) in series.iter().enumerate() {
        let y = plot_bottom + 34 + 16 * si as i64;
        c.fill_rect(left, y, left + 12, y + 12, palette(s.colour));
        let text = format!(
            "{}  N={}  MIN {:.3}  P1 {:.3}  MEAN {:.3}",
            s.label, s.stats.count, s.stats.min, s.stats.p1, s.stats.mean
        );
        c.text(left + 20, y, &text, 2, if si == 0 { BLACK } else { GREY });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bar_is_drawn_in_the_series_colour_where_the_data_is() {
        let values: Vec<f64> = (0..100).map(|i| 0.95 + 0.0004 * i as f64).collect();
        let stats = QualityStats::of(&values).unwrap();
        let c = render(&[(
            "KAPPA",
            vec![Series {
                label: "a.msh",
                stats: &stats,
                colour: 0,
            }],
        )]);
        // all elements in the bins from 0.95: their bars reach up the plot
        let x = 80 + (850.0 * 0.97) as usize;
        let mid_y = 200;
        assert_eq!(c.get(x, mid_y), palette(0));
        // the first bin is empty
        let x0 = 80 + 40;
        assert_ne!(c.get(x0, mid_y), palette(0));
        // nor does the bin below 0.95
        let x1 = 80 + (850.0 * 0.93) as usize;
        assert_ne!(c.get(x1, mid_y), palette(0));
    }

    #[test]
    fn a_file_keeps_its_colour_in_every_panel() {
        let values: Vec<f64> = vec![0.5; 50];
        let stats = QualityStats::of(&values).unwrap();
        // the second file alone in the second panel: its colour, not the first's
        let c = render(&[
            (
                "KAPPA",
                vec![
                    Series {
                        label: "a",
                        stats: &stats,
                        colour: 0,
                    },
                    Series {
                        label: "b",
                        stats: &stats,
                        colour: 1,
                    },
                ],
            ),
            (
                "GAMMA",
                vec![Series {
                    label: "b",
                    stats: &stats,
                    colour: 1,
                }],
            ),
        ]);
        let x = 80 + (850.0 * 0.5125) as usize;
        assert_eq!(c.get(x, 430 + 250), palette(1));
    }
}
