//! The adaptive integrator on the full vehicle (issue 5): convergence against a tight
//! reference on the ramp, with springs for struts and with the hydraulic circuits; the
//! ramp's vertical drop handled exactly (a breakpoint).

use hydronet::multibody::integrate::{Pair, Tolerance};
use hydronet::multibody::vehicle::ARM;
use hydronet::road::{load_road, Ramp, Road};
use hydronet::vehicle::load_vehicle;
use hydronet::vehicle::run::{prepare, run, Integrator, RunOptions, RunResult, VehicleModel};
use std::path::Path;

fn model() -> (VehicleModel, Box<dyn hydronet::road::Road>) {
    let v = load_vehicle(Path::new("vehicles/ginaf_dakar_2008.yaml")).unwrap();
    let road = load_road(Path::new("roads/ramp.yaml")).unwrap();
    let m = prepare(v, road.as_ref()).unwrap();
    (m, road)
}

fn channel<'a>(r: &'a RunResult, name: &str) -> &'a [f64] {
    &r.recording.channels.iter().find(|c| c.name == name).unwrap().values
}

/// Max |a - b| over the samples of `name`, relative to the reference's range.
fn err(a: &RunResult, b: &RunResult, name: &str) -> f64 {
    let (x, y) = (channel(a, name), channel(b, name));
    assert_eq!(x.len(), y.len());
    let range = y.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v)) - y.iter().fold(f64::INFINITY, |m, v| m.min(*v));
    x.iter().zip(y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max) / range
}

mod springs {
    use hydronet::multibody::integrate::{Pair, Tolerance};
    use hydronet::multibody::vehicle::{ARM, NQ};
    use hydronet::multibody::{equilibrium_at_lengths, Simulation, SpringDamper, Vehicle, VehicleMechanics};
    use hydronet::road::{Ramp, Road};

    /// The GINAF mechanics on linear springs and dampers (about the gas springs' rates) over
    /// the thesis's ramp, from rest 25 m before its foot.
    pub fn sim(road: &dyn Road) -> Simulation<'_, SpringDamper> {
        let mut mech = VehicleMechanics::ginaf_dakar_2008();
        mech.start_position = 5.0;
        let v = Vehicle::new(&mech).unwrap();
        let lengths: [f64; 4] = std::array::from_fn(|i| v.corners[i].evaluate(0.0).unwrap().length);
        let s = equilibrium_at_lengths(&v, road, 0.0, &lengths).unwrap();
        let springs = SpringDamper::with_preload(
            &[6e4, 6e4, 1.65e5, 1.65e5],
            &[8e3, 8e3, 1.5e4, 1.5e4],
            &s.strut_length,
            &s.strut_force,
        );
        let mut sim = Simulation::new(&mech, road, springs).unwrap();
        sim.set_q(&s.q, &[0.0; NQ]).unwrap();
        sim
    }

    /// Arm angles FL and RL (rad) every 10 ms over `dur` seconds, adaptive.
    pub fn adaptive(road: &dyn Road, tol: f64, pair: Pair, dur: f64) -> (Vec<[f64; 2]>, usize) {
        let mut s = sim(road);
        s.set_tolerance(Tolerance { rtol: tol, atol: tol, pair, ..Tolerance::default() }).unwrap();
        let n = (dur / 0.01).round() as usize;
        let mut out = vec![[s.q()[ARM], s.q()[ARM + 2]]];
        let mut y = vec![0.0; s.state().len()];
        let mut o = 1;
        while o <= n {
            s.adaptive_step(n as f64 * 0.01).unwrap();
            while o <= n && o as f64 * 0.01 <= s.time() + 1e-12 {
                s.interpolate(o as f64 * 0.01, &mut y).unwrap();
                out.push([y[ARM], y[ARM + 2]]);
                o += 1;
            }
        }
        (out, s.stats().evaluations)
    }

    /// The same with fixed RK4 steps of `h` (a divisor of 10 ms).
    pub fn rk4(h: f64, dur: f64) -> Vec<[f64; 2]> {
        let road = Ramp::default();
        let mut s = sim(&road);
        let per = (0.01 / h).round() as usize;
        let n = (dur / 0.01).round() as usize;
        let mut out = vec![[s.q()[ARM], s.q()[ARM + 2]]];
        for _ in 0..n {
            for _ in 0..per {
                s.step(h).unwrap();
            }
            out.push([s.q()[ARM], s.q()[ARM + 2]]);
        }
        out
    }

    /// Max error of FL and RL arm angle, relative to the reference's range.
    pub fn err(a: &[[f64; 2]], r: &[[f64; 2]]) -> [f64; 2] {
        std::array::from_fn(|j| {
            let hi = r.iter().map(|v| v[j]).fold(f64::NEG_INFINITY, f64::max);
            let lo = r.iter().map(|v| v[j]).fold(f64::INFINITY, f64::min);
            a.iter().zip(r).map(|(p, q)| (p[j] - q[j]).abs()).fold(0.0, f64::max) / (hi - lo)
        })
    }
}

