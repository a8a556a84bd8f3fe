//! Random roads of ISO 8608 classes A to H with correlated left and right wheel tracks.
//!
//! **Owns:** the spectral model of a random road, its synthesis and the sampled tracks.
//! **Must not:** know the vehicle.
//!
//! # Spectrum (ISO 8608)
//! One-sided displacement power spectral density in spatial frequency `n` (cycles/m):
//!
//! ```text
//! Gd(n) = Gd(n0) (n / n0)^-w,     n0 = 0.1 cycles/m,  w = 2 (waviness)
//! ```
//!
//! with `Gd(n0)` the geometric mean of the class (ISO 8608 table, in 1e-6 m^3 = cm^3):
//! A 16, B 64, C 256, D 1024, E 4096, F 16384, G 65536, H 262144. The road holds the band
//! `n_min <= n <= n_max` (default 0.011 to 2.83 cycles/m, wavelengths 91 m to 0.35 m), whose
//! elevation variance is, for `w = 2`,
//! `sigma^2 = Gd(n0) n0^2 (1/n_min - 1/n_max)` (class C: 15.2 mm rms).
//!
//! # Synthesis (harmonic superposition)
//! The road is periodic with period `P = max(length, 1/n_min)`; its harmonics sit at
//! `n_k = k / P`. Harmonic `k` carries exactly the variance of its frequency bin,
//! `a_k^2 / 2 = integral of Gd over [n_k - 1/(2P), n_k + 1/(2P)]` clipped to the band, so the
//! band variance above holds for *every* realization, not only on average; the seed chooses
//! the phases `phi_k`, uniform on `[0, 2 pi)`. Deterministic amplitudes with random phases is
//! the usual choice for vehicle-simulation roads (an exact periodogram for every seed); the
//! price is that the periodogram does not scatter the way a measured road's does, and that
//! with `Gd ~ n^-2` the few longest waves carry most of the variance (class C over 200 m: the
//! two lowest harmonics about half), so the elevation at a point is less heavy-tailed than a
//! Gaussian's. Over the ensemble of seeds its mean is 0 and its variance the band variance.
//!
//! # Left and right tracks (coherence)
//! `z_left(x) = sum a_k cos(2 pi n_k x + phi_k)` and
//! `z_right(x) = sum a_k cos(2 pi n_k x + phi_k + s_k theta_k)` with `cos theta_k = gamma(n_k)`
//! and a random sign `s_k = +-1`, where the coherence model is the exponential one
//!
//! ```text
//! gamma(n) = exp(-a n B)      B = track_width (2.10 m), a = coherence_decay (default 1)
//! ```
//!
//! Both tracks then have exactly the class's spectrum, and the co-spectrum (real part of the
//! cross-spectral density) is exactly `gamma(n) Gd(n)` in every bin: long waves are shared by
//! both tracks, short ones are independent. The left-right correlation coefficient is
//! `rho = sum a_k^2 gamma(n_k) / sum a_k^2`. `coherence_decay = 0` gives identical tracks. The
//! default `a = 1` is hydronet's assumption (coherence 0.81 at a 10 m wavelength, 0.61 at
//! 4.2 m, 0.12 at 1 m for a 2.10 m track), not a figure of ISO 8608, which treats one track.
//!
//! # Sampling
//! Both tracks are evaluated once, at construction, on a uniform grid (`step`, default
//! 0.05 m, at least 4 points per shortest wavelength) over `[0, length]`, and `height` is a
//! linear interpolation (a few ns). Linear interpolation attenuates the shortest waves between
//! grid points a little (wavelength 0.35 m: amplitude midway between points about 10 % low);
//! they carry under 1 % of the variance. The left track is used for `y >= 0`, the right one
//! for `y < 0`; beyond the ends the road stays at its end heights.
//! The random numbers come from SplitMix64 written out here, so a seed gives the same road on
//! every machine and every version of the dependencies.
//!
//! # Parameters
//! | name | unit | default | meaning |
//! |---|---|---|---|
//! | `class` | A-H | (required unless `gd_n0`) | ISO 8608 class; sets `gd_n0` to the class's geometric mean |
//! | `gd_n0` | cm^3 | - | `Gd(n0)` given directly (m^3 = m^2 per cycle/m), instead of `class` |
//! | `seed` | - | 1 | non-negative integer choosing the phases |
//! | `length` | m | 200 m | road length |
//! | `step` | m | 0.05 m | sampling grid |
//! | `n_min`, `n_max` | 1/m | 0.011, 2.83 | spatial frequency band, cycles per metre |
//! | `waviness` | - | 2 | `w` |
//! | `track_width` | m | 2.10 m | `B`, distance between the wheel tracks |
//! | `coherence_decay` | - | 1 | `a` of the coherence model |

