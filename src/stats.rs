//! Order statistics of measured times (the bench, capture and the viewer report them).

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Summary {
    pub median: f64,
    pub p10: f64,
    pub p90: f64,
    pub min: f64,
    pub count: usize,
}

impl Summary {
    pub fn of(values: &[f64]) -> Self {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Self::default();
        }
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        Self { median: at(0.5), p10: at(0.1), p90: at(0.9), min: v[0], count: v.len() }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn quantiles() {
        let s = super::Summary::of(&[5.0, 1.0, 3.0, 2.0, 4.0, f64::NAN]);
        assert_eq!((s.median, s.min, s.count), (3.0, 1.0, 5));
        assert_eq!(super::Summary::of(&[]).count, 0);
    }
}
