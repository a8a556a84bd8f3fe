//! The ISO 8608 random road against its closed forms: the spectrum of the class (periodogram
//! of the sampled road, band by band), the band variance, the left-right coherence model, the
//! interpolation error, and the ensemble over seeds.

use hydronet::road::iso8608::{Iso8608Spec, N0};
use hydronet::road::{Iso8608, Road, RoadClass};
use std::f64::consts::PI;

/// The test's own closed forms (not the library's), for class C with w = 2.
const GD_C: f64 = 256e-6;
fn gd(n: f64) -> f64 {
    GD_C * (n / 0.1).powi(-2)
}
fn gd_integral(a: f64, b: f64) -> f64 {
    GD_C * 0.01 * (1.0 / a - 1.0 / b)
}

/// Samples of a track through `Road::height` at `x_j = j dx`, `j < m` (one period).
fn track(r: &Iso8608, y: f64) -> Vec<f64> {
    let m = (r.length() / r.dx()).round() as usize;
    (0..m).map(|j| r.height(j as f64 * r.dx(), y)).collect()
}

/// Complex DFT coefficient of `z` at `k` cycles per record, scaled so that a cosine of
/// amplitude `a` gives modulus `a`.
fn dft(z: &[f64], k: usize) -> (f64, f64) {
    let m = z.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (j, v) in z.iter().enumerate() {
        let t = 2.0 * PI * (k as f64) * (j as f64) / m;
        re += v * t.cos();
        im -= v * t.sin();
    }
    (2.0 * re / m, 2.0 * im / m)
}

#[test]
fn class_values_are_the_iso_8608_geometric_means() {
    let expect = [16.0, 64.0, 256.0, 1024.0, 4096.0, 16384.0, 65536.0, 262144.0];
    for (c, e) in RoadClass::ALL.iter().zip(expect) {
        assert!((c.gd_n0() - e * 1e-6).abs() < 1e-18, "{c:?}");
    }
    assert_eq!(RoadClass::parse("c"), Some(RoadClass::C));
    assert_eq!(RoadClass::parse("Z"), None);
    assert_eq!(N0, 0.1);
}

#[test]
fn periodogram_matches_the_class_spectrum_band_by_band() {
    // 200 m is longer than the longest wave (1/0.011 = 91 m), so the period is the road
    let r = Iso8608::new(Iso8608Spec::class(RoadClass::C, 7)).unwrap();
    let p = r.length();
    assert_eq!(r.spec().period(), p);
    let z = track(&r, 1.05);
    // the amplitudes are deterministic (each harmonic carries its bin's variance), so the
    // periodogram of every realization equals the closed form; the tolerance is numerical
    let bins = |n: f64| (n * p).round() as usize;
    let mut checked = 0;
    // bands of about an octave, with edges on bin edges so that the comparison is exact
    let mut k1 = bins(0.011);
    while k1 <= bins(2.83) {
        let k2 = (2 * k1).min(bins(2.83));
        let measured: f64 = (k1..=k2)
            .map(|k| {
                let (a, b) = dft(&z, k);
                (a * a + b * b) / 2.0
            })
            .sum();
        let lo = ((k1 as f64 - 0.5) / p).max(0.011);
        let hi = ((k2 as f64 + 0.5) / p).min(2.83);
        let expected = gd_integral(lo, hi);
        // linear interpolation does not enter: the samples are at grid points
        assert!((measured / expected - 1.0).abs() < 1e-6, "band {lo:.4}-{hi:.4} /m: {measured:e} vs {expected:e}");
        checked += 1;
        k1 = k2 + 1;
    }
    assert!(checked >= 8, "{checked} bands");
    // the spectrum's level at n0 is the class's: the bin at 0.1 cycles/m holds Gd(0.1) dn
    let k = bins(0.1);
    let (a, b) = dft(&z, k);
    let g_est = (a * a + b * b) / 2.0 * p;
    assert!((g_est / gd(0.1) - 1.0).abs() < 1e-3, "Gd(0.1) = {g_est:e} m^3, class C 256e-6");
    // and nothing outside the band
    for k in [1, bins(0.011) - 1, bins(2.83) + 2, bins(5.0)] {
        let (a, b) = dft(&z, k);
        assert!(a.hypot(b) < 1e-9, "bin {k}: {}", a.hypot(b));
    }
}