/// A road that hides its breakpoints (the ramp without `next_breakpoint`).
struct Hidden(Ramp);
impl Road for Hidden {
    fn height(&self, x: f64, y: f64) -> f64 {
        self.0.height(x, y)
    }
    fn length(&self) -> f64 {
        self.0.length()
    }
    fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        self.0.gradient(x, y)
    }
}

/// Springs for struts, 3 s over the ramp (run-up, flight, both landings): the error of both
/// pairs against a Dormand-Prince 1e-10 reference falls with the tolerance, and the
/// reference agrees with an independent method (Bogacki-Shampine 3(2) at 1e-8). The default
/// (BS3, 1e-4) is more accurate than RK4 at 1 ms, in under a fifth of its evaluations.
#[test]
fn springs_on_the_ramp_converge_as_the_tolerance_falls() {
    let dur = 3.0;
    let (reference, _) = springs::adaptive(&Ramp::default(), 1e-10, Pair::DormandPrince54, dur);
    let (bs, _) = springs::adaptive(&Ramp::default(), 1e-8, Pair::BogackiShampine32, dur);
    let e_bs = springs::err(&bs, &reference);
    println!("BS3 at 1e-8 against the DP5 reference: {e_bs:?}");
    assert!(e_bs[0] < 1e-6 && e_bs[1] < 1e-6, "two methods disagree: {e_bs:?}");
    for (pair, tols) in [(Pair::DormandPrince54, [1e-3, 1e-5, 1e-7]), (Pair::BogackiShampine32, [1e-3, 1e-5, 1e-7])] {
        let mut last = [f64::INFINITY; 2];
        for tol in tols {
            let (r, n) = springs::adaptive(&Ramp::default(), tol, pair, dur);
            let e = springs::err(&r, &reference);
            println!("{pair:?} tol {tol:e}: {n} evaluations, FL {:.2e}, RL {:.2e}", e[0], e[1]);
            for j in 0..2 {
                assert!(e[j] < last[j] / 5.0, "{pair:?} tol {tol}: error {} after {}", e[j], last[j]);
            }
            last = e;
        }
    }
    let (d, n) = springs::adaptive(&Ramp::default(), Tolerance::default().rtol, Tolerance::default().pair, dur);
    let rk = springs::rk4(1e-3, dur);
    let (ed, er) = (springs::err(&d, &reference), springs::err(&rk, &reference));
    println!("default tolerance: {n} evaluations, {ed:?}; RK4 1 ms: 12000 evaluations, {er:?}");
    assert!(ed[0] < er[0] && ed[1] < er[1], "default {ed:?} vs RK4 1 ms {er:?}");
    assert!(n < 12_000 / 5, "{n} evaluations");
}

