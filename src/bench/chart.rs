//! SVG charts (plotters): error against frame time with the Pareto front, CPU frame cost
//! against node count, and series on log-log axes (frame time against light count).

use plotters::prelude::*;
use std::path::Path;

pub use super::chart_text::{overlapping, text_boxes};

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
    // Edge pixels, not the whole image: aliasing lives at silhouettes and occlusion edges, where
    // a viewer sees it; the interior, where every method agrees, would rank them by noise.
    let y = "mean |error| at edge pixels vs the pixel-integrated f64 truth (1/255, log)";
    speed_vs_accuracy_axes(path, title, points, ("GPU time per frame, median (ms, log)", y), true)
}

/// A tick label with the digits its size needs (log axes span decades).
fn tick(v: f64) -> String {
    match v.abs() {
        a if a >= 100.0 => format!("{v:.0}"),
        a if a >= 10.0 => format!("{v:.0}"),
        a if a >= 1.0 => format!("{v:.1}"),
        a if a >= 0.1 => format!("{v:.2}"),
        a if a >= 0.01 => format!("{v:.3}"),
        _ => format!("{v:.1e}"),
    }
}

/// The 1, 2, 5 × 10ⁿ values within `lo..=hi`: a log axis's ticks, labelled, several per
/// decade (plotters' own log axis labels only the decades).
fn one_two_five(lo: f64, hi: f64) -> Vec<f64> {
    let first = lo.log10().floor() as i32;
    let last = hi.log10().ceil() as i32;
    (first..=last).flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e))).filter(|v| (lo..=hi).contains(v)).collect()
}

/// Pixels a label of `chars` characters takes at `font` px (sans-serif: about 0.6 em each).
fn label_width(chars: usize, font: i32) -> i32 {
    (chars as i32 * font * 6 + 9) / 10
}

const LABEL_FONT: i32 = 11;

