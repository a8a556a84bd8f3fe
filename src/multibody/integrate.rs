//! Time integration of the vehicle over `[q, qd, strut states, work quadratures]`: fixed-step
//! classic RK4 ([`Simulation::step`], the reference), and an error-controlled embedded
//! Runge-Kutta pair with dense output that steps exactly to the road's breakpoints
//! ([`Simulation::adaptive_step`], [`Tolerance`]).
//!
//! # Adaptive method
//! **Pair.** Bogacki-Shampine 3(2) (the default, [`Pair::BogackiShampine32`]): 4 stages,
//! the last one at the new state (FSAL), so 3 evaluations per accepted step; the 3rd-order
//! solution is propagated and the 2nd-order one gives the error estimate; dense output by
//! the cubic Hermite interpolant of the step's end values and derivatives. Dormand-Prince
//! 5(4) ([`Pair::DormandPrince54`]: 6 evaluations per step, its 4th-order continuous
//! extension from Hairer, Norsett and Wanner, *Solving ODEs I*, II.6, `contd5`) is kept for
//! tight tolerances (the tests' references). Why BS3 by default: the road's jumps are
//! stepped to (below), but tyre lift-off and landing, the tyre damping's fade-in and valve
//! crackings remain kinks (force continuous, derivative not) that fall inside steps. There a
//! high order buys nothing and DP5's error estimate proved unreliable: on the 6 s ramp with
//! the hydraulics its error against a 1e-8 reference was 0.09 % at 1e-3, and at 1e-4
//! anywhere between 0.05 and 0.8 % (of the FL.x and RL.x ranges) from one build to the next
//! (rounding-level changes: a different warm start of the network solves), while BS3's fell
//! steadily, about 10x per decade of tolerance (4.7, 0.67, 0.07, 0.006-0.009, 0.001 % from
//! 1e-2 to 1e-6) and stayed at 0.07 % at 1e-4 for the same number of evaluations
//! (BENCHMARKS.md, "Full vehicle (issue 5)").
//!
//! **Error norm.** The estimate `err_i = h sum_j e_j k_j,i` of each state is divided by
//! `sc_i = atol s_i + rtol max(|y_n,i|, |y_n+1,i|)` and the step is accepted when the
//! largest ratio is at most 1 (max norm: every state meets its own tolerance). `s_i` is the
//! state's scale (a typical excursion, in its unit): chassis heave and fuel slide 0.1 m;
//! roll, pitch and arm angles 0.1 rad; their rates 1 m/s or 1 rad/s; the three work
//! quadratures 1000 J; the struts' states from [`StrutForces::state_scales`] (default 1 in
//! the state's unit). So `atol` is dimensionless: `atol = 1e-4` means 10 um of heave.
//!
//! **Step size.** The PI controller of Hairer's DOPRI5 (`beta = 0.04`, safety 0.9, growth
//! at most 5x and shrinking at most 10x per step, no growth right after a rejection), up to
//! [`Tolerance::max_step`]. A strut evaluation that fails (a network solve that does not
//! converge) rejects the step and retries it 4x shorter, down to [`Tolerance::min_step`].
//!
//! **Limits.** A step the error control wants shorter than [`Tolerance::min_step`] (default
//! 10 ns), 10,000 steps in a row that advance time by less than that on average (steps cut
//! to land on breakpoints included: the truck at 10000 km/h over the ramp once stood still
//! at 7.3 ms this way), or more than [`Tolerance::max_steps`] steps (default a million) end
//! the simulation with an error naming the time and the mechanical state (heave, roll,
//! pitch, arm angles, fuel slide and their rates).
//!
//! **Breakpoints.** Before each step, each wheel's next road breakpoint
//! ([`Road::next_breakpoint`] along its track) is located from the wheel centre's position
//! and velocity; the step is shortened so that the wheel ends it 50 nm short of the
//! breakpoint. A step that carries a wheel past a breakpoint is rejected and retried shorter
//! (the linear prediction is off by the wheel's relative acceleration, microns); one that
//! ends short of it is followed by a small step. When a wheel ends within 0.1 um of its
//! breakpoint, time is advanced by the wheel's few nanoseconds across it with the state held
//! (an error of order `1e-8 s * |dy/dt|`, far below any tolerance), and the next step starts
//! with a fresh evaluation on the far side: the discontinuity never lies inside a step and
//! the left and right limits are never mixed in one step's stages.
//!
//! **Dense output.** [`Simulation::interpolate`] evaluates the pair's interpolant over the
//! last accepted step, so outputs at fixed times do not shorten the steps.

use super::statics::{equilibrium_at_lengths, equilibrium_free, StaticState};
use super::strut::StrutForces;
use super::vehicle::{MechOutputs, Vehicle, VehicleMechanics, FUEL, NQ};
use crate::road::Road;

/// Number of work quadratures at the end of the state: strut work, road work, tyre damping.
pub const WORKS: usize = 3;

