//! The viewer's particle clock: real time turned into whole simulation steps (a fixed step,
//! so the particles do not depend on the frame rate), pause, restart and show/hide.

/// Real time one frame may add: after a stall the simulation skips ahead at most this much
/// instead of running a burst of steps (and falling further behind).
pub const MAX_FRAME_SECONDS: f64 = 0.1;

/// GPU time the steps of one frame may take (a 60 Hz frame's worth). Where a step costs more
/// than this allows (hundreds of thousands of particles on a CPU rasterizer) the particles
/// move in slow motion, at least one step a frame, rather than the frame growing with its
/// own length: catching up on a slow frame's real time would make the next slower still.
pub const SIM_BUDGET_MS: f64 = 16.0;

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
    /// The GPU's measured cost of one step (0: not measured yet).
    ms_per_step: f64,
}

impl ParticleClock {
    /// Adds `seconds` of real time (capped at [`MAX_FRAME_SECONDS`]) in steps of `time_step`,
    /// at most as many as [`SIM_BUDGET_MS`] allows at the measured cost; returns the steps.
    pub fn advance(&mut self, seconds: f64, time_step: f64) -> u64 {
        if self.paused || time_step.is_nan() || time_step <= 0.0 {
            return 0;
        }
        self.carry += seconds.clamp(0.0, MAX_FRAME_SECONDS);
        let mut steps = (self.carry / time_step).floor();
        self.carry -= steps * time_step;
        if self.ms_per_step > 0.0 {
            let budget = (SIM_BUDGET_MS / self.ms_per_step).floor().max(1.0);
            if steps > budget {
                // Slow motion: the real time beyond the budget is let go, not owed.
                steps = budget;
                self.carry = 0.0;
            }
        }
        self.steps += steps as u64;
        steps as u64
    }

    /// The GPU took `simulation_ms` for a frame of `steps` steps.
    pub fn measured(&mut self, simulation_ms: f64, steps: u64) {
        if steps > 0 && simulation_ms.is_finite() && simulation_ms > 0.0 {
            self.ms_per_step = simulation_ms / steps as f64;
        }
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

    #[test]
    fn steps_the_gpu_cannot_afford_become_slow_motion() {
        let dt = 1.0 / 120.0;
        let mut clock = ParticleClock::default();
        clock.measured(0.6, 2); // 0.3 ms a step: real time
        assert_eq!(clock.advance(0.05, dt), 6);
        clock.measured(60.0, 2); // 30 ms a step: over the 16 ms budget, one step a frame
        assert_eq!(clock.advance(0.2, dt), 1);
        assert_eq!(clock.advance(0.2, dt), 1, "no debt carried to the next frame");
        clock.measured(24.0, 3); // 8 ms a step: two fit
        assert_eq!(clock.advance(0.1, dt), 2);
        clock.measured(f64::NAN, 1);
        assert_eq!(clock.advance(0.1, dt), 2, "a bad measurement is ignored");
    }
}