#[test]
fn elevation_variance_is_the_band_integral() {
    for seed in [1, 2, 3] {
        let r = Iso8608::new(Iso8608Spec::class(RoadClass::C, seed)).unwrap();
        for y in [1.0, -1.0] {
            let z = track(&r, y);
            let mean = z.iter().sum::<f64>() / z.len() as f64;
            let var = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
            let expected = gd_integral(0.011, 2.83);
            assert!(mean.abs() < 1e-9, "mean {mean}");
            assert!((var / expected - 1.0).abs() < 1e-6, "seed {seed}: {var:e} vs {expected:e} m^2");
            // class C: 15.2 mm rms
            assert!((var.sqrt() - 0.01522).abs() < 1e-4, "{}", var.sqrt());
        }
        assert!((r.spec().band_variance() / gd_integral(0.011, 2.83) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn left_right_correlation_follows_the_coherence_model() {
    let spec = Iso8608Spec::class(RoadClass::C, 11);
    let r = Iso8608::new(spec.clone()).unwrap();
    let p = r.length();
    let (zl, zr) = (track(&r, 1.05), track(&r, -1.05));
    // the model: gamma(n) = exp(-a n B), a = 1, B = 2.10 m; rho = sum a_k^2 gamma_k / sum a_k^2
    let a = 1.0; // coherence_decay
    let gamma = |n: f64| (-a * n * 2.10).exp();
    let (mut num, mut den) = (0.0, 0.0);
    let k_lo = (0.011 * p).round() as usize;
    let k_hi = (2.83 * p).round() as usize;
    for k in k_lo..=k_hi {
        let n = k as f64 / p;
        let (a, b) = (((k as f64 - 0.5) / p).max(0.011), ((k as f64 + 0.5) / p).min(2.83));
        if b <= a {
            continue;
        }
        let v = gd_integral(a, b);
        num += v * gamma(n);
        den += v;
    }
    let rho_model = num / den;
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let rho = dot(&zl, &zr) / (dot(&zl, &zl) * dot(&zr, &zr)).sqrt();
    assert!((rho - rho_model).abs() < 1e-6, "rho {rho} vs model {rho_model}");
    assert!(rho > 0.5 && rho < 0.99, "long waves shared, short ones not: rho = {rho}");
    // the co-spectrum of each bin is gamma(n) Gd(n): check a long, a middle and a short wave
    for n in [0.02, 0.2, 1.0] {
        let k = (n * p).round() as usize;
        let (lr, li) = dft(&zl, k);
        let (rr, ri) = dft(&zr, k);
        let co = (lr * rr + li * ri) / 2.0;
        let auto = (lr * lr + li * li) / 2.0;
        assert!((co / auto - gamma(k as f64 / p)).abs() < 1e-6, "n = {n}: {} vs {}", co / auto, gamma(k as f64 / p));
    }
    // limits: no decay gives identical tracks, a steep one uncorrelated tracks
    let same = Iso8608::new(Iso8608Spec { coherence_decay: 0.0, ..spec.clone() }).unwrap();
    assert_eq!(track(&same, 1.0), track(&same, -1.0));
    let apart = Iso8608::new(Iso8608Spec { coherence_decay: 1e3, ..spec }).unwrap();
    let (al, ar) = (track(&apart, 1.0), track(&apart, -1.0));
    assert!((dot(&al, &ar) / dot(&al, &al)).abs() < 1e-6);
}

#[test]
fn interpolation_between_grid_points_is_close_to_the_harmonic_sum() {
    let r = Iso8608::new(Iso8608Spec::class(RoadClass::C, 3)).unwrap();
    let exact =
        |x: f64| r.harmonics().iter().map(|h| h.amplitude * (2.0 * PI * h.n * x + h.phase_left).cos()).sum::<f64>();
    // at grid points the samples are the sum (the phasor recurrence does not drift)
    let mut worst: f64 = 0.0;
    for j in (0..4000).step_by(97) {
        let x = j as f64 * r.dx();
        worst = worst.max((r.height(x, 1.0) - exact(x)).abs());
    }
    assert!(worst < 1e-12, "grid-point error {worst:e} m");
    // midway between grid points linear interpolation is within (dx^2/8) |z''|: about 0.35 %
    // of the elevation rms for class C at 5 cm; require under 1 %
    let (mut e2, mut z2) = (0.0, 0.0);
    for j in 0..2000 {
        let x = (2 * j) as f64 * r.dx() + 0.5 * r.dx();
        let ex = exact(x);
        e2 += (r.height(x, 1.0) - ex).powi(2);
        z2 += ex * ex;
    }
    let rel = (e2 / z2).sqrt();
    assert!(rel < 0.01, "interpolation error {rel}");
    assert!(rel > 1e-5, "an interpolation error of {rel} is suspiciously small");
}

#[test]
fn over_many_seeds_a_point_has_mean_zero_and_the_band_variance() {
    // An ensemble statistic, so a statistical tolerance: n = 1000 seeds. For a Gaussian the
    // sample variance has relative standard deviation sqrt(2/(n-1)) = 4.5 %; the elevation here
    // is lighter-tailed than Gaussian (a few random-phase cosines dominate), which makes that
    // bound conservative. Tolerances are 4 standard deviations.
    let n = 1000;
    let base = Iso8608Spec { length: 100.0, step: 0.08, ..Iso8608Spec::class(RoadClass::C, 0) };
    let x0 = 37.3;
    let (mut hl, mut hr) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for seed in 0..n as u64 {
        let r = Iso8608::new(Iso8608Spec { seed, ..base.clone() }).unwrap();
        hl.push(r.height(x0, 1.0));
        hr.push(r.height(x0, -1.0));
    }
    let sigma2 = gd_integral(0.011, 2.83);
    let mean = hl.iter().sum::<f64>() / n as f64;
    let var = hl.iter().map(|h| (h - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    assert!(mean.abs() < 4.0 * (sigma2 / n as f64).sqrt(), "mean {mean} m");
    assert!((var / sigma2 - 1.0).abs() < 4.0 * (2.0 / (n - 1) as f64).sqrt(), "variance {var:e} vs {sigma2:e}");
    // successive seeds give independent roads
    let c: f64 = hl.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (n - 1) as f64 / sigma2;
    assert!(c.abs() < 4.0 / (n as f64).sqrt(), "seed-to-seed correlation {c}");
    // the ensemble left-right correlation at a point is the model's rho
    let r0 = Iso8608::new(base.clone()).unwrap();
    let rho_model: f64 = r0.harmonics().iter().map(|h| h.amplitude.powi(2) * base.coherence(h.n)).sum::<f64>()
        / r0.harmonics().iter().map(|h| h.amplitude.powi(2)).sum::<f64>();
    let rho = hl.iter().zip(&hr).map(|(a, b)| a * b).sum::<f64>()
        / (hl.iter().map(|a| a * a).sum::<f64>() * hr.iter().map(|b| b * b).sum::<f64>()).sqrt();
    // standard error of a correlation coefficient: (1 - rho^2) / sqrt(n)
    assert!(
        (rho - rho_model).abs() < 4.0 * (1.0 - rho_model * rho_model) / (n as f64).sqrt(),
        "rho {rho} vs {rho_model}"
    );
}

#[test]
fn bad_spectra_are_errors_not_panics() {
    let ok = Iso8608Spec::class(RoadClass::C, 1);
    for bad in [
        Iso8608Spec { n_max: 0.01, ..ok.clone() },
        Iso8608Spec { step: 0.5, ..ok.clone() },
        Iso8608Spec { length: 1e7, ..ok.clone() },
        Iso8608Spec { gd_n0: f64::NAN, ..ok.clone() },
        Iso8608Spec { length: -1.0, ..ok.clone() },
    ] {
        assert!(Iso8608::new(bad.clone()).is_err(), "{bad:?}");
    }
    // a short road still holds the long waves (the period is 1/n_min)
    let short = Iso8608::new(Iso8608Spec { length: 20.0, ..ok }).unwrap();
    assert!((short.spec().period() - 1.0 / 0.011).abs() < 1e-9);
    assert!(short.harmonics()[0].n < 0.02);
}