/// Energy balance of the mechanics at an instant (J).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// Kinetic energy relative to the frame moving at the cruise speed.
    pub kinetic: f64,
    /// Gravitational potential energy (zero at road level).
    pub gravity: f64,
    /// Tyre springs.
    pub tyre_springs: f64,
    /// Fuel spring.
    pub fuel_spring: f64,
    /// Work done on the vehicle by the struts since the start, `int sum F l_dot dt`.
    pub strut_work: f64,
    /// Work done on the vehicle by the road since the start, `int sum F_tyre h_dot dt`.
    pub road_work: f64,
    /// Energy dissipated by the tyre dampers since the start.
    pub tyre_damping_loss: f64,
}

impl Energy {
    /// `kinetic + gravity + tyre_springs + fuel_spring - strut_work - road_work +
    /// tyre_damping_loss`: constant in time for the exact solution (the cruise control's
    /// work drops out in the moving frame, thesis 3.2's constant speed).
    pub fn balance(&self) -> f64 {
        self.kinetic + self.gravity + self.tyre_springs + self.fuel_spring - self.strut_work - self.road_work
            + self.tyre_damping_loss
    }
}

/// A running vehicle simulation over one road with one set of strut force elements.
///
/// State layout: `y[0..8] = q`, `y[8..16] = qd`, then the struts' states, then the three
/// work quadratures. Nothing is allocated per step.
pub struct Simulation<'r, S: StrutForces> {
    vehicle: Vehicle,
    road: &'r dyn Road,
    struts: S,
    t: f64,
    y: Vec<f64>,
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    out: MechOutputs,
    scratch: MechOutputs,
    out_valid: bool,
    ns: usize,
    /// Adaptive method: tolerances, per-state scales, the new state, the dense-output
    /// coefficients of the last accepted step and the controller's memory.
    tol: Tolerance,
    scales: Vec<f64>,
    ynew: Vec<f64>,
    dense: [Vec<f64>; 5],
    dense_t: f64,
    dense_h: f64,
    h_next: f64,
    err_old: f64,
    stats: AdaptiveStats,
    /// [`AdaptiveStats::attempts`] when the tolerances were last set (the step budget counts
    /// from there).
    attempts_at_set: usize,
    /// Time and [`AdaptiveStats::attempts`] at the start of the current window of
    /// [`STALL_WINDOW`] steps (the progress check).
    window: (f64, usize),
    /// Workspace of [`Simulation::evaluate_at`].
    dk: Vec<f64>,
    at_out: MechOutputs,
}

/// Which embedded Runge-Kutta pair the adaptive method uses (see the module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Pair {
    /// Dormand-Prince 5(4), FSAL, 6 evaluations per step, 4th-order dense output.
    DormandPrince54,
    /// Bogacki-Shampine 3(2), FSAL, 3 evaluations per step, cubic Hermite dense output (the
    /// default).
    #[default]
    BogackiShampine32,
}

/// Tolerances and limits of the adaptive method (see the module doc for the error norm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Relative tolerance, -.
    pub rtol: f64,
    /// Absolute tolerance in units of each state's scale, -.
    pub atol: f64,
    /// Largest step, s.
    pub max_step: f64,
    /// The embedded pair.
    pub pair: Pair,
    /// Smallest step the error control (or a failed evaluation) may ask for, s: a step that
    /// would have to be shorter is an error naming the time and the state (the simulation
    /// has left what the model can follow: a truck at 10000 km/h hitting a ramp asks for 7 ns).
    /// Steps cut short to land on a road breakpoint or on the end are not limited. Default
    /// 1e-8 s.
    pub min_step: f64,
    /// Most steps (accepted and rejected) one simulation may take after
    /// [`Simulation::set_tolerance`] (or its start): more is an error naming the time and the
    /// state. Default 1,000,000 (the 6 s ramp takes about 800).
    pub max_steps: usize,
}

impl Default for Tolerance {
    /// `rtol = atol = 1e-4`, steps up to 20 ms, Bogacki-Shampine 3(2), steps of at least
    /// 10 ns and at most a million of them.
    fn default() -> Self {
        Tolerance {
            rtol: 1e-4,
            atol: 1e-4,
            max_step: 0.02,
            pair: Pair::BogackiShampine32,
            min_step: 1e-8,
            max_steps: 1_000_000,
        }
    }
}

impl Tolerance {
    /// Check the figures: positive finite tolerances and maximum step.
    pub fn validate(&self) -> Result<(), String> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(self.rtol) && ok(self.atol) && ok(self.max_step)) {
            return Err(format!(
                "tolerances and maximum step must be positive: rtol {}, atol {}, max step {} s",
                self.rtol, self.atol, self.max_step
            ));
        }
        if !(ok(self.min_step) && self.min_step < self.max_step && self.max_steps > 0) {
            return Err(format!("the minimum step must be positive and below the maximum step, and the step budget positive: min step {} s, max step {} s, max steps {}", self.min_step, self.max_step, self.max_steps));
        }
        Ok(())
    }
}

/// Counters of the adaptive method since the simulation was made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AdaptiveStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Steps rejected by the error estimate.
    pub rejected: usize,
    /// Steps rejected because an evaluation failed (retried 4x shorter).
    pub failed: usize,
    /// Steps rejected because a wheel overshot a road breakpoint.
    pub overshoots: usize,
    /// Road breakpoints crossed (one per wheel and breakpoint).
    pub breakpoints: usize,
    /// Evaluations of the right-hand side (mechanics and struts), including failed ones.
    pub evaluations: usize,
}