use super::{lerp_uniform, lerp_uniform_slope, Road};
use crate::components::{ParamDefault, ParamError, ParamSpec, Params};
use crate::units::Dim;
use std::f64::consts::PI;

/// Reference spatial frequency of ISO 8608, cycles/m.
pub const N0: f64 = 0.1;

/// Spatial frequency, cycles per metre.
pub const SPATIAL_FREQUENCY: Dim = Dim::new(0, -1, 0, 0, 0);

/// Upper bound on harmonics x grid points evaluated at construction (about 2 s of work).
pub const MAX_WORK: f64 = 2e9;

/// Parameters of a `kind: iso8608` road (see the module doc). `class` and `seed` are read
/// by the road file reader itself (a letter and an integer).
pub static PARAMS: &[ParamSpec] = &[
    ParamSpec::positive(
        "gd_n0",
        Dim::VOLUME,
        "cm^3",
        ParamDefault::Optional,
        "Gd(n0) at n0 = 0.1 cycles/m, instead of `class` (class C: 256 cm^3)",
    ),
    ParamSpec::positive("length", Dim::LENGTH, "m", ParamDefault::Value(200.0), "road length")
        .bounded(f64::MIN_POSITIVE, 1e5),
    ParamSpec::positive("step", Dim::LENGTH, "m", ParamDefault::Value(0.05), "sampling grid of the tracks"),
    ParamSpec::positive(
        "n_min",
        SPATIAL_FREQUENCY,
        "1/m",
        ParamDefault::Value(0.011),
        "lowest spatial frequency, cycles/m",
    ),
    ParamSpec::positive(
        "n_max",
        SPATIAL_FREQUENCY,
        "1/m",
        ParamDefault::Value(2.83),
        "highest spatial frequency, cycles/m",
    ),
    ParamSpec::quantity(
        "waviness",
        Dim::DIMENSIONLESS,
        "-",
        ParamDefault::Value(2.0),
        "waviness w of Gd(n) = Gd(n0) (n/n0)^-w",
    )
    .bounded(0.5, 4.0),
    ParamSpec::positive(
        "track_width",
        Dim::LENGTH,
        "m",
        ParamDefault::Value(2.10),
        "distance B between the wheel tracks (thesis table 3.1: 2.10 m)",
    ),
    ParamSpec::quantity(
        "coherence_decay",
        Dim::DIMENSIONLESS,
        "-",
        ParamDefault::Value(1.0),
        "a of the coherence gamma(n) = exp(-a n B) (0: identical tracks)",
    )
    .bounded(0.0, 1e3),
];

/// An ISO 8608 road class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RoadClass {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl RoadClass {
    /// Every class, A to H.
    pub const ALL: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    /// The class named by a letter (`"C"` or `"c"`).
    pub fn parse(s: &str) -> Option<RoadClass> {
        let s = s.trim();
        RoadClass::ALL.into_iter().find(|c| c.letter().eq_ignore_ascii_case(s))
    }

    /// The class's letter.
    pub fn letter(self) -> &'static str {
        ["A", "B", "C", "D", "E", "F", "G", "H"][self as usize]
    }

    /// Geometric mean of `Gd(n0)` for the class, m^3 (ISO 8608: 16e-6 m^3 for A, times 4 per
    /// class).
    pub fn gd_n0(self) -> f64 {
        16e-6 * 4f64.powi(self as i32)
    }
}

/// The spectral description of a random road, SI.
#[derive(Clone, Debug, PartialEq)]
pub struct Iso8608Spec {
    /// `Gd(n0)`, m^3.
    pub gd_n0: f64,
    /// Waviness `w`.
    pub waviness: f64,
    /// Band, cycles/m.
    pub n_min: f64,
    pub n_max: f64,
    /// Road length, m.
    pub length: f64,
    /// Sampling grid, m.
    pub step: f64,
    /// Track width `B`, m.
    pub track_width: f64,
    /// Coherence decay `a`.
    pub coherence_decay: f64,
    /// Seed of the phases.
    pub seed: u64,
}

