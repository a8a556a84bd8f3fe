//! Accumulator gas with heat exchange through its wall: the thermal-time-constant model
//! (Pourmovahed and Otis 1990, "An experimental thermal time-constant correlation for
//! hydraulic accumulators", J. Dyn. Sys. Meas. Control 112), between the isothermal and the
//! adiabatic gas spring.
//!
//! # Equations
//! The gas is ideal, of mass `m` and specific heats `c_v`, `c_p = gamma c_v`, exchanging heat
//! with a wall at the static temperature `T_w = T_s` through a conductance `h A`. The energy
//! equation `m c_v dT/dt = -p dV/dt + h A (T_w - T)` with `p V = m R T` and the thermal time
//! constant `tau = m c_v / (h A)` gives
//! ```text
//! dT/dt = -(gamma - 1) T V'/V + (T_w - T) / tau
//! p     = p_s (V_s / V) (T / T_s)          (ideal gas through the static state)
//! ```
//! The simulation keeps `theta = T / T_s` as the state (it starts at 1, the static state
//! reached by slow, isothermal charging), so no absolute temperature is needed:
//! ```text
//! dtheta/dt = -(gamma - 1) theta V'/V + (1 - theta) / tau,     p = p_s (V_s / V) theta
//! ```
//! Limits: `tau -> 0` holds `theta = 1`, the isothermal `p V = p_s V_s`; `tau -> infinity`
//! gives `theta V^(gamma-1) = const`, the adiabatic `p V^gamma = const`.
//!
//! # Linearised (small strokes)
//! For `V = V_s + dV e^(i w t)` the pressure is `dp = -(p_s / V_s) n*(w) dV` with the complex
//! exponent
//! ```text
//! n*(w) = (1 + i w tau gamma) / (1 + i w tau)
//! ```
//! (`1` at low frequency, `gamma` at high). The gas dissipates per cycle the area of its p-V
//! loop, `W = pi (p_s / V_s) |dV|^2 Im n*`, `Im n* = (gamma - 1) w tau / (1 + (w tau)^2)`,
//! largest at `w tau = 1` ([`loop_area`]).
//!
//! # Parameters (on the accumulator)
//! - `thermal_time_constant` (s, optional): `tau`; absent, the gas is polytropic with
//!   `polytropic_exponent` as before;
//! - `heat_capacity_ratio` (-, default 1.4, nitrogen): `gamma`.
//!
//! Assumptions: ideal gas (Pourmovahed and Otis use the Benedict-Webb-Rubin equation for
//! nitrogen above 100 bar; the ideal gas is the thesis's), one lumped gas temperature, a wall
//! at constant temperature, `tau` constant over the stroke. Static solves use the static state
//! (`theta = 1`).

use crate::model::Accumulator;

/// Gas pressure (Pa) at gas volume `v` (m^3) and temperature ratio `theta = T / T_s`.
#[inline]
pub fn pressure(a: &Accumulator, v: f64, theta: f64) -> f64 {
    a.initial_pressure * a.static_gas_volume() / v * theta
}

/// `dtheta/dt` at gas volume `v`, its rate `dv` (m^3/s) and `theta`, for time constant `tau`.
#[inline]
pub fn temperature_rate(a: &Accumulator, tau: f64, v: f64, dv: f64, theta: f64) -> f64 {
    -(a.heat_capacity_ratio - 1.0) * theta * dv / v + (1.0 - theta) / tau
}

/// The linearised complex exponent `n*(w) = (1 + i w tau gamma) / (1 + i w tau)` as (real,
/// imaginary) parts at angular frequency `w` (rad/s).
pub fn complex_exponent(gamma: f64, tau: f64, w: f64) -> (f64, f64) {
    let x = w * tau;
    let d = 1.0 + x * x;
    ((1.0 + gamma * x * x) / d, (gamma - 1.0) * x / d)
}

/// Area of the p-V loop (J per cycle, the heat the gas gives to the wall) for a sinusoidal gas
/// volume of amplitude `dv` (m^3) at angular frequency `w` about the static state, linearised.
pub fn loop_area(a: &Accumulator, tau: f64, w: f64, dv: f64) -> f64 {
    let (_, im) = complex_exponent(a.heat_capacity_ratio, tau, w);
    std::f64::consts::PI * a.initial_pressure / a.static_gas_volume() * dv * dv * im
}

#[cfg(test)]
mod tests {
    use super::*;

    fn acc() -> Accumulator {
        Accumulator {
            precharge_pressure: 50e5,
            gas_volume: 1e-3,
            polytropic_exponent: 1.4,
            initial_pressure: 100e5,
            thermal_time_constant: Some(1.0),
            heat_capacity_ratio: 1.4,
        }
    }

    #[test]
    fn limits_of_the_complex_exponent_and_the_static_state() {
        let a = acc();
        assert_eq!(pressure(&a, a.static_gas_volume(), 1.0), a.initial_pressure);
        let (re0, im0) = complex_exponent(1.4, 1.0, 1e-9);
        let (re1, im1) = complex_exponent(1.4, 1.0, 1e9);
        assert!((re0 - 1.0).abs() < 1e-12 && im0.abs() < 1e-8);
        assert!((re1 - 1.4).abs() < 1e-12 && im1.abs() < 1e-8);
        // the loss peaks at w tau = 1 with Im n* = (gamma - 1) / 2
        let (_, im) = complex_exponent(1.4, 0.5, 2.0);
        assert!((im - 0.2).abs() < 1e-12);
        // adiabatic compression: theta V^(gamma-1) stays constant along the rate
        let (v, dv, th) = (0.8e-3, -1e-4, 1.1);
        let tau_inf = 1e30;
        let d = temperature_rate(&a, tau_inf, v, dv, th);
        let invariant_rate = d * v.powf(0.4) + th * 0.4 * v.powf(-0.6) * dv;
        assert!(invariant_rate.abs() < 1e-12, "{invariant_rate}");
    }
}