impl AdaptiveStats {
    /// Steps tried: accepted, rejected, failed and overshooting.
    pub fn attempts(&self) -> usize {
        self.accepted + self.rejected + self.failed + self.overshoots
    }
}

/// Butcher tableau of an FSAL embedded pair: `a` lower triangular, the last stage at
/// `c = 1` with `a[s-1] = b` (so it is the derivative at the new state), `e = b - b_hat`,
/// `d` the coefficients of the dense output's 5th term (0 for the cubic Hermite).
struct Tableau {
    s: usize,
    c: [f64; 7],
    a: [[f64; 7]; 7],
    /// Weights of the propagated solution (equal to the last row of `a`, FSAL).
    #[allow(dead_code)]
    b: [f64; 7],
    e: [f64; 7],
    d: [f64; 7],
    /// Order of the embedded (lower-order) solution, for the step-size exponent.
    low: f64,
}

const DP54: Tableau = Tableau {
    s: 7,
    c: [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0],
    a: [
        [0.0; 7],
        [0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0],
        [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0, 0.0],
        [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0, 0.0],
        [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0],
    ],
    b: [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0],
    e: [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0],
    d: [
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ],
    low: 4.0,
};

const BS32: Tableau = Tableau {
    s: 4,
    c: [0.0, 0.5, 0.75, 1.0, 0.0, 0.0, 0.0],
    a: [
        [0.0; 7],
        [0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.75, 0.0, 0.0, 0.0, 0.0, 0.0],
        [2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0, 0.0, 0.0, 0.0],
        [0.0; 7],
        [0.0; 7],
        [0.0; 7],
    ],
    b: [2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0, 0.0, 0.0, 0.0],
    e: [-5.0 / 72.0, 1.0 / 12.0, 1.0 / 9.0, -1.0 / 8.0, 0.0, 0.0, 0.0],
    d: [0.0; 7],
    low: 2.0,
};

impl Pair {
    fn tableau(self) -> &'static Tableau {
        match self {
            Pair::DormandPrince54 => &DP54,
            Pair::BogackiShampine32 => &BS32,
        }
    }
}

/// The stages 2..s of one step of `tab` from `k[0] = f(t, y)`: the last stage is evaluated
/// at the new state, written to `ynew`. Stops at the first failing evaluation.
#[allow(clippy::too_many_arguments)]
fn erk_stages<F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), String>>(
    tab: &Tableau,
    f: &mut F,
    t: f64,
    h: f64,
    y: &[f64],
    k: &mut [Vec<f64>; 7],
    tmp: &mut [f64],
    ynew: &mut [f64],
) -> Result<(), String> {
    let n = y.len();
    for j in 1..tab.s {
        let last = j + 1 == tab.s;
        let dst: &mut [f64] = if last { &mut *ynew } else { &mut *tmp };
        dst.copy_from_slice(y);
        for (l, kl) in k.iter().enumerate().take(j) {
            let a = tab.a[j][l];
            if a != 0.0 {
                let ha = h * a;
                for i in 0..n {
                    dst[i] += ha * kl[i];
                }
            }
        }
        let (head, tail) = k.split_at_mut(j);
        let _ = head;
        let st: &[f64] = if last { &*ynew } else { &*tmp };
        f(t + tab.c[j] * h, st, &mut tail[0])?;
    }
    Ok(())
}

/// Dense-output coefficients of an accepted step (Hairer's `contd5` form):
/// `y(t + theta h) = r0 + theta (r1 + (1 - theta) (r2 + theta (r3 + (1 - theta) r4)))`.
fn dense_coefficients(tab: &Tableau, h: f64, y: &[f64], ynew: &[f64], k: &[Vec<f64>; 7], r: &mut [Vec<f64>; 5]) {
    let last = tab.s - 1;
    for i in 0..y.len() {
        let dy = ynew[i] - y[i];
        let bspl = h * k[0][i] - dy;
        r[0][i] = y[i];
        r[1][i] = dy;
        r[2][i] = bspl;
        r[3][i] = dy - h * k[last][i] - bspl;
        let mut d = 0.0;
        for (j, kj) in k.iter().enumerate().take(tab.s) {
            d += tab.d[j] * kj[i];
        }
        r[4][i] = h * d;
    }
}

/// Weighted max-norm of the error estimate `h sum e_j k_j` (see the module doc).
fn error_norm(
    tab: &Tableau,
    h: f64,
    y: &[f64],
    ynew: &[f64],
    k: &[Vec<f64>; 7],
    scales: &[f64],
    tol: &Tolerance,
) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..y.len() {
        let mut e = 0.0;
        for (j, kj) in k.iter().enumerate().take(tab.s) {
            e += tab.e[j] * kj[i];
        }
        let sc = tol.atol * scales[i] + tol.rtol * y[i].abs().max(ynew[i].abs());
        let r = (h * e).abs() / sc;
        // a NaN estimate must reject the step
        worst = if r.is_nan() { f64::INFINITY } else { worst.max(r) };
    }
    worst
}

/// Scale of mechanical state `i < 2 NQ` (see the module doc): coordinates 0.1 (m or rad),
/// rates 1 (m/s or rad/s).
fn mech_scale(i: usize) -> f64 {
    if i < NQ {
        0.1
    } else {
        1.0
    }
}