/// The chart on both log axes every chart here draws: x over `x` and y over `y` (their 1, 2, 5
/// ticks labelled; x by `x_label`), named, titled, without the light grid.
fn log_log<'c, 'p>(
    root: &DrawingArea<SVGBackend<'p>, plotters::coord::Shift>,
    title: &str,
    (x, y): ((f64, f64), (f64, f64)),
    (x_desc, y_desc): (&str, &str),
    x_label: &dyn Fn(&f64) -> String,
) -> Result<LogLogChart<'c, 'p>, String> {
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (x.0..x.1).log_scale().with_key_points(one_two_five(x.0, x.1)),
            (y.0..y.1).log_scale().with_key_points(one_two_five(y.0, y.1)),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .light_line_style(TRANSPARENT)
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(x_label)
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

type LogAxis = plotters::coord::combinators::WithKeyPoints<plotters::coord::combinators::LogCoord<f64>>;
type LogLogChart<'c, 'p> = ChartContext<'c, SVGBackend<'p>, Cartesian2d<LogAxis, LogAxis>>;

/// As [`speed_vs_accuracy`], with the axes named. Both axes are logarithmic, so one slow or
/// inaccurate variant does not squeeze the rest into a strip; a point at or below zero error
/// sits on the axis floor with "(≈ 0)" after its name. `front`: the Pareto front drawn (not
/// where the points are of different scenes, whose costs do not compete).
pub fn speed_vs_accuracy_axes(
    path: &Path,
    title: &str,
    points: &[Point],
    (x_desc, y_desc): (&str, &str),
    front: bool,
) -> Result<(), String> {
    let root = SVGBackend::new(path, (1000, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let positive = |v: f64| v.is_finite() && v > 0.0;
    let ms: Vec<f64> = points.iter().map(|p| p.ms).filter(|&v| positive(v)).collect();
    let (min_ms, max_ms) = (ms.iter().copied().fold(f64::INFINITY, f64::min), ms.iter().copied().fold(0.0, f64::max));
    let (min_ms, max_ms) = if min_ms <= max_ms { (min_ms * 0.7, max_ms * 1.5) } else { (0.1, 10.0) };
    let errors: Vec<f64> = points.iter().map(|p| p.error).filter(|&v| positive(v)).collect();
    let min_err = errors.iter().copied().fold(f64::INFINITY, f64::min);
    let max_err = errors.iter().copied().fold(0.0, f64::max);
    let (floor, max_err) =
        if min_err <= max_err { (min_err * 0.5, max_err.max(min_err * 4.0) * 1.5) } else { (1e-3, 1.0) };
    let axes = ((min_ms, max_ms), (floor, max_err));
    let mut chart = log_log(&root, title, axes, (x_desc, y_desc), &|v| tick(*v))?;
    let at = |p: &Point| (p.ms.clamp(min_ms, max_ms), if positive(p.error) { p.error.max(floor) } else { floor });
    let coords: Vec<(f64, f64)> = points.iter().map(at).collect();
    if front {
        let front = pareto_front(&coords);
        chart
            .draw_series(LineSeries::new(front.iter().map(|&i| coords[i]), ShapeStyle::from(&BLUE).stroke_width(2)))
            .map_err(err)?
            .label("Pareto front")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    }
    let labels: Vec<String> =
        points.iter().map(|p| if positive(p.error) { p.label.clone() } else { format!("{} (≈ 0)", p.label) }).collect();
    let pixels: Vec<(i32, i32)> = coords.iter().map(|c| chart.backend_coord(c)).collect();
    let area = chart.plotting_area().get_pixel_range();
    let bounds = (area.0.start, area.1.start, area.0.end, area.1.end);
    // The note (top right) and the legend (top left, with the front) keep their places.
    let note = "lower left is better: faster and more accurate";
    let note_at = (bounds.2 - label_width(note.chars().count(), 13) - 10, bounds.1 + 8);
    let mut reserved = vec![(note_at.0, note_at.1, bounds.2, note_at.1 + 15)];
    if front {
        reserved.push(legend_box(bounds, &["Pareto front"]));
    }
    let offsets = label_offsets(&labels, &pixels, bounds, &reserved);
    for (((p, c), label), &(dx, dy)) in points.iter().zip(&coords).zip(&labels).zip(&offsets) {
        let color = if p.highlight { RED } else { BLACK };
        let size = if p.highlight { 7 } else { 4 };
        let near =
            if dx >= 0 { (dx - 2, dy + 5) } else { (dx + label_width(label.chars().count(), LABEL_FONT) + 2, dy + 5) };
        let leader = PathElement::new(vec![(0, 0), near], color.mix(0.4));
        let font = ("sans-serif", LABEL_FONT).into_font().color(&color);
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(*c)
                    + Circle::new((0, 0), size, color.filled())
                    + leader
                    + Text::new(label.clone(), (dx, dy), font),
            ))
            .map_err(err)?;
    }
    // Which way is better, in the corner slow and inaccurate variants leave empty.
    root.draw(&Text::new(note, note_at, ("sans-serif", 13).into_font().color(&BLACK.mix(0.7)))).map_err(err)?;
    if front {
        draw_legend(&mut chart)?;
    }
    root.present().map_err(err)
}

/// The box plotters draws the legend of `names` in at the plotting area's top left (its
/// margin, a 20 px sample line, the names at the default 12 px, a line each), for the point
/// labels to keep clear of.
fn legend_box(bounds: (i32, i32, i32, i32), names: &[&str]) -> (i32, i32, i32, i32) {
    let widest = names.iter().map(|n| n.chars().count()).max().unwrap_or(0);
    let (x0, y0) = (bounds.0, bounds.1);
    (x0, y0, x0 + 10 + 20 + 10 + label_width(widest, 12) + 10, y0 + 10 + 18 * names.len() as i32 + 10)
}

/// The legend, top left: no point of either chart lies there (a fast, accurate variant sits
/// bottom left; cost grows with the node count).
fn draw_legend<'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, CT>,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .border_style(BLACK)
        .background_style(WHITE)
        .draw()
        .map_err(err)
}