impl Iso8608Spec {
    /// A class's road with the module's defaults (200 m, band 0.011-2.83 cycles/m, w = 2).
    pub fn class(class: RoadClass, seed: u64) -> Iso8608Spec {
        Iso8608Spec {
            gd_n0: class.gd_n0(),
            waviness: 2.0,
            n_min: 0.011,
            n_max: 2.83,
            length: 200.0,
            step: 0.05,
            track_width: 2.10,
            coherence_decay: 1.0,
            seed,
        }
    }

    /// `Gd(n)`, m^3.
    pub fn psd(&self, n: f64) -> f64 {
        self.gd_n0 * (n / N0).powf(-self.waviness)
    }

    /// `integral of Gd(n) dn` over `[a, b]`, m^2 (closed form).
    pub fn psd_integral(&self, a: f64, b: f64) -> f64 {
        let w = self.waviness;
        if (w - 1.0).abs() < 1e-12 {
            self.gd_n0 * N0 * (b / a).ln()
        } else {
            self.gd_n0 * N0.powf(w) * (b.powf(1.0 - w) - a.powf(1.0 - w)) / (1.0 - w)
        }
    }

    /// Elevation variance of the band, m^2.
    pub fn band_variance(&self) -> f64 {
        self.psd_integral(self.n_min, self.n_max)
    }

    /// Coherence `gamma(n) = exp(-a n B)` between the tracks.
    pub fn coherence(&self, n: f64) -> f64 {
        (-self.coherence_decay * n * self.track_width).exp()
    }

    /// Period of the synthesized road, m.
    pub fn period(&self) -> f64 {
        self.length.max(1.0 / self.n_min)
    }
}

/// One harmonic of the synthesized road.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Harmonic {
    /// Spatial frequency, cycles/m.
    pub n: f64,
    /// Amplitude, m.
    pub amplitude: f64,
    /// Phase of the left track, rad.
    pub phase_left: f64,
    /// Phase of the right track, rad.
    pub phase_right: f64,
}

/// A sampled ISO 8608 random road with two correlated tracks; see the module doc.
#[derive(Clone, Debug)]
pub struct Iso8608 {
    spec: Iso8608Spec,
    harmonics: Vec<Harmonic>,
    left: Vec<f64>,
    right: Vec<f64>,
    dx: f64,
    inv_dx: f64,
}

/// SplitMix64 (Steele, Lea and Flood 2014): small, fast, and fixed here for reproducibility.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform on [0, 1).
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

fn err(param: &'static str, message: String, help: &str) -> ParamError {
    ParamError { param, message, help: help.into() }
}