/// How far short of a road breakpoint a step aims to end a wheel, m.
const BP_AIM: f64 = 5e-8;
/// A wheel this close short of a breakpoint has reached it, m.
const BP_REACHED: f64 = 1e-7;
/// Smallest step of the adaptive method, s.
const H_MIN: f64 = 1e-10;
/// Steps over which the adaptive method's progress is checked: averaging less than
/// [`Tolerance::min_step`] over this many (short steps onto breakpoints, rejections and all)
/// is the same error as the error control asking for less.
const STALL_WINDOW: usize = 10_000;

#[allow(clippy::too_many_arguments)]
fn derivative<S: StrutForces>(
    vehicle: &Vehicle,
    road: &dyn Road,
    struts: &mut S,
    ns: usize,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
    out: &mut MechOutputs,
) -> Result<(), String> {
    let (q, rest) = y.split_at(NQ);
    let (qd, rest) = rest.split_at(NQ);
    let states = &rest[..ns];
    let kin = vehicle.corner_kinematics(q)?;
    let length: [f64; 4] = std::array::from_fn(|i| kin[i].length);
    let rate: [f64; 4] = std::array::from_fn(|i| kin[i].length_d * qd[super::vehicle::ARM + i]);
    let mut force = [0.0; 4];
    {
        let dstates = &mut dy[2 * NQ..2 * NQ + ns];
        struts.evaluate(t, &length, &rate, states, &mut force, dstates)?;
    }
    if force.iter().any(|f| !f.is_finite()) {
        return Err(format!("a strut force is not finite at t = {t} s: {force:?}"));
    }
    vehicle.evaluate(t, q, qd, &kin, &force, road, out)?;
    dy[..NQ].copy_from_slice(qd);
    dy[NQ..2 * NQ].copy_from_slice(&out.qdd);
    let w = 2 * NQ + ns;
    dy[w] = out.strut_power;
    dy[w + 1] = out.road_power;
    dy[w + 2] = out.tyre_damping_power;
    Ok(())
}

impl<'r, S: StrutForces> Simulation<'r, S> {
    /// A simulation at t = 0 with the chassis at the design position (q = 0, at rest) and
    /// the struts' initial states. Use [`Simulation::set_q`] with a static solution
    /// ([`crate::multibody::statics`]) to start from equilibrium.
    pub fn new(mech: &VehicleMechanics, road: &'r dyn Road, struts: S) -> Result<Self, String> {
        let vehicle = Vehicle::new(mech)?;
        Self::from_vehicle(vehicle, road, struts)
    }