/// Label offsets (pixels from each point) that keep labels clear of one another and of every
/// point: each label, top to bottom, takes the nearest free place beside its point — right,
/// then left, a line up or down at a time — inside `bounds` (x0, y0, x1, y1); a leader line
/// joins a moved label to its point.
fn label_offsets(
    labels: &[String],
    pixels: &[(i32, i32)],
    bounds: (i32, i32, i32, i32),
    reserved: &[(i32, i32, i32, i32)],
) -> Vec<(i32, i32)> {
    const LINE: i32 = LABEL_FONT + 3;
    let mut order: Vec<usize> = (0..labels.len()).collect();
    order.sort_by_key(|&i| (pixels[i].1, pixels[i].0));
    // The reserved boxes, every point's dot, then each label as it is placed: (x0, y0, x1, y1).
    let mut taken: Vec<(i32, i32, i32, i32)> = reserved.to_vec();
    taken.extend(pixels.iter().map(|&(x, y)| (x - 5, y - 5, x + 5, y + 5)));
    let mut offsets = vec![(8, -6); labels.len()];
    for i in order {
        let (x, y) = pixels[i];
        let w = label_width(labels[i].chars().count(), LABEL_FONT);
        let rect = |dx: i32, dy: i32| (x + dx, y + dy, x + dx + w, y + dy + LABEL_FONT);
        let free = |r: (i32, i32, i32, i32)| {
            let inside = r.0 >= bounds.0 && r.1 >= bounds.1 && r.2 <= bounds.2 && r.3 <= bounds.3;
            inside && !taken.iter().any(|&(a0, b0, a1, b1)| r.0 < a1 && a0 < r.2 && r.1 < b1 && b0 < r.3)
        };
        let candidates = (0..120).flat_map(|k| {
            let dy = -6 + if k % 2 == 0 { k / 2 } else { -(k + 1) / 2 } * LINE;
            [(8, dy), (-8 - w, dy)]
        });
        let (dx, dy) = candidates.clone().find(|&(dx, dy)| free(rect(dx, dy))).unwrap_or((8, -6));
        taken.push(rect(dx, dy));
        offsets[i] = (dx, dy);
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
    let (title, names) = ("CPU frame cost against node count", ("nodes (log)", "CPU ms per frame (log)"));
    let mut chart = log_log(&root, title, ((0.8, max_n), (min_ms, max_ms)), names, &|v| format!("{v:.0}"))?;
    let series = [
        ("build (scene → uniforms, draws)", 1usize, RED),
        ("upload + record", 2, BLUE),
        ("both, the thread's CPU time", 3, GREEN),
    ];
    for (name, col, color) in series {
        let value = |r: &(usize, f64, f64, f64)| [r.1, r.2, r.3][col - 1];
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.0 as f64, value(r).max(min_ms))).collect();
        draw_line(&mut chart, name, &pts, color)?;
    }
    // 0.1 µs per node, the target line.
    let target: Vec<(f64, f64)> = [1.0f64, max_n].iter().map(|&n| (n, (n * 1e-4).max(min_ms))).collect();
    chart
        .draw_series(LineSeries::new(target, ShapeStyle::from(&BLACK).stroke_width(1)))
        .map_err(err)?
        .label("0.1 µs per node")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    draw_legend(&mut chart)?;
    root.present().map_err(err)
}

/// Lines of (x, y) points on log-log axes, one per named series, each with its points marked.
pub fn series_log_log(
    path: &Path,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<(), String> {
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let points = || series.iter().flat_map(|(_, p)| p.iter());
    let (min_x, max_x) = points().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| (lo.min(p.0), hi.max(p.0)));
    let (min_y, max_y) = points().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
    let (x0, x1) = ((min_x * 0.7).max(1e-6), (max_x * 1.5).max(1.0));
    let (y0, y1) = ((min_y * 0.5).max(1e-6), (max_y * 2.0).max(0.01));
    let mut chart = log_log(&root, title, ((x0, x1), (y0, y1)), (x_desc, y_desc), &|v| tick(*v))?;
    for (i, (name, pts)) in series.iter().enumerate() {
        draw_line(&mut chart, name, pts, Palette99::pick(i).to_rgba())?;
    }
    draw_legend(&mut chart)?;
    root.present().map_err(err)
}

