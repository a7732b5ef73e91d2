//! SVG charts (plotters): error against frame time with the Pareto front, and CPU frame
//! cost against node count.

use plotters::prelude::*;
use std::path::Path;

pub struct Point {
    pub label: String,
    pub ms: f64,
    pub error: f64,
    pub highlight: bool,
}

/// Indices of the points no other point beats in both time and error.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| {
            !points.iter().enumerate().any(|(j, q)| {
                j != i && q.0 <= points[i].0 && q.1 <= points[i].1 && (q.0 < points[i].0 || q.1 < points[i].1)
            })
        })
        .collect();
    front.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    front
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

pub fn speed_vs_accuracy(path: &Path, title: &str, points: &[Point]) -> Result<(), String> {
    let y = "mean |error|, every pixel, vs the pixel-integrated f64 truth (1/255, log)";
    speed_vs_accuracy_axes(path, title, points, "GPU time per frame, median (ms)", y)
}

/// As [`speed_vs_accuracy`], with the axes named.
pub fn speed_vs_accuracy_axes(
    path: &Path,
    title: &str,
    points: &[Point],
    x_desc: &str,
    y_desc: &str,
) -> Result<(), String> {
    let root = SVGBackend::new(path, (1000, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let max_ms = points.iter().map(|p| p.ms).fold(1.0, f64::max) * 1.15;
    let min_err = points.iter().map(|p| p.error).fold(f64::INFINITY, f64::min).max(1e-3);
    let max_err = points.iter().map(|p| p.error).fold(0.0, f64::max).max(min_err * 10.0) * 1.5;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..max_ms, (min_err * 0.7..max_err).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .light_line_style(TRANSPARENT)
        .x_desc(x_desc)
        .y_desc(y_desc)
        .y_label_formatter(&|v| if *v < 0.01 { format!("{v:.1e}") } else { format!("{v:.2}") })
        .x_label_formatter(&|v| format!("{v:.1}"))
        .draw()
        .map_err(err)?;
    let coords: Vec<(f64, f64)> = points.iter().map(|p| (p.ms, p.error)).collect();
    let front = pareto_front(&coords);
    chart
        .draw_series(LineSeries::new(front.iter().map(|&i| coords[i]), ShapeStyle::from(&BLUE).stroke_width(2)))
        .map_err(err)?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    let pixels: Vec<(i32, i32)> = points.iter().map(|p| chart.backend_coord(&(p.ms, p.error))).collect();
    let offsets = label_offsets(points, &pixels);
    for (p, &(dx, dy)) in points.iter().zip(&offsets) {
        let color = if p.highlight { RED } else { BLACK };
        let size = if p.highlight { 7 } else { 4 };
        let leader = PathElement::new(vec![(0, 0), (dx - 2, dy + 5)], color.mix(0.4));
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((p.ms, p.error))
                    + Circle::new((0, 0), size, color.filled())
                    + leader
                    + Text::new(p.label.clone(), (dx, dy), ("sans-serif", 11).into_font().color(&color)),
            ))
            .map_err(err)?;
    }
    chart.configure_series_labels().border_style(BLACK).background_style(WHITE).draw().map_err(err)?;
    root.present().map_err(err)
}

/// Label offsets (pixels from each point) that keep labels from overlapping one another:
/// each label, top to bottom, takes the nearest free slot beside its point, stepping down or
/// up a line at a time (a leader line joins a moved label to its point).
fn label_offsets(points: &[Point], pixels: &[(i32, i32)]) -> Vec<(i32, i32)> {
    const LINE: i32 = 13;
    let width = |p: &Point| 6 * p.label.chars().count() as i32;
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by_key(|&i| (pixels[i].1, pixels[i].0));
    let mut placed: Vec<(i32, i32, i32, i32)> = Vec::new(); // x0, y0, x1, y1 of each label
    let mut offsets = vec![(8, -6); points.len()];
    for i in order {
        let (x, y) = pixels[i];
        let w = width(&points[i]);
        let free = |dy: i32| {
            let (x0, y0, x1, y1) = (x + 8, y + dy, x + 8 + w, y + dy + LINE - 2);
            !placed.iter().any(|&(a0, b0, a1, b1)| x0 < a1 && a0 < x1 && y0 < b1 && b0 < y1)
        };
        let dy = (0..40).map(|k| -6 + if k % 2 == 0 { k / 2 } else { -(k + 1) / 2 } * LINE).find(|&dy| free(dy));
        let dy = dy.unwrap_or(-6);
        placed.push((x + 8, y + dy, x + 8 + w, y + dy + LINE - 2));
        offsets[i] = (8, dy);
    }
    offsets
}

