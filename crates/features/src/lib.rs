//! # motordiag-features
//!
//! Features of three-phase motor currents for stator inter-turn fault diagnosis, after
//! *A New Digital Twin-Based Fault Diagnosis Approach Using Parameter Estimation and
//! Information Entropy* (equation numbers below are the paper's). The crate works on plain
//! slices of samples and a sample rate; it knows nothing of the twin, of logs or of files.
//! The one model of a motor it holds is the equivalent circuit that the voltage features need
//! ([`NegativeSequenceCircuit`]: plain numbers the caller hands in, from a twin's parameters
//! or a model file), because the residual `ΔI₋ = I₋ − Y₋ V₋` (`docs/design.md` §9) is a feature
//! only with the circuit's `Y₋`.
//!
//! ## Park's vector (eq. 1–3)
//!
//! I_d = √(2/3)·i_a − i_b/√6 − i_c/√6, I_q = (i_b − i_c)/√2, modulus I_M = √(I_d² + I_q²).
//! As a complex number I_d + jI_q = √(2/3)(i_a + α i_b + α² i_c), α = e^{j2π/3}. A balanced
//! set of amplitude i_M gives a circle of radius √(3/2)·i_M (eq. 2). Add a negative-sequence
//! component I2 to the positive-sequence I1 and the vector becomes
//! √(3/2)(I1 e^{jωt} + I2 e^{−j(ωt+ψ)}), whose modulus
//! √(3/2)·√(I1² + I2² + 2 I1 I2 cos(2ωt + ψ)) ripples at twice the supply frequency between
//! √(3/2)(I1 − I2) and √(3/2)(I1 + I2): peak to peak exactly √6·I2, and a 2f component of
//! amplitude √(3/2)·I2 (1 + O((I2/I1)²)). That ripple is what a stator fault (or a supply
//! unbalance) leaves in the modulus.
//!
//! ## Supply frequency (eq. 6–9)
//!
//! f̂ maximises J(ω) = (1/3) Σ_k x_kᵀ P(ω) x_k, where P(ω) projects a phase's samples onto
//! span{cos ωn, sin ωn} (the paper's G(ω) = [g, g*]) or, by default, onto
//! span{1, cos ωn, sin ωn}, which also fits a sensor offset. Each evaluation is closed form:
//! the sums Σx cos ωn, Σx sin ωn in one pass, and the basis' Gram matrix from geometric
//! series (see `sinefit`); without the offset it equals
//! [2N|X|² − 2 Re(D* X²)] / (N² − |D|²) (`docs/design.md` §3.2). Maximising J is least squares, hence the maximum
//! likelihood estimate in white noise, which attains the Cramér–Rao bound
//! var(f̂) ≥ 12 Fs² / ((2π)² η N (N² − 1)), η = Σ_k A_k² / (2σ²), at moderate SNR.
//!
//! [`FreqMethod::Grid`] evaluates J on a dense grid (the paper's "simple search", kept as
//! the reference). [`FreqMethod::Fast`] takes the bin of the range with the most power of
//! the phases' Park vector at ±f (plus their zero sequence's, when it holds any: together
//! twice Σ_k |FFT(x_k)|²), refines it with Candan's bias-corrected Jacobsen interpolator
//! δ = tan(π/N)/(π/N)·Re[(X₋ − X₊)/(2X₀ − X₋ − X₊)], then takes safeguarded Newton steps
//! on the exact J. The same fit gives every phase's amplitude, phase angle and offset.
//! A window must span at least [`MIN_PERIODS`] periods of the lowest searched frequency.
//! When the maximum of J lies on or beyond an end of the range (f̂ within one coarse bin of
//! `min_hz`/`max_hz` with J still rising outward) the estimate says so
//! ([`SupplyEstimate::range_edge`]): a 60.03 Hz supply searched up to 60 Hz reads 60.000 Hz.
//!
//! ## Harmonics and sequence phasors (docs/design.md §7)
//!
//! A real supply adds 5th, 7th, 11th and 13th harmonics of up to ~20 % of the fundamental.
//! At f̂ each phase is also fitted jointly with its harmonics h·f̂ ([`HarmonicOrders`],
//! default 2..=15 below Nyquist less two bins): exact least squares with the Gram matrix of
//! {1, cos hωn, sin hωn} in closed form ([`fit_harmonics`], [`HarmonicFit`]); the residual
//! after fundamental and harmonics is [`PhaseFit::harmonic_residual_rms`]. The same fit gives
//! the fundamental phasors and their zero, positive and negative sequence with standard
//! errors from the residual variance, σ̂² M⁻¹ propagated linearly ([`sequence_phasors`],
//! [`SequencePhasors`]).
//!
//! ## Auto mutual information (eq. 4)
//!
//! The modulus is binned once into B equal bins (edges from the window's min/max, or fixed);
//! for each lag τ a joint histogram of (b\[n\], b\[n+τ\]) over the N − τ pairs gives
//! I(τ) = Σ p_ij ln(p_ij / (p_i p_j)) in nats with the pairs' own marginals. At τ = 0 this
//! is the entropy of the binned series; for independent samples it is not zero but about
//! (B − 1)²/(2N), the estimator's bias.
//!
//! ## Fault region (eq. 10) and summary features
//!
//! The modulus repeats after one ripple period, L = Fs/(2f̂) lags, where the AMI peaks again;
//! the paper's features are the AMI at L ± 50 lags ([`FaultWindow`] documents the rule at
//! low sample rates). For comparison the crate also gives the ripple relative to the mean,
//! the 2f̂ component of the modulus fitted coherently with its standard error
//! ([`fit_tone`]), the negative-to-positive sequence ratio of the fitted phasors, and the
//! per-phase RMS imbalance; [`FeatureSet`] names and orders them as flat vectors.
//!
//! ## Example
//!
//! ```
//! use motordiag_features::{park_modulus, estimate_supply, FreqConfig, FeatureConfig,
//!     FeatureExtractor, FeatureSet};
//! use std::f64::consts::PI;
//!
//! let (fs, f, amp) = (10_000.0, 43.7, 2.0);
//! let phase = |k: f64| -> Vec<f64> {
//!     (0..10_000).map(|n| amp * (2.0 * PI * f * n as f64 / fs - k * 2.0 * PI / 3.0).cos()).collect()
//! };
//! let (ia, ib, ic) = (phase(0.0), phase(1.0), phase(2.0));
//!
//! // A balanced set: the modulus is the constant √(3/2)·amp.
//! let m = park_modulus(&ia, &ib, &ic)?;
//! assert!(m.iter().all(|v| (v - 1.5f64.sqrt() * amp).abs() < 1e-9));
//!
//! let est = estimate_supply([&ia, &ib, &ic], fs, &FreqConfig::default())?;
//! assert!((est.frequency_hz - f).abs() < 1e-6);
//! assert!((est.phases[1].amplitude - amp).abs() < 1e-6);
//!
//! // One feature record per 1 s window; the paper's 101 AMI values as a flat vector.
//! let fx = FeatureExtractor::new(&FeatureConfig::default(), fs)?;
//! let w = fx.windows([&ia, &ib, &ic])?;
//! assert_eq!(w.len(), 1);
//! assert_eq!(w[0].vector(FeatureSet::Ami).len(), 101);
//! assert_eq!(fx.names(FeatureSet::Physics)[0], "ripple_pp_rel");
//! # Ok::<(), motordiag_features::FeatureError>(())
//! ```