/// A named series as a line with its points marked, in the legend.
fn draw_line<C: Color + Copy + 'static>(
    chart: &mut LogLogChart<'_, '_>,
    name: &str,
    pts: &[(f64, f64)],
    color: C,
) -> Result<(), String> {
    chart
        .draw_series(LineSeries::new(pts.to_vec(), ShapeStyle::from(&color).stroke_width(2)))
        .map_err(err)?
        .label(name)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled()))).map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    /// The node-count chart labels its ticks below 0.1 ms too (1, 2, 5 per decade), as its
    /// rows reach there.
    #[test]
    fn the_node_chart_labels_small_times() {
        let rows: Vec<(usize, f64, f64, f64)> =
            [1, 10, 100, 1000, 10_000].iter().map(|&n| (n, 0.004 * n as f64 + 0.01, 0.002, 0.005)).collect();
        let path = std::env::temp_dir().join(format!("illum-nodes-{}.svg", std::process::id()));
        super::cost_vs_nodes(&path, &rows).expect("chart");
        let svg = std::fs::read_to_string(&path).expect("svg");
        let _ = std::fs::remove_file(&path);
        let small: Vec<f64> = super::text_boxes(&svg)
            .iter()
            .filter_map(|b| b.4.trim().parse::<f64>().ok())
            .filter(|&v| v > 0.0 && v < 0.1)
            .collect();
        assert!(small.len() >= 3, "ticks under 0.1 ms: {small:?}");
    }

    #[test]
    fn pareto() {
        let pts = [(1.0, 5.0), (2.0, 2.0), (3.0, 3.0), (4.0, 1.0), (1.5, 5.0)];
        assert_eq!(super::pareto_front(&pts), vec![0, 1, 3]);
    }

    /// A crowded chart: 36 variants, eight of them within a pixel of the default, one far
    /// outlier in time, one with zero error and one in the legend's corner. Both axes carry
    /// tick labels, no two labels (point labels, ticks, captions, the note, the legend)
    /// overlap, and every point is named.
    #[test]
    fn a_crowded_chart_has_ticks_and_no_overlapping_labels() {
        let mut points = Vec::new();
        for i in 0..36 {
            let (ms, error) = match i {
                0..=8 => (33.0 + i as f64 * 0.05, 0.14 + i as f64 * 0.0005),
                9 => (2000.0, 0.2),
                10 => (20.0, 0.0),
                // Fast and inaccurate, with a span of errors that lifts it into the legend's
                // corner (top left).
                11 => (8.0, 2.1),
                12 => (50.0, 0.001),
                _ => (10.0 + i as f64 * 3.1, 0.1 + (i % 7) as f64 * 0.3),
            };
            points.push(super::Point { label: format!("variant number {i}"), ms, error, highlight: i == 0 });
        }
        let path = std::env::temp_dir().join(format!("illum-chart-{}.svg", std::process::id()));
        super::speed_vs_accuracy(&path, "a crowded chart", &points).expect("chart");
        let svg = std::fs::read_to_string(&path).expect("svg");
        let _ = std::fs::remove_file(&path);
        if let Some(keep) = std::env::var_os("ILLUM_KEEP_CHART") {
            let _ = std::fs::write(keep, &svg);
        }
        let boxes = super::text_boxes(&svg);
        for i in 0..36 {
            assert!(boxes.iter().any(|b| b.4.starts_with(&format!("variant number {i}"))), "point {i} has no label");
        }
        assert!(boxes.iter().any(|b| b.4 == "variant number 10 (≈ 0)"), "the zero-error point says so");
        let numbers: Vec<_> = boxes.iter().filter(|b| b.4.trim().parse::<f64>().is_ok()).collect();
        let left = numbers.iter().filter(|b| b.2 < 100.0).count();
        let bottom = numbers.iter().filter(|b| b.1 > 560.0).count();
        assert!(
            left >= 3 && bottom >= 3,
            "{numbers:?} tick labels: {left} on the error axis, {bottom} on the time axis"
        );
        let overlaps = super::overlapping(&boxes);
        assert!(overlaps.is_empty(), "overlapping labels: {overlaps:?}");
    }
}