/// The ramp's vertical drop is a breakpoint: every wheel stops at the foot and the crest
/// (8 crossings), no step contains the crest, the error just after the front's drop
/// converges with the tolerance, and hiding the breakpoints costs more evaluations at every
/// tolerance (the controller then has to find the jump by rejecting steps; it does, so the
/// accuracy is comparable: the breakpoints buy work and a guarantee, not precision).
#[test]
fn the_ramp_drop_is_stepped_to_exactly() {
    let dur = 2.0;
    let ramp = Ramp::default();
    let (reference, _) = springs::adaptive(&ramp, 1e-10, Pair::DormandPrince54, dur);
    let mut s = springs::sim(&ramp);
    s.set_tolerance(Tolerance { rtol: 1e-6, atol: 1e-6, ..Tolerance::default() }).unwrap();
    // the crest lies between two steps for every wheel: a step stops 50 nm short of it, the
    // next one starts across it, and its evaluations see the road at 0
    let mut seen = [false; 4];
    let crest = ramp.crest();
    let mut y = vec![0.0; s.state().len()];
    while s.time() < dur - 1e-12 {
        let before: [f64; 4] = std::array::from_fn(|w| s.outputs().unwrap().wheel_centre[w][0]);
        s.adaptive_step(dur).unwrap();
        let o = *s.outputs().unwrap();
        for w in 0..4 {
            let x = o.wheel_centre[w][0];
            assert!(
                !(before[w] < crest - 1e-6 && x > crest + 1e-6),
                "wheel {w} stepped over the crest: {} to {x}",
                before[w]
            );
            if before[w] < crest && x > crest {
                seen[w] = true;
                // the step in which the wheel passes the crest starts at it (the crossing)
                assert!(
                    crest - before[w] < 1e-6,
                    "wheel {w} started the crossing step {:.3e} m short of the crest",
                    crest - before[w]
                );
                assert_eq!(o.road_height[w], 0.0, "beyond the drop the road is at 0");
            }
        }
    }
    assert!(seen.iter().all(|&v| v), "every wheel crosses the crest: {seen:?}");
    assert_eq!(s.stats().breakpoints, 8, "{:?}", s.stats());
    // interpolation is consistent with the stepped state at the end
    s.interpolate(s.time(), &mut y).unwrap();
    assert!((y[ARM] - s.q()[ARM]).abs() < 1e-12);

    // up to 1.64 s: the front wheels have crossed the drop (1.45 s), the rear not yet (1.66 s)
    let n = 165;
    for pair in [Pair::BogackiShampine32, Pair::DormandPrince54] {
        let mut last = f64::INFINITY;
        for tol in [1e-4, 1e-6] {
            let with = springs::adaptive(&ramp, tol, pair, dur);
            let without = springs::adaptive(&Hidden(ramp.clone()), tol, pair, dur);
            let (ew, eo) =
                (springs::err(&with.0[..n], &reference[..n]), springs::err(&without.0[..n], &reference[..n]));
            println!(
                "{pair:?} tol {tol:e}: with breakpoints {} evaluations {ew:?}, hidden {} evaluations {eo:?}",
                with.1, without.1
            );
            assert!(with.1 < without.1, "breakpoints should save work: {} vs {}", with.1, without.1);
            // through the drop the error still converges with the tolerance
            assert!(ew[0] < last / 10.0, "{pair:?} tol {tol}: front error {} after {last}", ew[0]);
            last = ew[0];
        }
    }
}

