//! The progress bar: simulated time against the scenario duration, and the speed-up.

use std::io::{IsTerminal, Write};
use std::time::Instant;

/// Renders one progress line, e.g. `[#########.........]  120.0 / 300.0 s sim   48.1x`.
pub fn render(sim_s: f64, duration_s: f64, wall_s: f64, width: usize) -> String {
    let frac = if duration_s > 0.0 {
        (sim_s / duration_s).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let filled = (frac * width as f64).round() as usize;
    let speed = if wall_s > 0.0 { sim_s / wall_s } else { 0.0 };
    format!(
        "[{}{}] {:7.1} / {:.1} s sim {:7.1}x",
        "#".repeat(filled),
        ".".repeat(width - filled),
        sim_s,
        duration_s,
        speed
    )
}

/// Writes progress to stderr: redrawn in place on a terminal, a line per 10 % otherwise
/// (logs and CI output stay short).
pub struct ProgressBar {
    duration_s: f64,
    start: Instant,
    tty: bool,
    last_decile: i64,
    enabled: bool,
}

impl ProgressBar {
    /// A bar for a scenario of `duration_s`; `enabled = false` prints nothing.
    pub fn new(duration_s: f64, enabled: bool) -> Self {
        Self {
            duration_s,
            start: Instant::now(),
            tty: std::io::stderr().is_terminal(),
            last_decile: -1,
            enabled,
        }
    }

    /// Shows `sim_s`.
    pub fn update(&mut self, sim_s: f64) {
        if !self.enabled {
            return;
        }
        let line = render(
            sim_s,
            self.duration_s,
            self.start.elapsed().as_secs_f64(),
            30,
        );
        let mut err = std::io::stderr().lock();
        if self.tty {
            let _ = write!(err, "\r{line}");
        } else {
            let decile = (10.0 * sim_s / self.duration_s.max(1e-9)).floor() as i64;
            if decile > self.last_decile {
                self.last_decile = decile;
                let _ = writeln!(err, "{line}");
            }
        }
        let _ = err.flush();
    }

    /// Ends the bar's line.
    pub fn finish(&mut self) {
        if self.enabled && self.tty {
            eprintln!();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::render;

    #[test]
    fn bar_fills_with_simulated_time() {
        assert_eq!(
            render(150.0, 300.0, 3.0, 10),
            "[#####.....]   150.0 / 300.0 s sim    50.0x"
        );
        assert!(render(400.0, 300.0, 1.0, 10).starts_with("[##########]"));
        assert!(render(0.0, 0.0, 0.0, 4).starts_with("[####]"));
    }
}
