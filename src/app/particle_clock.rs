//! The viewer's particle clock: real time turned into whole simulation steps (a fixed step,
//! so the particles do not depend on the frame rate), pause, restart and show/hide.

/// Real time one frame may add: after a stall the simulation skips ahead at most this much
/// instead of running a burst of steps (and falling further behind).
pub const MAX_FRAME_SECONDS: f64 = 0.1;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ParticleClock {
    /// Steps simulated since the emitters (re)started.
    pub steps: u64,
    pub paused: bool,
    pub hidden: bool,
    /// Counts restarts; the renderer starts over when it changes.
    pub epoch: u64,
    /// Real time not yet turned into a step.
    carry: f64,
}

impl ParticleClock {
    /// Adds `seconds` of real time (capped at [`MAX_FRAME_SECONDS`]) in steps of `time_step`.
    pub fn advance(&mut self, seconds: f64, time_step: f64) {
        if self.paused || time_step.is_nan() || time_step <= 0.0 {
            return;
        }
        self.carry += seconds.clamp(0.0, MAX_FRAME_SECONDS);
        let steps = (self.carry / time_step).floor();
        self.steps += steps as u64;
        self.carry -= steps * time_step;
    }

    /// Pauses, or resumes without catching up on the paused time.
    pub fn toggle_pause(&mut self) {
        self.paused = !self.paused;
        self.carry = 0.0;
    }

    /// " | 750 particles", with "(hidden)" and ", paused" where they apply; empty without emitters.
    pub fn title(&self, emitters: &[crate::scene::emitter::Emitter], time_step: f64) -> String {
        if emitters.is_empty() {
            return String::new();
        }
        let alive: u64 = emitters.iter().map(|e| e.alive(self.steps, time_step)).sum();
        let shown = if self.hidden { " (hidden)" } else { "" };
        let state = if self.paused { ", paused" } else { "" };
        format!(" | {alive} particles{shown}{state}")
    }

    pub fn restart(&mut self) {
        self.steps = 0;
        self.carry = 0.0;
        self.epoch += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_follow_real_time_not_frames_and_pause_does_not_catch_up() {
        let dt = 1.0 / 120.0;
        let (mut fast, mut slow) = (ParticleClock::default(), ParticleClock::default());
        for _ in 0..120 {
            fast.advance(1.0 / 120.0, dt);
        }
        for _ in 0..30 {
            slow.advance(1.0 / 30.0, dt);
        }
        assert!((fast.steps as i64 - 120).abs() <= 1 && (slow.steps as i64 - 120).abs() <= 1);
        fast.toggle_pause();
        fast.advance(5.0, dt);
        let at = fast.steps;
        fast.toggle_pause();
        fast.advance(dt * 1.5, dt);
        assert_eq!(fast.steps, at + 1, "no burst after a pause");
        fast.advance(10.0, dt);
        assert!(fast.steps - at <= 14, "a stall adds at most {MAX_FRAME_SECONDS} s");
        fast.restart();
        assert_eq!((fast.steps, fast.epoch), (0, 1));
    }
}