/// The truck with its three hydraulic circuits, 2.5 s over the ramp at 77 km/h (run-up,
/// flight, both landings), outputs every 20 ms: FL.x and RL.x of the default pair (BS3)
/// against a Dormand-Prince 1e-8 reference fall as the tolerance falls (1e-2, 1e-3, 1e-4,
/// 1e-6), BS3 at 1e-6 agrees with that reference (two methods), and the default tolerance
/// beats RK4 at 1 ms in a fraction of its evaluations.
#[test]
fn hydraulics_on_the_ramp_converge_as_the_tolerance_falls() {
    let (m, road) = model();
    let dur = 2.5;
    let opts =
        |i: Integrator| RunOptions { duration: dur, output_interval: 0.02, integrator: i, ..RunOptions::default() };
    let tol = |t: f64| Integrator::Adaptive(Tolerance { rtol: t, atol: t, ..Tolerance::default() });
    let reference = run(
        &m,
        road.as_ref(),
        &opts(Integrator::Adaptive(Tolerance {
            rtol: 1e-8,
            atol: 1e-8,
            pair: Pair::DormandPrince54,
            ..Tolerance::default()
        })),
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(reference.adaptive.unwrap().breakpoints, 8);
    let mut last = [f64::INFINITY; 2];
    for t in [1e-2, 1e-3, 1e-4, 1e-6] {
        let r = run(&m, road.as_ref(), &opts(tol(t)), &mut |_| {}).unwrap();
        let e = [err(&r, &reference, "FL.x"), err(&r, &reference, "RL.x")];
        println!("tol {t:e}: {} steps, {} evaluations, FL.x {:.2e}, RL.x {:.2e}", r.steps, r.evaluations, e[0], e[1]);
        for j in 0..2 {
            assert!(e[j] < last[j] / 3.0, "tol {t}: error {} after {}", e[j], last[j]);
        }
        last = e;
    }
    assert!(last[0] < 1e-4 && last[1] < 1e-4, "BS3 at 1e-6 against DP5 at 1e-8: {last:?}");
    let d = run(&m, road.as_ref(), &opts(Integrator::default()), &mut |_| {}).unwrap();
    let rk = run(&m, road.as_ref(), &RunOptions { step: 1e-3, ..opts(Integrator::Rk4) }, &mut |_| {}).unwrap();
    let ed = [err(&d, &reference, "FL.x"), err(&d, &reference, "RL.x")];
    let er = [err(&rk, &reference, "FL.x"), err(&rk, &reference, "RL.x")];
    println!("default: {} evaluations {ed:?}; RK4 1 ms: {} evaluations {er:?}", d.evaluations, rk.evaluations, er = er);
    assert!(ed[0] < er[0] && ed[1] < er[1], "default {ed:?} vs RK4 1 ms {er:?}");
    // a fraction: below half (before issue 15 a quarter; the 300 kg corners hop at 7.5 Hz
    // where the 750 kg ones did at 5 Hz, and the adaptive steps follow)
    assert!(d.evaluations * 2 < rk.evaluations, "{} vs {}", d.evaluations, rk.evaluations);
    // the same channels in the same order as RK4's recording, at the same times
    let names =
        |r: &RunResult| r.recording.channels.iter().map(|c| (c.name.clone(), c.unit.clone())).collect::<Vec<_>>();
    assert_eq!(names(&d), names(&rk));
    assert_eq!(d.recording.time.len(), rk.recording.time.len());
    for (a, b) in d.recording.time.iter().zip(&rk.recording.time) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
}

/// Accuracy and cost table for BENCHMARKS.md (`cargo test --release --test vehicle vehicle_adaptive::
/// table -- --ignored --nocapture`): the 6 s ramp with the hydraulics against a 1e-8
/// reference.
#[test]
#[ignore]
fn table() {
    let (m, road) = model();
    let opts =
        |i: Integrator| RunOptions { duration: 6.0, output_interval: 0.02, integrator: i, ..RunOptions::default() };
    let reference = run(
        &m,
        road.as_ref(),
        &opts(Integrator::Adaptive(Tolerance {
            rtol: 1e-8,
            atol: 1e-8,
            pair: Pair::DormandPrince54,
            ..Tolerance::default()
        })),
        &mut |_| {},
    )
    .unwrap();
    println!("| integrator | steps | evaluations (300 for outputs) | FL.x error | RL.x error |");
    for h in [1e-3, 2e-3, 5e-3] {
        let r = run(&m, road.as_ref(), &RunOptions { step: h, ..opts(Integrator::Rk4) }, &mut |_| {}).unwrap();
        println!(
            "| RK4 {} ms | {} | {} | {:.2} % | {:.2} % |",
            h * 1e3,
            r.steps,
            r.evaluations,
            100.0 * err(&r, &reference, "FL.x"),
            100.0 * err(&r, &reference, "RL.x")
        );
    }
    for pair in [Pair::DormandPrince54, Pair::BogackiShampine32] {
        for tol in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6] {
            let r = run(
                &m,
                road.as_ref(),
                &opts(Integrator::Adaptive(Tolerance { rtol: tol, atol: tol, pair, ..Tolerance::default() })),
                &mut |_| {},
            )
            .unwrap();
            println!(
                "| {pair:?} {tol:e} | {} | {} | {:.3} % | {:.3} % |",
                r.steps,
                r.evaluations,
                100.0 * err(&r, &reference, "FL.x"),
                100.0 * err(&r, &reference, "RL.x")
            );
        }
    }
}

/// Newton iterations per network solve, RK4 at 1 ms against the adaptive default (no outputs):
/// `cargo test --release --test vehicle vehicle_adaptive::newton -- --ignored --nocapture`.
#[test]
#[ignore]
fn newton_iterations() {
    use hydronet::multibody::Simulation;
    use hydronet::vehicle::run::HydraulicStruts;
    let (m, road) = model();
    for integ in [Integrator::Rk4, Integrator::default()] {
        let struts = HydraulicStruts::new(&m, &Default::default()).unwrap();
        let mut sim = Simulation::from_vehicle(m.vehicle.clone(), road.as_ref(), struts).unwrap();
        sim.set_q(&m.statics.q, &[0.0; 8]).unwrap();
        let t0 = std::time::Instant::now();
        match integ {
            Integrator::Rk4 => sim.run_to(6.0, 1e-3).unwrap(),
            _ => sim.adaptive_run_to(6.0).unwrap(),
        }
        let el = t0.elapsed().as_secs_f64();
        let (s, it): (usize, usize) =
            sim.struts().sims.iter().fold((0, 0), |a, x| (a.0 + x.solves, a.1 + x.newton_iterations));
        println!("cold starts {}", sim.struts().cold_starts);
        println!(
            "{integ:?}: {s} solves, {it} Newton iterations ({:.2} per solve), {:.1} ms, {:?}",
            it as f64 / s as f64,
            el * 1e3,
            sim.stats()
        );
    }
}