impl Iso8608 {
    /// Synthesize and sample the road. Errors on an empty band, a grid too coarse for the
    /// band, or more work than [`MAX_WORK`].
    pub fn new(spec: Iso8608Spec) -> Result<Iso8608, ParamError> {
        let s = &spec;
        let finite = [s.gd_n0, s.waviness, s.n_min, s.n_max, s.length, s.step, s.track_width, s.coherence_decay]
            .iter()
            .all(|v| v.is_finite());
        if !finite
            || s.gd_n0 <= 0.0
            || s.n_min <= 0.0
            || s.length <= 0.0
            || s.step <= 0.0
            || s.track_width <= 0.0
            || s.coherence_decay < 0.0
        {
            return Err(err(
                "length",
                "the random road's parameters must be finite and positive".into(),
                "check gd_n0, n_min, n_max, length, step and track_width",
            ));
        }
        if s.n_max <= s.n_min {
            return Err(err(
                "n_max",
                format!("n_max ({} /m) must be above n_min ({} /m)", s.n_max, s.n_min),
                "give a band with n_min < n_max, e.g. 0.011 to 2.83 1/m",
            ));
        }
        if s.step > 0.25 / s.n_max {
            return Err(err(
                "step",
                format!("a grid of {} m has fewer than 4 points per shortest wavelength ({} m)", s.step, 1.0 / s.n_max),
                &format!("make step at most {} m, or n_max smaller", 0.25 / s.n_max),
            ));
        }
        let period = s.period();
        let dn = 1.0 / period;
        let k_lo = ((s.n_min * period - 0.5).ceil() as i64).max(1) as u64;
        let k_hi = (s.n_max * period + 0.5).floor().max(0.0) as u64;
        let points = (s.length / s.step).ceil() as usize + 1;
        let work = (k_hi.saturating_sub(k_lo) + 1) as f64 * points as f64 * 2.0;
        if work > MAX_WORK {
            return Err(err(
                "length",
                format!("{} harmonics on {} grid points is too much work to sample", k_hi - k_lo + 1, points),
                "use a shorter road, a coarser step or a narrower band",
            ));
        }
        let mut rng = SplitMix64(s.seed ^ 0x6A09_E667_F3BC_C908);
        let mut harmonics = Vec::with_capacity((k_hi + 1).saturating_sub(k_lo) as usize);
        for k in k_lo..=k_hi {
            let n = k as f64 * dn;
            let a = (n - 0.5 * dn).max(s.n_min);
            let b = (n + 0.5 * dn).min(s.n_max);
            if b <= a {
                continue;
            }
            let amplitude = (2.0 * s.psd_integral(a, b)).sqrt();
            let phase_left = 2.0 * PI * rng.next_f64();
            let sign = if rng.next_u64() & 1 == 0 { 1.0 } else { -1.0 };
            let theta = s.coherence(n).clamp(-1.0, 1.0).acos();
            harmonics.push(Harmonic { n, amplitude, phase_left, phase_right: phase_left + sign * theta });
        }
        if harmonics.is_empty() {
            return Err(err(
                "n_max",
                "no harmonic of the road falls in the band".into(),
                "widen the band between n_min and n_max",
            ));
        }
        let dx = s.length / (points - 1).max(1) as f64;
        let mut left = vec![0.0; points];
        let mut right = vec![0.0; points];
        for h in &harmonics {
            add_cosine(&mut left, h.amplitude, 2.0 * PI * h.n * dx, h.phase_left);
            add_cosine(&mut right, h.amplitude, 2.0 * PI * h.n * dx, h.phase_right);
        }
        Ok(Iso8608 { spec, harmonics, left, right, dx, inv_dx: 1.0 / dx })
    }

    /// Build from checked parameters, a class's `Gd(n0)` (or the `gd_n0` parameter) and a seed.
    pub fn from_params(p: &Params, gd_n0: f64, seed: u64) -> Result<Iso8608, ParamError> {
        Iso8608::new(Iso8608Spec {
            gd_n0,
            waviness: p.num("waviness"),
            n_min: p.num("n_min"),
            n_max: p.num("n_max"),
            length: p.num("length"),
            step: p.num("step"),
            track_width: p.num("track_width"),
            coherence_decay: p.num("coherence_decay"),
            seed,
        })
    }

    /// The spectral description.
    pub fn spec(&self) -> &Iso8608Spec {
        &self.spec
    }

    /// The harmonics the road is made of.
    pub fn harmonics(&self) -> &[Harmonic] {
        &self.harmonics
    }

    /// Grid spacing of the samples, m (`length / (points - 1)`, at most `step`).
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// The sampled left and right tracks, m, at `x_j = j dx`.
    pub fn samples(&self) -> (&[f64], &[f64]) {
        (&self.left, &self.right)
    }
}

/// `z[j] += a cos(phase + j delta)` by rotating a unit phasor, re-anchored exactly every
/// 256 points so that rounding does not accumulate.
fn add_cosine(z: &mut [f64], a: f64, delta: f64, phase: f64) {
    let (sd, cd) = delta.sin_cos();
    for (block, chunk) in z.chunks_mut(256).enumerate() {
        let (mut s, mut c) = (phase + (block * 256) as f64 * delta).sin_cos();
        for v in chunk {
            *v += a * c;
            let c2 = c * cd - s * sd;
            s = s * cd + c * sd;
            c = c2;
        }
    }
}

impl Road for Iso8608 {
    #[inline]
    fn height(&self, x: f64, y: f64) -> f64 {
        let track = if y >= 0.0 { &self.left } else { &self.right };
        lerp_uniform(track, self.inv_dx, x)
    }
    fn length(&self) -> f64 {
        self.spec.length
    }
    /// The slope of the sampled interval containing `x`. No breakpoints are reported (the
    /// 5 cm interpolation kinks are small; see the [`crate::road`] module doc).
    fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        let track = if y >= 0.0 { &self.left } else { &self.right };
        (lerp_uniform_slope(track, self.inv_dx, x), 0.0)
    }
}
