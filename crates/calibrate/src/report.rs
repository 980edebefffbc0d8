//! The fit report in words: what was fitted per log and what was held, the residuals, the
//! spread of the healthy baseline, the false-alarm margin, the warnings.

use std::fmt::Write;

use crate::profile::{LoadSource, MotorProfile, ScaleSource};

impl MotorProfile {
    /// The fit report as text (what `motordiag calibrate` prints).
    pub fn report(&self) -> String {
        let mut s = String::new();
        self.write_fit(&mut s);
        self.write_sequences(&mut s);
        self.write_logs(&mut s);
        self.write_baseline_and_decision(&mut s);
        s
    }

    /// The report's first part: the logs, the scale, the load, the sensors, the magnetising
    /// inductance.
    fn write_fit(&self, s: &mut String) {
        let f = &self.fit;
        // The logs' own supply frequencies: their mean alone would put 50 and 60 Hz logs at
        // a 55 Hz no log ran at.
        let (lo, hi) = self
            .supply_hz_per_log
            .iter()
            .fold((self.supply_hz, self.supply_hz), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let at = if hi - lo > 0.5 {
            format!("at {lo:.2} to {hi:.2} Hz")
        } else {
            format!("at {:.2} Hz", self.supply_hz)
        };
        let _ = writeln!(
            s,
            "calibrated on {} healthy windows of {} logs {at}, {} Hz sampling",
            self.baseline.windows,
            f.logs.len(),
            self.sample_rate_hz
        );
        let scale = match f.scale_source {
            ScaleSource::Stated => "stated",
            ScaleSource::Amperes => {
                "taken as amperes: the currents fit this motor within its rating"
            }
            ScaleSource::Fitted => {
                "fitted: the recording's level over what the twin draws at the load"
            }
        };
        let _ = writeln!(
            s,
            "  current scale     {:.4} recording units per A ({scale})",
            f.current_scale
        );
        let load = match f.load_source {
            LoadSource::Stated => "stated",
            LoadSource::FromCurrent => "from the current level on the equivalent circuit",
            LoadSource::HeldUnloaded => {
                "held unloaded: with the scale unknown the currents cannot tell the load"
            }
        };
        let _ = writeln!(s, "  load              {load}");
        let g = self.sensor.gain.map(|g| g / f.current_scale);
        let _ = writeln!(
            s,
            "  sensor gains      {:.3} / {:.3} / {:.3} (a / b / c, mean 1; from the zero sequence the line currents of a three-wire motor cannot have)",
            g[0], g[1], g[2]
        );
        let _ = writeln!(
            s,
            "  magnetising       {:.4} H{}",
            self.motor.magnetizing_h,
            if f.magnetizing_refitted {
                " (refitted: the motor draws less than the nameplate's no-load current)"
            } else {
                " (nameplate)"
            }
        );
    }

    /// The report's second part: the negative sequence and how it moves, the interference,
    /// the harmonics, the residual gate and the misfit.
    fn write_sequences(&self, s: &mut String) {
        let f = &self.fit;
        let pct = |x: f64| 100.0 * x;
        let deg = |x: f64| x.to_degrees();
        let _ = writeln!(
            s,
            "  own I-/I+         {:.2} % measured, {:.2} % in the twin; as one equivalent supply unbalance {:.2} % at {:.0} deg (winding asymmetry and mains unbalance give the same I- at one load point: one combined term)",
            pct(f.measured_negative_sequence),
            pct(f.fitted_negative_sequence),
            pct(f.common_unbalance[0]),
            deg(f.common_unbalance[1])
        );
        let _ = writeln!(
            s,
            "  between logs      I-/I+ moves by {:.2} % of I+ (RMS), the unbalance by {:.2} %: the floor a fault must rise above",
            pct(f.negative_sequence_spread),
            pct(f.unbalance_spread)
        );
        let _ = writeln!(
            s,
            "  interference      {:.1} % of the fundamental (RMS*sqrt2) left after it: harmonics, lines, noise, recorded with the fundamental's phase and added to the twin's training runs",
            pct(f.interference_rel)
        );
        let _ = writeln!(
            s,
            "  supply harmonics  {} (the twin's, for its own runs; training uses the recorded ones)",
            if self.harmonics.is_empty() {
                "none above 0.1 %".to_string()
            } else {
                self.harmonics
                    .iter()
                    .map(|h| format!("{}: {:.1} % of V", h.order, pct(h.fraction)))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        );
        let _ = writeln!(
            s,
            "  residual gate     windows whose fit residual exceeds {:.1} % of the fundamental (the phase's own or the mean, the larger) are cannot tell (healthy logs up to {:.1} %)",
            pct(self.max_residual_rel.unwrap_or(f64::NAN)),
            pct(f.max_window_residual_rel)
        );
        let _ = writeln!(
            s,
            "  phasor misfit     {:.2} % of the current (RMS over logs and phases)",
            pct(f.residual_rel)
        );
    }

    /// The report's table: per log what it read and how the twin fits it.
    fn write_logs(&self, s: &mut String) {
        let f = &self.fit;
        let pct = |x: f64| 100.0 * x;
        let deg = |x: f64| x.to_degrees();
        let _ = writeln!(
            s,
            "  log  windows  supply Hz  level(peak)  load N.m  I-/I+ %  (windows +-)  unbalance %  zero left %  misfit %  residual %"
        );
        for (i, l) in f.logs.iter().enumerate() {
            let _ = writeln!(
                s,
                "  {i:>3}  {:>7}  {:>9.3}  {:>11.3}  {:>8.3}  {:>7.2}  {:>12.2}  {:>6.2}@{:>4.0}  {:>11.2}  {:>8.2}  {:>10.1}",
                l.windows,
                l.supply_hz,
                l.current_peak,
                l.load_torque_nm,
                pct(l.negative_sequence),
                pct(l.negative_sequence_window_spread),
                pct(l.unbalance[0]),
                deg(l.unbalance[1]),
                pct(l.zero_sequence_left),
                pct(l.phasor_residual_rel),
                pct(l.max_window_residual_rel)
            );
        }
    }

    /// The report's last part: the healthy baseline, the logs held out, the decision and
    /// the warnings.
    fn write_baseline_and_decision(&self, s: &mut String) {
        let f = &self.fit;
        let _ = writeln!(
            s,
            "  baseline (healthy windows): feature  mean  std over windows  std between logs"
        );
        for b in &self.baseline.features {
            let _ = writeln!(
                s,
                "    {:<14} {:>10.5} {:>10.5} {:>10.5}",
                b.name, b.mean, b.std, b.std_between_logs
            );
        }
        if f.held_out.is_empty() {
            let _ = writeln!(s, "  held out          none (one log)");
        } else {
            for h in &f.held_out {
                let _ = writeln!(
                    s,
                    "  held out log {}    calibrated and trained on the others: {} of {} windows read fault, largest fault probability {:.3}, {}",
                    h.log,
                    h.fault_windows,
                    h.decided,
                    h.max_fault_probability,
                    if h.flagged { "FLAGGED (a false alarm)" } else { "healthy" }
                );
            }
        }
        if let Some(t) = self.fault_probability {
            let _ = writeln!(
                s,
                "  decision          a window reads fault at a fault probability of {t:.3} or more"
            );
        }
        for w in &f.warnings {
            let _ = writeln!(s, "  warning: {w}");
        }
    }
}