mod ami;
mod error;
mod extract;
mod freq;
mod harmonics;
mod park;
mod sinefit;
mod stats;
mod stream;
mod summary;
mod sums;
mod voltage;

pub use ami::{ami, AmiConfig, BinEdges, Binned, MAX_BINS};
pub use error::{check_phases, readable, trim_float, FeatureError, Result};
pub use extract::{
    extract_window, extract_windows, AmiWindow, FaultWindow, FeatureConfig, FeatureExtractor,
    FeatureSet, Span, WindowConfig, WindowFeatures,
};
pub use freq::{
    estimate_supply, FreqConfig, FreqMethod, FrequencyEstimator, PhaseFit, RangeEdge,
    SupplyEstimate, MIN_PERIODS,
};
pub use harmonics::{
    fit_harmonics, sequence_phasors, HarmonicFit, HarmonicOrders, PhaseHarmonics, Phasor,
    SequencePhasors, MAX_HARMONIC_ORDER,
};
pub use park::{park, park_modulus, Park};
pub use stats::{mean_se, MeanSe};
pub use stream::{StreamWindow, WindowIssue, WindowStream};
pub use summary::{
    fit_tone, rms_imbalance, sequence_components, ModulusStats, SequenceComponents, ToneFit,
};
pub use voltage::{
    voltage_features, NegativeSequenceCircuit, SpeedRipple, UnbalanceAverage, VoltageFeatures,
    VOLTAGE_FEATURES,
};
