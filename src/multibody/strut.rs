//! Force elements along the struts (the cylinders) and a plain spring-damper.
//!
//! A strut acts between its cylinder top (on the chassis) and cylinder bottom (on the lower
//! arm); the mechanics give its length and length rate and take back one force along it.
//! Its generalized force on the corner's lower-arm angle `a` is `F dl/da` (virtual power:
//! `F l_dot = F (dl/da) a_dot`), so the strut's work rate is exactly `F l_dot`.

/// A set of force elements acting along the struts, in corner order FL, FR, RL, RR. May carry
/// states that are integrated together with the mechanics (the hydraulic circuits' gas
/// volumes).
pub trait StrutForces {
    /// Number of struts (the vehicle needs 4).
    fn struts(&self) -> usize;
    /// Number of states this element set integrates.
    fn states(&self) -> usize;
    /// Write the initial states into `y` (length [`StrutForces::states`]).
    fn initial_states(&self, y: &mut [f64]);
    /// The typical size of each state in its own unit (positive), written to `scales`
    /// (length [`StrutForces::states`]): an adaptive integrator's absolute tolerance is
    /// `atol * scale` ([`crate::multibody::integrate`]). Default: 1 for every state.
    fn state_scales(&self, scales: &mut [f64]) {
        scales.fill(1.0);
    }
    /// Strut lengths (m) and length rates (m/s), states y: write the force along each strut
    /// (N, positive pushes the two ends apart) and dy/dt.
    fn evaluate(
        &mut self,
        t: f64,
        length: &[f64],
        rate: &[f64],
        y: &[f64],
        force: &mut [f64],
        dy: &mut [f64],
    ) -> Result<(), String>;
}

/// Linear spring with a free length and a linear viscous damper per strut.
///
/// `F_i = k_i (l0_i - l_i) - c_i l_dot_i` (N; positive pushes the ends apart, so a spring
/// compressed below its free length pushes). Parameters: `stiffness` k (N/m), `free_length`
/// l0 (m), `damping` c (N s/m). No states. Potential energy `sum 1/2 k (l0 - l)^2`.
#[derive(Clone, Debug, PartialEq)]
pub struct SpringDamper {
    /// Spring stiffness per strut, N/m.
    pub stiffness: Vec<f64>,
    /// Free length per strut, m.
    pub free_length: Vec<f64>,
    /// Damping coefficient per strut, N s/m.
    pub damping: Vec<f64>,
}

impl SpringDamper {
    /// Springs preloaded to push `force[i]` (N) at length `length[i]` (m):
    /// free length `l0 = l + F/k`.
    pub fn with_preload(stiffness: &[f64], damping: &[f64], length: &[f64], force: &[f64]) -> SpringDamper {
        SpringDamper {
            stiffness: stiffness.to_vec(),
            damping: damping.to_vec(),
            free_length: length.iter().zip(force).zip(stiffness).map(|((l, f), k)| l + f / k).collect(),
        }
    }

    /// Spring potential energy at the given lengths, J.
    pub fn potential_energy(&self, length: &[f64]) -> f64 {
        length
            .iter()
            .zip(&self.free_length)
            .zip(&self.stiffness)
            .map(|((l, l0), k)| 0.5 * k * (l0 - l) * (l0 - l))
            .sum()
    }
}

impl StrutForces for SpringDamper {
    fn struts(&self) -> usize {
        self.stiffness.len().min(self.free_length.len()).min(self.damping.len())
    }
    fn states(&self) -> usize {
        0
    }
    fn initial_states(&self, _y: &mut [f64]) {}
    fn evaluate(
        &mut self,
        _t: f64,
        length: &[f64],
        rate: &[f64],
        _y: &[f64],
        force: &mut [f64],
        _dy: &mut [f64],
    ) -> Result<(), String> {
        for i in 0..force.len() {
            force[i] = self.stiffness[i] * (self.free_length[i] - length[i]) - self.damping[i] * rate[i];
        }
        Ok(())
    }
}