/// `rows`: (nodes, build ms, record ms, build + record as the thread's CPU time ms).
pub fn cost_vs_nodes(path: &Path, rows: &[(usize, f64, f64, f64)]) -> Result<(), String> {
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let max_n = rows.iter().map(|r| r.0).max().unwrap_or(10).max(10) as f64 * 1.5;
    let max_ms = rows.iter().map(|r| r.1.max(r.2).max(r.3)).fold(0.01, f64::max) * 2.0;
    let min_ms = rows.iter().map(|r| r.1.min(r.2).min(r.3)).fold(f64::INFINITY, f64::min).max(1e-4) * 0.5;
    let mut chart = ChartBuilder::on(&root)
        .caption("CPU frame cost against node count", ("sans-serif", 20))
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((0.8..max_n).log_scale(), (min_ms..max_ms).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .light_line_style(TRANSPARENT)
        .x_desc("nodes (log)")
        .y_desc("CPU ms per frame (log)")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.3}"))
        .draw()
        .map_err(err)?;
    let series = [
        ("build (scene → uniforms, draws)", 1usize, RED),
        ("upload + record", 2, BLUE),
        ("both, the thread's CPU time", 3, GREEN),
    ];
    for (name, col, color) in series {
        let value = |r: &(usize, f64, f64, f64)| [r.1, r.2, r.3][col - 1];
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.0 as f64, value(r).max(min_ms))).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), ShapeStyle::from(&color).stroke_width(2)))
            .map_err(err)?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled()))).map_err(err)?;
    }
    // 0.1 µs per node, the target line.
    let target: Vec<(f64, f64)> = [1.0f64, max_n].iter().map(|&n| (n, (n * 1e-4).max(min_ms))).collect();
    chart
        .draw_series(LineSeries::new(target, ShapeStyle::from(&BLACK).stroke_width(1)))
        .map_err(err)?
        .label("0.1 µs per node")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    chart.configure_series_labels().border_style(BLACK).background_style(WHITE).draw().map_err(err)?;
    root.present().map_err(err)
}

#[cfg(test)]
mod tests {
    #[test]
    fn pareto() {
        let pts = [(1.0, 5.0), (2.0, 2.0), (3.0, 3.0), (4.0, 1.0), (1.5, 5.0)];
        assert_eq!(super::pareto_front(&pts), vec![0, 1, 3]);
    }

    #[test]
    fn crowded_labels_do_not_overlap() {
        let point = |label: &str| super::Point { label: label.into(), ms: 0.0, error: 0.0, highlight: false };
        let points = [point("wood 3 octaves"), point("default (auto-LOD)"), point("sphere 64x32"), point("far")];
        let pixels = [(100, 100), (102, 101), (99, 100), (400, 100)];
        let offsets = super::label_offsets(&points, &pixels);
        let boxes: Vec<_> = (0..3).map(|i| (pixels[i].1 + offsets[i].1, pixels[i].1 + offsets[i].1 + 11)).collect();
        for a in 0..3 {
            for b in a + 1..3 {
                assert!(boxes[a].1 <= boxes[b].0 || boxes[b].1 <= boxes[a].0, "{boxes:?}");
            }
        }
        assert_eq!(offsets[3], (8, -6), "a label with room stays beside its point");
    }
}
