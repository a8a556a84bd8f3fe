//! Vertical point-contact tyre.
//!
//! The contact point is the road point under the wheel centre `P`: deflection
//! `delta = R - (P_z - h(P_x, P_y))`, rate `delta_dot = h_dot - P_z_dot` with `h_dot` the
//! road height's rate along the wheel's horizontal path. Force on the wheel centre, vertical:
//! ```text
//! F = max(0, k delta + c s(delta) delta_dot)   for delta > 0,   F = 0 otherwise,
//! s(delta) = min(1, delta / delta_s)
//! ```
//! so the force is continuous at touchdown and never pulls: the wheel can leave the road
//! (the truck flies after the ramp). The damping ramp `s` keeps the damping term from
//! jumping to `c delta_dot` at first contact.
//!
//! Parameters: `radius` R (m, default 0.64, table 3.1), `stiffness` k (N/m, default 600e3,
//! section 6.1), `damping` c (N s/m, default 2000: small), `damping_ramp` delta_s (m, default
//! 0.005).
//!
//! Assumptions: no lateral or longitudinal force (so the vehicle's lateral and yaw motions
//! have no restoring force and are held); no camber effect on the contact point; the
//! wheel's spin is not modelled (no drive or brake torque at constant speed).

/// Tyre parameters (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct Tyre {
    /// Unloaded radius, m.
    pub radius: f64,
    /// Vertical stiffness, N/m.
    pub stiffness: f64,
    /// Vertical damping, N s/m.
    pub damping: f64,
    /// Deflection over which the damping fades in from first contact, m.
    pub damping_ramp: f64,
}

impl Default for Tyre {
    fn default() -> Self {
        Tyre { radius: 0.64, stiffness: 600e3, damping: 2000.0, damping_ramp: 0.005 }
    }
}

impl Tyre {
    /// Force (N, >= 0) for deflection `delta` (m) and its rate (m/s).
    pub fn force(&self, delta: f64, delta_dot: f64) -> f64 {
        if delta <= 0.0 {
            return 0.0;
        }
        let s = if self.damping_ramp > 0.0 { (delta / self.damping_ramp).min(1.0) } else { 1.0 };
        (self.stiffness * delta + self.damping * s * delta_dot).max(0.0)
    }
    /// Energy stored in the tyre spring, J.
    pub fn energy(&self, delta: f64) -> f64 {
        let d = delta.max(0.0);
        0.5 * self.stiffness * d * d
    }
}
