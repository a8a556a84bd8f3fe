//! Deterministic sensor noise for synthetic recordings (the diagnosis proof suites): the
//! same seed gives the same samples on every machine, so regenerated recordings are
//! byte-identical.

/// Standard normal samples from splitmix64 and the Box-Muller transform.
pub struct Noise(pub u64);

impl Noise {
    /// A uniform sample in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// A standard normal sample.
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn moments_of_the_normal_samples() {
        let mut n = super::Noise(42);
        let x: Vec<f64> = (0..200_000).map(|_| n.normal()).collect();
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / x.len() as f64;
        // 4 standard errors
        assert!(mean.abs() < 4.0 / (x.len() as f64).sqrt(), "{mean}");
        assert!((var - 1.0).abs() < 4.0 * (2.0 / x.len() as f64).sqrt(), "{var}");
    }
}