/// Left and right stay mirror images on the (symmetric) ramp with the adaptive method: the
/// mechanics and the integrator add no asymmetry beyond rounding (springs for struts).
#[test]
fn the_adaptive_method_keeps_a_symmetric_run_symmetric() {
    use hydronet::multibody::vehicle::ROLL;
    let ramp = Ramp::default();
    let mut s = springs::sim(&ramp);
    let (mut worst, mut roll) = (0.0f64, 0.0f64);
    while s.time() < 3.0 - 1e-12 {
        s.adaptive_step(3.0).unwrap();
        let q = s.q();
        worst = worst.max((q[ARM] - q[ARM + 1]).abs()).max((q[ARM + 2] - q[ARM + 3]).abs());
        roll = roll.max(q[ROLL].abs());
    }
    println!("left-right arm angle difference {worst:.3e} rad, roll {roll:.3e} rad");
    assert!(worst < 1e-9 && roll < 1e-9, "asymmetry {worst} rad, roll {roll} rad");
}

/// Left-right asymmetry of the hydraulic run against the tolerance (the evidence quoted in
/// `tests/vehicle_roads.rs`): `cargo test --release --test vehicle vehicle_adaptive::asym -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn asym() {
    let (m, road) = model();
    for t in [1e-4, 1e-6, 1e-8] {
        let r = run(
            &m,
            road.as_ref(),
            &RunOptions {
                duration: 3.0,
                integrator: Integrator::Adaptive(Tolerance { rtol: t, atol: t, ..Tolerance::default() }),
                ..RunOptions::default()
            },
            &mut |_| {},
        )
        .unwrap();
        let (a, b) = (channel(&r, "FL.x"), channel(&r, "FR.x"));
        let first = a.iter().zip(b).position(|(x, y)| (x - y).abs() > 1e-12);
        let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        println!("tol {t}: worst {worst:.3e}, first differing sample {first:?}");
    }
}

/// A recording of state-only channels (`RunOptions::channels`: displacements, accumulator
/// pressures, and the tyres' channels from the mechanics alone) takes no evaluation at its
/// samples and keeps each step's last stage as the next one's first (FSAL): one evaluation at
/// the start, three per step tried and one after each breakpoint crossing, where the full
/// recording adds one per sample (the state-only path once made every step after a sample
/// evaluate again: 730 of a diagnosis replay's 3350). Its values are the full recording's to
/// the integrator's tolerance (the samples' solves move the network's warm starts, so the
/// step sequences differ slightly).
#[test]
fn a_state_only_recording_takes_no_evaluation_at_its_samples() {
    let (m, road) = model();
    let opts = RunOptions { duration: 3.0, ..RunOptions::default() };
    let full = run(&m, road.as_ref(), &opts, &mut |_| {}).unwrap();
    let names = ["FL.x", "RL.accumulator.p", "FL.x_rate", "FL.v", "FL.tyre.F", "RR.tyre.F"];
    let light_opts =
        RunOptions { channels: Some(names.iter().map(|s| s.to_string()).collect::<Vec<_>>().into()), ..opts };
    let light = run(&m, road.as_ref(), &light_opts, &mut |_| {}).unwrap();
    let st = light.adaptive.unwrap();
    let bound = 1 + 3 * st.attempts() + st.breakpoints;
    let samples = light.recording.time.len();
    println!(
        "full: {} evaluations ({} steps); state-only: {} (bound {bound}, {} steps, {} samples)",
        full.evaluations, full.steps, light.evaluations, light.steps, samples
    );
    assert!(light.evaluations <= bound, "{} evaluations, at most {bound}", light.evaluations);
    assert!(full.evaluations >= full.adaptive.unwrap().attempts() * 3 + samples - 1, "{}", full.evaluations);
    assert_eq!(light.recording.channels.len(), names.len());
    for n in names {
        let e = err(&light, &full, n);
        println!("{n}: {e:.2e} of the range");
        assert!(e < 1e-3, "{n}: the state-only recording differs from the full one by {e} of the range");
    }
}
