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

/// The calling thread's CPU time in milliseconds (`CLOCK_THREAD_CPUTIME_ID`; NaN where there
/// is none): what the thread ran, not how long other threads held the cores. On a CPU Vulkan
/// driver the GPU's work runs on the same cores as the frame's build, so a build's wall time
/// there includes the GPU's; its thread time does not.
pub fn thread_cpu_ms() -> f64 {
    #[cfg(unix)]
    {
        let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: clock_gettime writes the timespec it is given and nothing else.
        if unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) } == 0 {
            return t.tv_sec as f64 * 1e3 + t.tv_nsec as f64 * 1e-6;
        }
    }
    f64::NAN
}

#[cfg(test)]
mod tests {
    #[test]
    fn quantiles() {
        let s = super::Summary::of(&[5.0, 1.0, 3.0, 2.0, 4.0, f64::NAN]);
        assert_eq!((s.median, s.min, s.count), (3.0, 1.0, 5));
        assert_eq!(super::Summary::of(&[]).count, 0);
    }

    #[test]
    fn thread_time_counts_work_not_sleep() {
        let start = super::thread_cpu_ms();
        std::thread::sleep(std::time::Duration::from_millis(30));
        let slept = super::thread_cpu_ms() - start;
        let mut x = 1u64;
        let busy_start = super::thread_cpu_ms();
        while super::thread_cpu_ms() - busy_start < 5.0 {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
        }
        assert!(slept < 5.0, "sleeping 30 ms cost {slept:.2} ms of thread time");
    }
}
