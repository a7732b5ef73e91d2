//! Scripted viewer runs (`illum view --script FILE`): a JSON list of steps, each done at one
//! frame — a key press (named as in the key map of `input.rs`), a resize, minimize/restore or
//! an orbit. Tests and benchmarks drive the real viewer with it.

use serde::Deserialize;
use std::path::Path;

/// A scripted step: at frame `frame`, do what its fields say.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    pub frame: u64,
    /// A key name from the key map ("M", "F5", "Escape"): pressed and released.
    #[serde(default)]
    pub key: Option<String>,
    #[serde(default)]
    pub resize: Option<[u32; 2]>,
    #[serde(default)]
    pub minimize: bool,
    #[serde(default)]
    pub restore: bool,
    #[serde(default)]
    pub orbit: Option<[f64; 2]>,
}

/// The steps not yet done.
#[derive(Debug, Default)]
pub struct Script {
    steps: Vec<Step>,
}

impl Script {
    pub fn new(steps: Vec<Step>) -> Self {
        Self { steps }
    }

    /// Reads a script file; errors name the file, line and column. Unknown key names are
    /// refused here, before any window opens.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = crate::files::read_text(path, 16 << 20)?;
        let steps: Vec<Step> = serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}:{}:{}: {e}", path.display(), e.line(), e.column()))?;
        for step in &steps {
            if let Some(k) = &step.key {
                anyhow::ensure!(
                    super::input::key_by_name(k).is_some(),
                    "{}: frame {}: unknown key {k:?} (the key map's names: M, C, T, V, P, R, F5, H, Escape, W, A, S, D, Space, Shift)",
                    path.display(),
                    step.frame
                );
            }
        }
        Ok(Self::new(steps))
    }

    /// Whether every step was done.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// Removes and returns the steps due at `frame`, in file order.
    pub fn take_due(&mut self, frame: u64) -> Vec<Step> {
        let (due, rest) = std::mem::take(&mut self.steps).into_iter().partition(|s| s.frame == frame);
        self.steps = rest;
        due
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_come_due_once_in_order() {
        let steps: Vec<Step> = serde_json::from_str(
            r#"[{"frame": 2, "key": "M"}, {"frame": 1, "orbit": [0.1, 0]}, {"frame": 2, "key": "C"}]"#,
        )
        .expect("valid script");
        let mut script = Script::new(steps);
        assert!(script.take_due(0).is_empty());
        assert_eq!(script.take_due(1).len(), 1);
        let keys: Vec<_> = script.take_due(2).into_iter().filter_map(|s| s.key).collect();
        assert_eq!(keys, ["M", "C"]);
        assert!(script.take_due(2).is_empty());
    }
}
