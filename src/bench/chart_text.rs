//! Reading a chart back: the text boxes of an SVG the charts wrote and which of them overlap
//! (the tests' check that labels read at a glance).

/// The text boxes of an SVG's `<text>` elements: (x0, y0, x1, y1, text), with plotters'
/// anchors (start, middle, end) and its 0.76em baseline shift, 0.6 em per character.
pub fn text_boxes(svg: &str) -> Vec<(f64, f64, f64, f64, String)> {
    let attr = |tag: &str, name: &str| -> Option<String> {
        let at = tag.find(&format!(" {name}=\""))? + name.len() + 3;
        Some(tag[at..at + tag[at..].find('"')?].to_string())
    };
    let mut boxes = Vec::new();
    for part in svg.split("<text").skip(1) {
        let (tag, rest) = part.split_once('>').expect("a text tag");
        let text = rest.split("</text>").next().unwrap_or("").trim().to_string();
        let num = |name: &str| attr(tag, name).and_then(|v| v.trim_end_matches("px").parse::<f64>().ok());
        let (x, y, size) = (num("x").unwrap_or(0.0), num("y").unwrap_or(0.0), num("font-size").unwrap_or(11.0));
        let w = text.chars().count() as f64 * size * 0.6;
        let x0 = match attr(tag, "text-anchor").as_deref() {
            Some("middle") => x - w / 2.0,
            Some("end") => x - w,
            _ => x,
        };
        let y0 = if tag.contains("dy=\"0.76em\"") {
            y
        } else if tag.contains("dy=\"0.5ex\"") {
            y - size / 2.0
        } else {
            y - size
        };
        boxes.push((x0, y0, x0 + w, y0 + size, text));
    }
    boxes
}

/// Pairs of the boxes of [`text_boxes`] that overlap.
pub fn overlapping(boxes: &[(f64, f64, f64, f64, String)]) -> Vec<(String, String)> {
    let mut pairs = Vec::new();
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            if a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3 {
                pairs.push((a.4.clone(), b.4.clone()));
            }
        }
    }
    pairs
}