    /// As [`Simulation::new`] from an assembled vehicle.
    pub fn from_vehicle(vehicle: Vehicle, road: &'r dyn Road, struts: S) -> Result<Self, String> {
        if struts.struts() != 4 {
            return Err(format!("the vehicle has 4 struts, the force elements {}", struts.struts()));
        }
        let ns = struts.states();
        let n = 2 * NQ + ns + WORKS;
        let mut y = vec![0.0; n];
        struts.initial_states(&mut y[2 * NQ..2 * NQ + ns]);
        let mut scales = vec![1.0; n];
        for (i, sc) in scales.iter_mut().enumerate().take(2 * NQ) {
            *sc = mech_scale(i);
        }
        struts.state_scales(&mut scales[2 * NQ..2 * NQ + ns]);
        for sc in &mut scales[2 * NQ + ns..] {
            *sc = 1e3;
        }
        if let Some(i) = scales.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(format!("state {i}'s scale must be positive, got {}", scales[i]));
        }
        let v = || vec![0.0; n];
        Ok(Simulation {
            vehicle,
            road,
            struts,
            t: 0.0,
            k: [v(), v(), v(), v(), v(), v(), v()],
            tmp: v(),
            y,
            out: MechOutputs::default(),
            scratch: MechOutputs::default(),
            out_valid: false,
            ns,
            tol: Tolerance::default(),
            scales,
            ynew: v(),
            dense: [v(), v(), v(), v(), v()],
            dense_t: 0.0,
            dense_h: 0.0,
            h_next: 0.0,
            err_old: 1e-4,
            stats: AdaptiveStats::default(),
            attempts_at_set: 0,
            window: (0.0, 0),
            dk: v(),
            at_out: MechOutputs::default(),
        })
    }

    /// Set the adaptive method's tolerances (restarts its step-size controller).
    pub fn set_tolerance(&mut self, tol: Tolerance) -> Result<(), String> {
        tol.validate()?;
        self.tol = tol;
        self.h_next = 0.0;
        self.err_old = 1e-4;
        self.attempts_at_set = self.stats.attempts();
        self.window = (self.t, self.attempts_at_set);
        Ok(())
    }

    /// The time and the mechanical state, for an error message: chassis heave, roll and
    /// pitch, the four arm angles, the fuel slide and their rates.
    fn where_it_stands(&self) -> String {
        let q = &self.y[..NQ];
        let qd = &self.y[NQ..2 * NQ];
        let list = |v: &[f64], unit: &str| v.iter().map(|x| format!("{x:.4e}")).collect::<Vec<_>>().join(", ") + unit;
        format!(
            "t = {:.9} s, state: heave {:.4e} m, roll {:.4e} rad, pitch {:.4e} rad, arm angles [{}], fuel slide {:.4e} m; rates: heave {:.4e} m/s, roll {:.4e} rad/s, pitch {:.4e} rad/s, arms [{}], fuel {:.4e} m/s",
            self.t,
            q[0],
            q[1],
            q[2],
            list(&q[3..7], " rad"),
            q[FUEL],
            qd[0],
            qd[1],
            qd[2],
            list(&qd[3..7], " rad/s"),
            qd[FUEL]
        )
    }

    /// The adaptive method's tolerances.
    pub fn tolerance(&self) -> &Tolerance {
        &self.tol
    }

    /// The per-state scales of the error norm (see the module doc).
    pub fn state_scales(&self) -> &[f64] {
        &self.scales
    }

    /// The adaptive method's counters.
    pub fn stats(&self) -> &AdaptiveStats {
        &self.stats
    }

    /// One accepted step of the adaptive method (see the module doc), ending no later than
    /// `t_limit` (which it reaches exactly when the step is limited by it). Returns the step
    /// taken, s. The interpolant of the step is then available through
    /// [`Simulation::interpolate`] on `[time() - step, time()]`.
    #[allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)] // NaN must fail the checks
    pub fn adaptive_step(&mut self, t_limit: f64) -> Result<f64, String> {
        let remaining = t_limit - self.t;
        if !(remaining > 0.0) {
            return Err(format!("the step must end after t = {} s, got t_limit = {t_limit} s", self.t));
        }
        let tab = self.tol.pair.tableau();
        if !self.out_valid {
            self.stats.evaluations += 1;
            derivative(
                &self.vehicle,
                self.road,
                &mut self.struts,
                self.ns,
                self.t,
                &self.y,
                &mut self.k[0],
                &mut self.out,
            )?;
            self.out_valid = true;
        }
        if self.h_next <= 0.0 {
            self.h_next = (1e-3f64).min(self.tol.max_step);
        }
        // wheels within BP_REACHED short of a breakpoint cross it first: time advances by
        // their few nanoseconds with the state held (see the module doc), until no wheel is
        // left in that window (a jump can carry a second wheel into it)
        let mut use_bp = true;
        for _ in 0..8 {
            let mut jump = 0.0f64;
            let mut crossing = 0;
            for w in 0..4 {
                let [x, y, _] = self.out.wheel_centre[w];
                let vx = self.out.wheel_velocity[w][0];
                if vx > 1e-6 {
                    if let Some(b) = self.road.next_breakpoint(x, y) {
                        if x >= b - BP_REACHED {
                            jump = jump.max((b + BP_AIM - x) / vx);
                            crossing += 1;
                        }
                    }
                }
            }
            if jump <= 0.0 {
                break;
            }
            if self.t + jump >= t_limit {
                // the end comes first: step there without the breakpoints
                use_bp = false;
                break;
            }
            self.t += jump;
            self.stats.breakpoints += crossing;
            self.stats.evaluations += 1;
            derivative(
                &self.vehicle,
                self.road,
                &mut self.struts,
                self.ns,
                self.t,
                &self.y,
                &mut self.k[0],
                &mut self.out,
            )?;
        }
        let remaining = t_limit - self.t;
        // the next breakpoint of each wheel, and the step that brings it BP_AIM short of it
        let mut bp = [f64::INFINITY; 4];
        let mut h_bp = f64::INFINITY;
        for w in 0..4 {
            let [x, y, _] = self.out.wheel_centre[w];
            let vx = self.out.wheel_velocity[w][0];
            if vx > 1e-6 && use_bp {
                if let Some(b) = self.road.next_breakpoint(x, y) {
                    bp[w] = b;
                    h_bp = h_bp.min(((b - BP_AIM - x) / vx).max(0.0));
                }
            }
        }
        let mut rejected = false;
        let h_prop = self.h_next.min(self.tol.max_step);
        if h_prop < self.tol.min_step {
            return Err(format!("the adaptive step fell below the minimum step of {:e} s (`min_step`; the error control asked for {h_prop:.3e} s) at {}", self.tol.min_step, self.where_it_stands()));
        }
        let mut h = h_prop;
        loop {
            let attempts = self.stats.attempts();
            if attempts - self.window.1 >= STALL_WINDOW {
                let mean = (self.t - self.window.0) / (attempts - self.window.1) as f64;
                if mean < self.tol.min_step {
                    return Err(format!("the adaptive steps averaged {mean:.3e} s over the last {} (below the minimum step of {:e} s, `min_step`) at {}", attempts - self.window.1, self.tol.min_step, self.where_it_stands()));
                }
                self.window = (self.t, attempts);
            }
            if attempts - self.attempts_at_set >= self.tol.max_steps {
                return Err(format!(
                    "the adaptive integration took more than the budget of {} steps (`max_steps`) at {}",
                    self.tol.max_steps,
                    self.where_it_stands()
                ));
            }
            let mut limited_end = false;
            let mut truncated = false;
            if h >= remaining {
                h = remaining;
                limited_end = true;
                truncated = true;
            }
            if h > h_bp {
                h = h_bp.max(H_MIN);
                limited_end = false;
                truncated = true;
            }
            if !(h >= H_MIN) && !limited_end {
                return Err(format!("the adaptive step fell below {H_MIN} s at {}", self.where_it_stands()));
            }
            let t = self.t;
            let (v, r, ns) = (&self.vehicle, self.road, self.ns);
            let struts = &mut self.struts;
            let scratch = &mut self.scratch;
            let evals = &mut self.stats.evaluations;
            let mut f = |tt: f64, yy: &[f64], dy: &mut [f64]| {
                *evals += 1;
                derivative(v, r, struts, ns, tt, yy, dy, scratch)
            };
            if let Err(e) = erk_stages(tab, &mut f, t, h, &self.y, &mut self.k, &mut self.tmp, &mut self.ynew) {
                self.stats.failed += 1;
                rejected = true;
                h *= 0.25;
                if h < H_MIN.max(self.tol.min_step) {
                    return Err(format!(
                        "the vehicle simulation failed even with a step of {:e} s (the minimum step) at {}: {e}",
                        H_MIN.max(self.tol.min_step),
                        self.where_it_stands()
                    ));
                }
                continue;
            }
            let err = error_norm(tab, h, &self.y, &self.ynew, &self.k, &self.scales, &self.tol);
            let expo = 1.0 / (tab.low + 1.0) - 0.75 * 0.04;
            let fac11 = err.powf(expo);
            if err > 1.0 && h > H_MIN {
                self.stats.rejected += 1;
                rejected = true;
                h /= (fac11 / 0.9).min(10.0);
                if h < self.tol.min_step {
                    return Err(format!("the adaptive step fell below the minimum step of {:e} s (`min_step`; the error estimate asked for {h:.3e} s) at {}", self.tol.min_step, self.where_it_stands()));
                }
                continue;
            }
            // a wheel carried past its breakpoint: retry shorter (the stages mixed both sides)
            let mut over = 0.0f64;
            for w in 0..4 {
                let x = self.scratch.wheel_centre[w][0];
                let vx = self.scratch.wheel_velocity[w][0].max(1e-6);
                if x > bp[w] - 0.5 * BP_AIM {
                    over = over.max((x - bp[w] + BP_AIM) / vx);
                }
            }
            if over > 0.0 {
                self.stats.overshoots += 1;
                h_bp = (h - over).max(0.5 * h).max(H_MIN);
                h = h_bp;
                continue;
            }
            // accept
            dense_coefficients(tab, h, &self.y, &self.ynew, &self.k, &mut self.dense);
            self.dense_t = t;
            self.dense_h = h;
            std::mem::swap(&mut self.y, &mut self.ynew);
            self.k.swap(0, tab.s - 1);
            std::mem::swap(&mut self.out, &mut self.scratch);
            self.t = if limited_end { t_limit } else { t + h };
            self.stats.accepted += 1;
            // step-size control (PI), no growth right after a rejection; a step cut short by
            // the end or a breakpoint keeps the proposal it was cut from
            let mut fac = (fac11 / self.err_old.powf(0.04) / 0.9).clamp(0.2, 10.0);
            if rejected {
                fac = fac.max(1.0);
            }
            self.err_old = err.max(1e-4);
            self.h_next = if truncated && !rejected { h_prop.max(h / fac) } else { h / fac };
            return Ok(h);
        }
    }

    /// Adaptive steps until `t_end` (reached exactly).
    pub fn adaptive_run_to(&mut self, t_end: f64) -> Result<(), String> {
        while self.t < t_end - 1e-12 * t_end.abs().max(1.0) {
            self.adaptive_step(t_end)?;
        }
        Ok(())
    }

    /// The state at time `t` from the interpolant of the last accepted adaptive step (`t` in
    /// that step; clamped to it), written to `y`.
    pub fn interpolate(&self, t: f64, y: &mut [f64]) -> Result<(), String> {
        if self.dense_h <= 0.0 || y.len() != self.y.len() {
            return Err("no adaptive step to interpolate in (or a wrong state length)".into());
        }
        let th = ((t - self.dense_t) / self.dense_h).clamp(0.0, 1.0);
        let th1 = 1.0 - th;
        let r = &self.dense;
        for i in 0..y.len() {
            y[i] = r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
        }
        Ok(())
    }

    /// Evaluate the equations of motion and the struts at an arbitrary state `y` and time
    /// `t` (an output between steps), without touching the simulation's own state; the
    /// struts keep this evaluation's internal results (pressures) until the next one.
    pub fn evaluate_at(&mut self, t: f64, y: &[f64]) -> Result<&MechOutputs, String> {
        if y.len() != self.y.len() {
            return Err(format!("the state has {} values, got {}", self.y.len(), y.len()));
        }
        self.stats.evaluations += 1;
        derivative(&self.vehicle, self.road, &mut self.struts, self.ns, t, y, &mut self.dk, &mut self.at_out)?;
        Ok(&self.at_out)
    }

    /// One RK4 step of `h` seconds.
    #[allow(clippy::needless_range_loop)]
    pub fn step(&mut self, h: f64) -> Result<(), String> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("the step must be positive, got {h}"));
        }
        let (v, r, ns, t) = (&self.vehicle, self.road, self.ns, self.t);
        if !self.out_valid {
            derivative(v, r, &mut self.struts, ns, t, &self.y, &mut self.k[0], &mut self.out)?;
        }
        self.out_valid = false;
        let n = self.y.len();
        let [k1, k2, k3, k4, ..] = &mut self.k;
        for i in 0..n {
            self.tmp[i] = self.y[i] + 0.5 * h * k1[i];
        }
        derivative(v, r, &mut self.struts, ns, t + 0.5 * h, &self.tmp, k2, &mut self.scratch)?;
        for i in 0..n {
            self.tmp[i] = self.y[i] + 0.5 * h * k2[i];
        }
        derivative(v, r, &mut self.struts, ns, t + 0.5 * h, &self.tmp, k3, &mut self.scratch)?;
        for i in 0..n {
            self.tmp[i] = self.y[i] + h * k3[i];
        }
        derivative(v, r, &mut self.struts, ns, t + h, &self.tmp, k4, &mut self.scratch)?;
        for i in 0..n {
            self.y[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        self.t += h;
        Ok(())
    }

    /// Step until `t_end` with steps of at most `h` (the last one shortened).
    pub fn run_to(&mut self, t_end: f64, h: f64) -> Result<(), String> {
        while self.t < t_end - 1e-12 * t_end.abs().max(1.0) {
            let hh = h.min(t_end - self.t);
            self.step(hh)?;
        }
        Ok(())
    }

    /// Outputs at the current state (computed once per state; the next step reuses the
    /// evaluation as its first stage).
    pub fn outputs(&mut self) -> Result<&MechOutputs, String> {
        if !self.out_valid {
            derivative(
                &self.vehicle,
                self.road,
                &mut self.struts,
                self.ns,
                self.t,
                &self.y,
                &mut self.k[0],
                &mut self.out,
            )?;
            self.out_valid = true;
        }
        Ok(&self.out)
    }

    /// Energy balance at the current state.
    pub fn energy(&mut self) -> Result<Energy, String> {
        let w = 2 * NQ + self.ns;
        let (sw, rw, dl) = (self.y[w], self.y[w + 1], self.y[w + 2]);
        let o = self.outputs()?;
        Ok(Energy {
            kinetic: o.kinetic_energy,
            gravity: o.gravity_energy,
            tyre_springs: o.tyre_energy,
            fuel_spring: o.fuel_spring_energy,
            strut_work: sw,
            road_work: rw,
            tyre_damping_loss: dl,
        })
    }

    /// Time, s.
    pub fn time(&self) -> f64 {
        self.t
    }
    /// Generalized coordinates (see [`crate::multibody::vehicle::NQ`] and the index constants).
    pub fn q(&self) -> &[f64] {
        &self.y[..NQ]
    }
    /// Generalized velocities.
    pub fn qd(&self) -> &[f64] {
        &self.y[NQ..2 * NQ]
    }
    /// The struts' states.
    pub fn strut_states(&self) -> &[f64] {
        &self.y[2 * NQ..2 * NQ + self.ns]
    }
    /// The whole state vector.
    pub fn state(&self) -> &[f64] {
        &self.y
    }
    /// Set the coordinates and velocities (e.g. from a static solution); the fuel slide is
    /// forced to 0 when the fuel is welded.
    pub fn set_q(&mut self, q: &[f64], qd: &[f64]) -> Result<(), String> {
        if q.len() != NQ || qd.len() != NQ || q.iter().chain(qd).any(|v| !v.is_finite()) {
            return Err(format!("q and qd need {NQ} finite values each"));
        }
        self.y[..NQ].copy_from_slice(q);
        self.y[NQ..2 * NQ].copy_from_slice(qd);
        if !self.vehicle.fuel_free() {
            self.y[FUEL] = 0.0;
            self.y[NQ + FUEL] = 0.0;
        }
        self.out_valid = false;
        Ok(())
    }
    /// Set the struts' states.
    pub fn set_strut_states(&mut self, s: &[f64]) -> Result<(), String> {
        if s.len() != self.ns {
            return Err(format!("the struts have {} states, got {}", self.ns, s.len()));
        }
        self.y[2 * NQ..2 * NQ + self.ns].copy_from_slice(s);
        self.out_valid = false;
        Ok(())
    }
    /// Set the time (the road position follows: x = start + speed t).
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
        self.out_valid = false;
    }
    /// The assembled vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }
    /// The road.
    pub fn road(&self) -> &'r dyn Road {
        self.road
    }
    /// The strut force elements.
    pub fn struts(&self) -> &S {
        &self.struts
    }
    /// The strut force elements, mutable (invalidates the cached outputs).
    pub fn struts_mut(&mut self) -> &mut S {
        self.out_valid = false;
        &mut self.struts
    }
    /// The strut force elements, mutable, keeping the evaluation at the current state (the
    /// next adaptive step's first stage, FSAL): for reading outputs off them between steps
    /// (loading an interpolated state into their circuits to read its pressures), never for
    /// changing what they compute. [`Simulation::struts_mut`] makes the next step evaluate
    /// again at the same state: one evaluation per output sample in a recording of 1501.
    pub fn struts_for_outputs(&mut self) -> &mut S {
        &mut self.struts
    }
    /// The static equilibrium at the current time's road position with the given strut
    /// lengths (ride-height control): pose, strut forces and tyre loads
    /// ([`crate::multibody::statics::equilibrium_at_lengths`]).
    pub fn equilibrium_at_lengths(&self, lengths: &[f64; 4]) -> Result<StaticState, String> {
        equilibrium_at_lengths(&self.vehicle, self.road, self.t, lengths)
    }
    /// The static equilibrium with this simulation's force elements at their current states
    /// ([`crate::multibody::statics::equilibrium_free`]), from the current pose as the guess.
    pub fn equilibrium_free(&mut self) -> Result<StaticState, String> {
        let mut guess = [0.0; NQ];
        guess.copy_from_slice(&self.y[..NQ]);
        let states = self.y[2 * NQ..2 * NQ + self.ns].to_vec();
        self.out_valid = false;
        equilibrium_free(&self.vehicle, self.road, self.t, &mut self.struts, &states, &guess)
    }
    /// Place the vehicle at rest in a static state.
    pub fn set_static(&mut self, s: &StaticState) -> Result<(), String> {
        self.set_q(&s.q, &[0.0; NQ])
    }
    /// Chassis heave (m), roll (rad), pitch (rad).
    pub fn chassis(&self) -> (f64, f64, f64) {
        (self.y[0], self.y[1], self.y[2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Global error at t = 1 of y' = -2 y + cos(3 t), y(0) = 1, with `n` steps of `tab`, and
    /// the largest error of the dense output at 10 points inside each step.
    fn run(tab: &Tableau, n: usize) -> (f64, f64) {
        let exact = |t: f64| {
            // y = A e^{-2t} + (2 cos 3t + 3 sin 3t)/13
            let a = 1.0 - 2.0 / 13.0;
            a * (-2.0 * t).exp() + (2.0 * (3.0 * t).cos() + 3.0 * (3.0 * t).sin()) / 13.0
        };
        let mut f = |t: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = -2.0 * y[0] + (3.0 * t).cos();
            Ok(())
        };
        let h = 1.0 / n as f64;
        let mut y = vec![1.0];
        let mut k: [Vec<f64>; 7] = std::array::from_fn(|_| vec![0.0]);
        let mut tmp = vec![0.0];
        let mut ynew = vec![0.0];
        let mut r: [Vec<f64>; 5] = std::array::from_fn(|_| vec![0.0]);
        f(0.0, &y, &mut k[0]).unwrap();
        let mut dense_err = 0.0f64;
        for s in 0..n {
            let t = s as f64 * h;
            erk_stages(tab, &mut f, t, h, &y, &mut k, &mut tmp, &mut ynew).unwrap();
            dense_coefficients(tab, h, &y, &ynew, &k, &mut r);
            for j in 1..10 {
                let th = j as f64 / 10.0;
                let v = r[0][0] + th * (r[1][0] + (1.0 - th) * (r[2][0] + th * (r[3][0] + (1.0 - th) * r[4][0])));
                dense_err = dense_err.max((v - exact(t + th * h)).abs());
            }
            y.copy_from_slice(&ynew);
            k.swap(0, tab.s - 1);
        }
        ((y[0] - exact(1.0)).abs(), dense_err)
    }

    #[test]
    fn dormand_prince_is_fifth_order_with_fourth_order_dense_output() {
        let (e1, d1) = run(&DP54, 20);
        let (e2, d2) = run(&DP54, 40);
        println!("DP5: {e1:.3e} {e2:.3e} ratio {:.1}; dense {d1:.3e} {d2:.3e} ratio {:.1}", e1 / e2, d1 / d2);
        assert!(e1 / e2 > 25.0 && e1 / e2 < 45.0, "global order 5: ratio {}", e1 / e2);
        // the continuous extension is 4th order locally: error ~h^5, ratio ~32 (>= 16)
        assert!(d1 / d2 > 14.0, "dense ratio {}", d1 / d2);
        assert!(d2 < 1e-8, "dense error {d2}");
    }

    #[test]
    fn bogacki_shampine_is_third_order_with_hermite_dense_output() {
        let (e1, d1) = run(&BS32, 40);
        let (e2, d2) = run(&BS32, 80);
        println!("BS3: {e1:.3e} {e2:.3e} ratio {:.1}; dense {d1:.3e} {d2:.3e}", e1 / e2);
        assert!(e1 / e2 > 6.5 && e1 / e2 < 10.0, "global order 3: ratio {}", e1 / e2);
        assert!(d1 / d2 > 6.5, "dense ratio {}", d1 / d2);
    }

    #[test]
    fn error_estimates_are_the_difference_of_the_pair() {
        // e = b - b_hat sums to zero for both pairs (both solutions integrate constants)
        for tab in [&DP54, &BS32] {
            let s: f64 = tab.e.iter().sum();
            assert!(s.abs() < 1e-15, "{s}");
            let b: f64 = tab.b.iter().sum();
            assert!((b - 1.0).abs() < 1e-15);
            assert_eq!(tab.a[tab.s - 1], tab.b, "FSAL: last row equals b");
        }
    }
}
