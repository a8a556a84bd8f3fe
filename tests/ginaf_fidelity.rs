//! Issue 15: the GINAF truck against every observation the thesis gives, as one table.
//!
//! The test computes each row (quantity | thesis value and where | hydronet value |
//! agreement) from the shipped files: the circuits' laws, the vehicle's statics, eq. 5.1 from
//! the quasi-static sweep, and ramp and blocked-road runs including the parameter-study
//! directions of chapter 6. It asserts every row marked as agreeing (so none can regress
//! unnoticed) and that the table in `docs/ginaf.md` (between the `fidelity:begin` and
//! `fidelity:end` markers) is the one it generates. After a change to the truck, regenerate
//! the table with
//!
//! ```text
//! HYDRONET_WRITE_FIDELITY=1 cargo test --release --locked --test vehicle ginaf_fidelity::
//! ```
//!
//! and commit `docs/ginaf.md`. Cost: 13 vehicle runs of 4-8 s simulated time, in parallel,
//! and two quasi-static sweeps to 2 m/s: about 9 s on 2 loaded cores in release.
//!
//! Eq. 5.1 is evaluated as the thesis does (d = F/v of the total damping force, k at the
//! static position, the corner's sprung mass, no installation ratio) over the baseline ramp
//! run's cylinder velocities; strokes are counted by [`compression_peaks`], the amplitude of
//! the movements after the landing (6.5, 6.7) by [`movements_from_landing`]; the chapter-6
//! directions are varied on the thesis's own models of each section (docs/ginaf.md).

mod common;
use hydronet::characterize::section_5_2::{characteristics, Characteristics, Corner};
use hydronet::components::{pressure_drop_at, BranchLaw, LawInput};
use hydronet::model::{load_circuit, Circuit, GRAVITY};
use hydronet::recording::Recording;
use hydronet::road::{load_road, Flat};
use hydronet::vehicle::run::{prepare, run, RunOptions};
use hydronet::vehicle::study::{run_measures, set_parameter, AxleMeasures, SETTLE_BAND};
use hydronet::vehicle::{load_vehicle, VehicleData};
use rayon::prelude::*;

const LPM: f64 = 1e-3 / 60.0;

struct Row {
    quantity: String,
    thesis: String,
    hydronet: String,
    agrees: bool,
}

fn row(rows: &mut Vec<Row>, quantity: &str, thesis: &str, hydronet: String, agrees: bool) {
    rows.push(Row { quantity: quantity.into(), thesis: thesis.into(), hydronet, agrees });
}

fn circuit(name: &str) -> Circuit {
    load_circuit(&common::root().join("networks").join(name)).unwrap_or_else(|r| panic!("{r}"))
}

fn law<'c>(c: &'c Circuit, branch: &str) -> &'c dyn BranchLaw {
    c.branches[c.branch(branch).unwrap_or_else(|| panic!("no branch {branch}"))].law.as_ref()
}

/// Eq. 4.3: the opening rate a / a_max that a drop at flow q implies.
fn opening_rate(c: &Circuit, branch: &str, current: f64, q: f64, max_area: f64) -> f64 {
    let input = LawInput { fluid: &c.fluid, control: current };
    let dp = pressure_drop_at(law(c, branch), q, &input, 1e9).unwrap();
    q * (c.fluid.density / (2.0 * dp)).sqrt() / 0.65 / max_area
}

struct Run {
    rec: Recording,
    m: [AxleMeasures; 2],
}

impl Run {
    fn ch(&self, name: &str) -> &[f64] {
        self.rec
            .channels
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("no channel {name}"))
            .values
            .as_slice()
    }
    /// Largest value of a pressure channel, bar.
    fn max_bar(&self, name: &str) -> f64 {
        self.ch(name).iter().cloned().fold(f64::NEG_INFINITY, f64::max) / 1e5
    }
    /// Peak-to-peak displacement rate of an axle (both sides).
    fn span(&self, axle: usize) -> f64 {
        self.m[axle].peak_compression - self.m[axle].peak_extension
    }
    /// Compression strokes of an axle (the larger count of its two sides).
    fn strokes(&self, axle: usize) -> usize {
        let names = if axle == 0 { ["FL.x_rate", "FR.x_rate"] } else { ["RL.x_rate", "RR.x_rate"] };
        names.iter().map(|n| compression_peaks(self.ch(n)).len()).max().unwrap()
    }
    /// Height of the axle's second compression stroke (the landing) above the static value,
    /// the larger of its two sides (NaN without one).
    fn second_stroke(&self, axle: usize) -> f64 {
        let names = if axle == 0 { ["FL.x_rate", "FR.x_rate"] } else { ["RL.x_rate", "RR.x_rate"] };
        names.iter().map(|n| compression_peaks(self.ch(n)).get(1).copied().unwrap_or(f64::NAN)).fold(f64::NAN, f64::max)
    }
    /// Amplitude of the axle's cylinder movements from the landing on (docs/ginaf.md,
    /// "Strokes after landing"): the largest distance from the static value of the turning
    /// points outside the band from the second compression stroke (the landing) to the end of
    /// the run, the larger of the two sides (NaN without a landing stroke). The ramp's own
    /// stroke and the extension in flight, which the road and the flight set, are not
    /// movements of the suspension.
    fn movement_amplitude(&self, axle: usize) -> f64 {
        let names = if axle == 0 { ["FL.x_rate", "FR.x_rate"] } else { ["RL.x_rate", "RR.x_rate"] };
        names.iter().map(|n| movements_from_landing(self.ch(n))).fold(f64::NAN, f64::max)
    }
    fn swings(&self) -> f64 {
        self.m[0].oscillations + self.m[1].oscillations
    }
    /// RMS difference of the axle's displacement-rate signals from `other`'s (same sample
    /// times), relative to `other`'s peak-to-peak span.
    fn response_change(&self, other: &Run, axle: usize) -> f64 {
        let names = if axle == 0 { ["FL.x_rate", "FR.x_rate"] } else { ["RL.x_rate", "RR.x_rate"] };
        let (mut sum, mut n) = (0.0, 0usize);
        for name in names {
            for (a, b) in self.ch(name).iter().zip(other.ch(name)) {
                sum += (a - b) * (a - b);
                n += 1;
            }
        }
        (sum / n as f64).sqrt() / other.span(axle)
    }
}

/// Eq. 5.1 over a ramp run (the median of `zeta(v)` over the run's samples of the cylinder
/// velocity channel `channel` with `|v| > 0.02 m/s`, each weighted by its time step; `zeta`
/// interpolated linearly on the sweep of the axle's first cylinder).
fn ramp_zeta(ch: &Characteristics, rec: &Recording, channel: &str) -> f64 {
    let v = &rec.channels.iter().find(|c| c.name == channel).unwrap_or_else(|| panic!("no channel {channel}")).values;
    let (vs, z): (Vec<f64>, Vec<f64>) =
        ch.sweep.velocity.iter().zip(&ch.damping.ratio).map(|(&x, r)| (x, r[0])).unzip();
    let zeta_at = |x: f64| {
        let x = x.clamp(vs[0], vs[vs.len() - 1]);
        let j = vs.partition_point(|&a| a < x).clamp(1, vs.len() - 1);
        let a = (x - vs[j - 1]) / (vs[j] - vs[j - 1]);
        // the point v = 0 is undefined (NaN): use the neighbour on the sample's side
        match (z[j - 1].is_nan(), z[j].is_nan()) {
            (true, _) => z[j],
            (_, true) => z[j - 1],
            _ => z[j - 1] + a * (z[j] - z[j - 1]),
        }
    };
    let mut pts: Vec<(f64, f64)> = (1..rec.time.len())
        .filter(|&k| v[k].abs() > 0.02)
        .map(|k| (zeta_at(v[k]), rec.time[k] - rec.time[k - 1]))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = pts.iter().map(|p| p.1).sum();
    let mut acc = 0.0;
    for (zz, w) in &pts {
        acc += w;
        if acc >= 0.5 * total {
            return *zz;
        }
    }
    f64::NAN
}

/// Compression strokes of one cylinder's displacement rate (docs/ginaf.md, "Strokes after
/// landing"): maxima more than [`SETTLE_BAND`] above the static value (the first sample, at
/// rest), a maximum counting once the signal has fallen back by the band from it (a maximum
/// still rising at the end of the run counts too). Returns each stroke's height above the
/// static value.
fn compression_peaks(s: &[f64]) -> Vec<f64> {
    let f = s[0];
    let (points, last) = hydronet::vehicle::study::turning_points(s, SETTLE_BAND);
    points.into_iter().chain(last).filter(|&(ext, max)| max && ext - f > SETTLE_BAND).map(|(ext, _)| ext - f).collect()
}

/// The largest `|turning point - static value|` of one cylinder's displacement rate from its
/// second compression stroke on (turning points as in [`compression_peaks`], outside the
/// band); NaN without a second stroke.
fn movements_from_landing(s: &[f64]) -> f64 {
    let f = s[0];
    let (points, last) = hydronet::vehicle::study::turning_points(s, SETTLE_BAND);
    let all: Vec<(f64, bool)> = points.into_iter().chain(last).collect();
    let Some(landing) = all.iter().enumerate().filter(|(_, &(ext, max))| max && ext - f > SETTLE_BAND).nth(1) else {
        return f64::NAN;
    };
    all[landing.0..].iter().map(|&(ext, _)| (ext - f).abs()).filter(|&d| d > SETTLE_BAND).fold(0.0, f64::max)
}

fn vehicle() -> VehicleData {
    load_vehicle(&common::root().join("vehicles/ginaf_dakar_2008.yaml")).unwrap()
}

const BEGIN: &str = "<!-- fidelity:begin (generated by tests/ginaf_fidelity.rs) -->";
const END: &str = "<!-- fidelity:end -->";

#[test]
fn the_truck_against_the_thesis() {
    let mut rows = Vec::new();
    let mut must_agree = Vec::new();

    // --- table 4.2: the type-2 valve at the fast-flow opening; nc3 at its bench table ---
    let front = circuit("ginaf_front_corner.yaml");
    let nc2_area = 33.0791e-6; // components/nc2.yaml
    let f4 = opening_rate(&front, "manifold.extension.nc2", 0.4, 50.0 * LPM, nc2_area);
    let f6 = opening_rate(&front, "manifold.extension.nc2", 0.6, 50.0 * LPM, nc2_area);
    let ok = (f4 - 0.059).abs() < 0.002 && (f6 - 0.12).abs() < 0.003;
    row(
        &mut rows,
        "type-2 valve opening rate at 400 / 600 mA",
        "0.059 / 0.12, fast flow variation (table 4.2, 4.2: the most accurate)",
        format!("{f4:.3} / {f6:.3} (eq. 4.3 at 50 L/min)"),
        ok,
    );
    must_agree.push(ok);

    // --- the check valves: 0.5 bar at about 0.1 L/min (4.1), fully open at ~16 L/min ---
    let cv = law(&front, "manifold.refill_check");
    let input = LawInput { fluid: &front.fluid, control: 0.0 };
    let dp01 = pressure_drop_at(cv, 0.1 * LPM, &input, 1e9).unwrap();
    let full = front.branches[front.branch("manifold.refill_check").unwrap()].params.num("full_open_flow") / LPM;
    let ok = (dp01 / 1e5 - 0.5).abs() < 0.1 && (full - 16.0).abs() < 1.0;
    row(
        &mut rows,
        "check valve: drop at 0.1 L/min; fully open",
        "0.5 bar; 3.5 % of the largest flow, ~16 L/min (4.1)",
        format!("{:.2} bar; {full:.0} L/min", dp01 / 1e5),
        ok,
    );
    must_agree.push(ok);
    // the check valves (type 1: the thesis's 0.5 bar) and the one-way elements that route
    // each flow through its own valve set, which eq. 3.23 models as an ideal directional set
    // (no loss of its own): their drop at the compression flow of 0.3 m/s (86 L/min through
    // the 47.6 cm^2 piston) against the type-3 pair's at the same flow
    let one_way: Vec<_> = front.branches.iter().filter(|b| b.kind == "check_valve").collect();
    let type1 = one_way.iter().filter(|b| b.params.num("crack_pressure") >= 0.4e5).count();
    let q = 86.0 * LPM;
    let routing_dp = pressure_drop_at(law(&front, "manifold.compression_check"), q, &input, 1e9).unwrap();
    let set_input = LawInput { fluid: &front.fluid, control: 0.4 };
    let set_dp = pressure_drop_at(law(&front, "manifold.compression.nc3_a"), 0.5 * q, &set_input, 1e9).unwrap();
    let ok = type1 == 1 && one_way.len() == 3 && routing_dp < 0.1 * set_dp;
    row(
        &mut rows,
        "check valves per manifold; the routing of each flow to its own valve set",
        "one named (type 1, accumulator -> piston chamber, 2.4/4.1); eq. 3.23 sends the piston and the rod flow each through its own set, with no loss for the routing",
        format!(
            "{type1} type-1 check valve (refill); {} one-way routing elements standing for eq. 3.23's ideal directional set (ASSUMPTION): {:.2} bar at 86 L/min, {:.0} % of the type-3 pair's {:.2} bar",
            one_way.len() - type1,
            routing_dp / 1e5,
            100.0 * routing_dp / set_dp,
            set_dp / 1e5
        ),
        ok,
    );
    must_agree.push(ok);

    // --- statics: eqs. 3.1-3.3 ---
    let v = vehicle();
    let m = prepare(v.clone(), &Flat).unwrap();
    let p = |name: &str| {
        m.static_pressures.iter().find(|(c, a, _)| c.contains(name) && a.contains("accumulator")).unwrap().2 / 1e5
    };
    let (pf, pr) = (p("front"), p("rear"));
    let ok = (pf - 125.0).abs() < 0.6 && (pr - 113.0).abs() < 0.6;
    row(
        &mut rows,
        "static accumulator pressure front / rear",
        "125 / 113 bar (eq. 3.1, 3.1.3.2)",
        format!("{pf:.1} / {pr:.1} bar"),
        ok,
    );
    must_agree.push(ok);
    let f = &m.statics.strut_force;
    let share = (f[0] + f[1]) / f.iter().sum::<f64>();
    let ok = (share - 0.59).abs() < 0.005;
    row(&mut rows, "cylinder-force share front", "0.59 (eqs. 3.2-3.3)", format!("{share:.3}"), ok);
    must_agree.push(ok);
    let tyre: f64 = m.statics.tyre_force.iter().sum();
    let tshare = (m.statics.tyre_force[0] + m.statics.tyre_force[1]) / tyre;
    assert!((tyre - 11200.0 * GRAVITY).abs() < 1e-6 * tyre);
    row(
        &mut rows,
        "tyre-load share front",
        "0.59: eqs. 3.2 and 3.4 take the cylinder-force share as the mass share m_f / m (60/40 rounded, 3.1.2, table 3.1)",
        format!("{tshare:.3}: with unsprung mass on both axles the tyre share lies between the cylinder share and 0.5 (docs/ginaf.md, derivation 1)"),
        (tshare - 0.59).abs() < 0.005,
    );

    // --- the runs ---
    let ramp = load_road(&common::root().join("roads/ramp.yaml")).unwrap();
    let blocks = load_road(&common::root().join("roads/blocks.yaml")).unwrap();
    let whole_cog = 1.25;
    let frame_z = v.chassis.cog[2];
    let high_cog = format!("{}m", frame_z + 0.5 * whole_cog * 11200.0 / v.chassis.mass);
    let cases: Vec<(&str, bool, f64, Vec<(&str, String)>)> = vec![
        ("baseline", true, 6.0, vec![]),
        ("blocks", false, 4.0, vec![]),
        ("friction", true, 6.0, vec![("friction_force", "2kN".into())]),
        ("snubber0", true, 8.0, vec![]),
        ("snubber", true, 8.0, vec![("snubber_damping", "100kN*s/m".into())]),
        ("cog", true, 6.0, vec![("chassis.cog_z", high_cog)]),
        ("inertia", true, 6.0, vec![("chassis.inertia_scale", "1.92".into())]),
        ("fuel", true, 6.0, vec![("fuel.mode", "free".into())]),
        // the thesis's models of 6.4 (friction, front about twice the rear: scaled 0.0225 /
        // 0.01, and snubbing; figure 6.5), 6.5 (and the enlarged inertia, figure 6.6; then the
        // friction doubled, figure 6.7) and 6.7 (the tyres varied on the figure 6.7 model)
        (
            "m64",
            true,
            6.0,
            vec![
                ("front.friction_force", "1.5kN".into()),
                ("rear.friction_force", "0.667kN".into()),
                ("snubber_damping", "100kN*s/m".into()),
            ],
        ),
        (
            "m65",
            true,
            6.0,
            vec![
                ("front.friction_force", "1.5kN".into()),
                ("rear.friction_force", "0.667kN".into()),
                ("snubber_damping", "100kN*s/m".into()),
                ("chassis.inertia_scale", "1.92".into()),
            ],
        ),
        (
            "m65t",
            true,
            6.0,
            vec![
                ("front.friction_force", "3kN".into()),
                ("rear.friction_force", "1.333kN".into()),
                ("snubber_damping", "100kN*s/m".into()),
                ("chassis.inertia_scale", "1.92".into()),
            ],
        ),
        (
            "m65t_soft",
            true,
            6.0,
            vec![
                ("front.friction_force", "3kN".into()),
                ("rear.friction_force", "1.333kN".into()),
                ("snubber_damping", "100kN*s/m".into()),
                ("chassis.inertia_scale", "1.92".into()),
                ("tyre_stiffness", "400kN/m".into()),
            ],
        ),
        (
            "m65t_stiff",
            true,
            6.0,
            vec![
                ("front.friction_force", "3kN".into()),
                ("rear.friction_force", "1.333kN".into()),
                ("snubber_damping", "100kN*s/m".into()),
                ("chassis.inertia_scale", "1.92".into()),
                ("tyre_stiffness", "1000kN/m".into()),
            ],
        ),
    ];
    let runs: Vec<(&str, Run)> = cases
        .par_iter()
        .map(|(name, on_ramp, duration, params)| {
            let mut d = v.clone();
            for (k, val) in params {
                set_parameter(&mut d, k, val).unwrap();
            }
            let road = if *on_ramp { ramp.as_ref() } else { blocks.as_ref() };
            let model = prepare(d, road).unwrap();
            let r =
                run(&model, road, &RunOptions { duration: *duration, ..RunOptions::default() }, &mut |_| {}).unwrap();
            let m = run_measures(&r.recording).unwrap();
            (*name, Run { rec: r.recording, m })
        })
        .collect();
    let get = |n: &str| &runs.iter().find(|r| r.0 == n).unwrap().1;
    let base = get("baseline");

    // --- eq. 5.1 exactly as the thesis computes it: the cylinder's secant damping
    // coefficient d = F/v of the total damping force (figure 5.10), the cylinder stiffness k
    // at the static position (table 5.1), the corner's sprung mass m_s,i / 2, no installation
    // ratio; over the velocities the ramp test drives the cylinders at (figure 5.11 plots it
    // over the isolated box run driven by the ramp's measured displacements): the median over
    // the baseline ramp run's samples with |v| > 0.02 m/s, each weighted by its time step ---
    let corner_mass = |i: usize| (m.statics.tyre_force[i] / GRAVITY) - v.front.unsprung_mass;
    let rear = circuit("ginaf_rear_axle.yaml");
    let sweep = |c: &Circuit, mass: f64| {
        characteristics(c, Corner { installation_ratio: 1.0, sprung_mass: mass }, 2.0, 100).unwrap()
    };
    let (chf, chr) = (sweep(&front, corner_mass(0)), sweep(&rear, corner_mass(2)));
    let (zf, zr) = (ramp_zeta(&chf, &base.rec, "FL.v"), ramp_zeta(&chr, &base.rec, "RL.v"));
    let (zf01, zr01) = (chf.ratio_median(0.1, 0.5), chr.ratio_median(0.1, 0.5));
    let about = |z: f64| (z - 0.05).abs() <= 0.01;
    row(
        &mut rows,
        "damping ratio, eq. 5.1, front (time-weighted median over the ramp's cylinder velocities)",
        "about 0.05 (5.2, figure 5.11b)",
        format!("{zf:.3} (median over \\|v\\| 0.1-0.5 m/s: {zf01:.3})"),
        about(zf),
    );
    row(
        &mut rows,
        "damping ratio, eq. 5.1, rear (time-weighted median over the ramp's cylinder velocities)",
        "about 0.05 (5.2, figure 5.11b)",
        format!("{zr:.3} (median over \\|v\\| 0.1-0.5 m/s: {zr01:.3})"),
        about(zr),
    );
    must_agree.push(about(zr));

    // relief stages and losses
    let crack5 = 53.97; // components/prv5.yaml at 400 mA, bar
    let ext_ramp = base.max_bar("RL.manifold.extension.dp").max(base.max_bar("FL.manifold.extension.dp"));
    let blk = get("blocks");
    let ext_blk = blk.max_bar("FL.manifold.extension.dp").max(blk.max_bar("RL.manifold.extension.dp"));
    let comp_blk = blk.max_bar("FL.manifold.compression.dp").max(blk.max_bar("RL.manifold.compression.dp"));
    let ok = ext_ramp > crack5 && ext_blk > crack5;
    row(
        &mut rows,
        "relief stage engaged: ramp landing; blocked road",
        "overshoot spikes on the ramp (5.2); valves engaged for all flows on the blocks (6.8)",
        format!("type-5 loss {ext_ramp:.0} bar; {ext_blk:.0} bar (crack {crack5:.0} bar); the type-4 never opens"),
        ok,
    );
    must_agree.push(ok);
    let ok = ext_blk > comp_blk;
    row(
        &mut rows,
        "rod-side loss above piston-side loss (blocked road)",
        "rod above piston (figures 5.6/5.7, 6.8)",
        format!("extension group {ext_blk:.0} bar, compression group {comp_blk:.0} bar"),
        ok,
    );
    must_agree.push(ok);
    let pk = |r: &Run, a: &str, b: &str| r.max_bar(a).max(r.max_bar(b));
    let (bf, br) = (pk(blk, "FL.accumulator.p", "FR.accumulator.p"), pk(blk, "RL.accumulator.p", "RR.accumulator.p"));
    row(
        &mut rows,
        "blocked road: peak accumulator pressure rear above front",
        "the cross-link's fast rear pressure rise (6.8)",
        format!("rear {br:.1} bar, front {bf:.1} bar"),
        br > bf,
    );
    let rear_ext = base.m[1].peak_extension;
    let ok = (rear_ext + 0.2).abs() < 0.05;
    row(
        &mut rows,
        "rear extension in flight (displacement rate)",
        "about -0.2 (figure 6.1)",
        format!("{rear_ext:.3}"),
        ok,
    );
    must_agree.push(ok);
    // the measured strokes (6.4: "the front axle needs 3 compression strokes and the rear
    // axle directly damps out while entering the second compression stroke"), which the
    // thesis's model reaches at the front once friction and snubbing are in (6.4)
    let m64 = get("m64");
    let (sf, sr) = (m64.strokes(0), m64.strokes(1));
    let ok = sf == 3 && sr == 2;
    row(
        &mut rows,
        "ramp: compression strokes front / rear (ramp, landing, ...), the 6.4 model (friction 1.5 / 0.67 kN, snubbing)",
        "front 3, rear settles on its second (measured, 6.4; the thesis's 6.4 model: front 3, the rear a full second stroke)",
        format!("{sf} / {sr} (baseline without friction and snubbing: {} / {})", base.strokes(0), base.strokes(1)),
        ok,
    );
    must_agree.push(ok);

    // chapter 6 directions
    let fr = get("friction");
    let ok = fr.swings() < base.swings();
    row(
        &mut rows,
        "6.4 static friction (2 kN)",
        "fewer movements: front 3 strokes, rear settles",
        format!("swings {:.1} -> {:.1}", base.swings(), fr.swings()),
        ok,
    );
    must_agree.push(ok);
    let (s0, s1) = (get("snubber0"), get("snubber"));
    let ok = s1.m[0].peak_compression < s0.m[0].peak_compression
        && s1.m[1].peak_compression < s0.m[1].peak_compression
        && s1.swings() <= s0.swings();
    row(
        &mut rows,
        "6.2 position-dependent damping (100 kN s/m)",
        "smaller spikes at the maxima (bump stops), less bouncing",
        format!(
            "peak compression front {:.3} -> {:.3}, rear {:.3} -> {:.3}; swings {:.1} -> {:.1}",
            s0.m[0].peak_compression,
            s1.m[0].peak_compression,
            s0.m[1].peak_compression,
            s1.m[1].peak_compression,
            s0.swings(),
            s1.swings()
        ),
        ok,
    );
    must_agree.push(ok);
    let cg = get("cog");
    let (cf, cr) = (cg.response_change(base, 0), cg.response_change(base, 1));
    let span_change = (0..2).map(|a| (cg.span(a) / base.span(a) - 1.0).abs()).fold(0.0, f64::max);
    let inr = get("inertia");
    row(
        &mut rows,
        "6.3 centre of gravity 150 % high: amplitude",
        "amplitude < 5 % larger (and the number of movements unchanged)",
        format!("peak-to-peak change up to {:.1} %; swings {:.1} -> {:.1}; RMS difference {:.1} % / {:.1} % of the span (front / rear)", 100.0 * span_change, base.swings(), cg.swings(), 100.0 * cf, 100.0 * cr),
        span_change < 0.05,
    );
    must_agree.push(span_change < 0.05);
    // the centre of gravity's height is not pitch inertia (issue 15 point 5): the enlarged
    // inertia changes the amplitude at least twice as much as the 150 % height
    let inertia_change = (0..2).map(|a| (inr.span(a) / base.span(a) - 1.0).abs()).fold(0.0, f64::max);
    let ok = inertia_change > 2.0 * span_change;
    row(
        &mut rows,
        "inertia x1.92 against centre of gravity 150 %: amplitude",
        "inertia changes the response (6.5), the height hardly (6.3)",
        format!("peak-to-peak change up to {:.1} % against {:.1} %", 100.0 * inertia_change, 100.0 * span_change),
        ok,
    );
    must_agree.push(ok);
    // 6.5 varies the inertia on the 6.4 model (friction and snubbing). The thesis: "an
    // improvement in the simulated rear axle compression movement after the wheels touch the
    // ground ... The number of movements however is increased as well as the amplitude of the
    // cylinder movements. As a solution for these extra movements at the front axle,
    // additional damping by friction can be considered": the rear's landing stroke smaller,
    // more movements, and the front's movements from the landing on larger
    let m65 = get("m65");
    let ok = m65.swings() > m64.swings()
        && m65.movement_amplitude(0) > m64.movement_amplitude(0)
        && m65.second_stroke(1) < m64.second_stroke(1);
    row(
        &mut rows,
        "6.5 inertia x1.92 (pitch of eq. 6.2's enlarged box), on the 6.4 model",
        "the rear's compression after the wheels touch the ground improves; more movements and larger amplitudes of the movements (the extra movements at the front axle)",
        format!(
            "rear landing stroke {:.3} -> {:.3}; swings {:.1} -> {:.1}; front movements from the landing on {:.3} -> {:.3} (whole-run peak-to-peak, which the ramp's stroke and the flight set: front {:.3} -> {:.3}, rear {:.3} -> {:.3})",
            m64.second_stroke(1),
            m65.second_stroke(1),
            m64.swings(),
            m65.swings(),
            m64.movement_amplitude(0),
            m65.movement_amplitude(0),
            m64.span(0),
            m65.span(0),
            m64.span(1),
            m65.span(1)
        ),
        ok,
    );
    must_agree.push(ok);
    let fu = get("fuel");
    let (uf, ur) = (fu.response_change(base, 0), fu.response_change(base, 1));
    let ok = uf.max(ur) < 0.05;
    row(
        &mut rows,
        "6.6 fuel free on its 1000 N/m spring",
        "no change observed",
        format!("RMS difference {:.1} % / {:.1} % of the span", 100.0 * uf, 100.0 * ur),
        ok,
    );
    must_agree.push(ok);
    // 6.7 varies the tyres on the model of figure 6.7 (snubbing, enlarged inertia, doubled
    // friction)
    let m65t = get("m65t");
    let (ts, th) = (get("m65t_soft"), get("m65t_stiff"));
    // "lowering the tyre stiffness directly caused additional cylinder movements and larger
    // amplitudes" (the movements' amplitude measured as in 6.5)
    let amp = |r: &Run| r.movement_amplitude(0) + r.movement_amplitude(1);
    let soft_ok = ts.swings() >= m65t.swings() && amp(ts) > amp(m65t);
    row(
        &mut rows,
        "6.7 tyres 400 kN/m (softer), on the figure 6.7 model",
        "more cylinder movements, larger amplitudes",
        format!(
            "swings {:.1} -> {:.1}; movements from the landing on front {:.3} -> {:.3}, rear {:.3} -> {:.3} (whole-run spans {:.3} -> {:.3})",
            m65t.swings(),
            ts.swings(),
            m65t.movement_amplitude(0),
            ts.movement_amplitude(0),
            m65t.movement_amplitude(1),
            ts.movement_amplitude(1),
            m65t.span(0) + m65t.span(1),
            ts.span(0) + ts.span(1)
        ),
        soft_ok,
    );
    // "the rear axle behavior improved without worth-mentioning changes to the front axle ...
    // a tyre stiffness increase even reduces the second compression movement at the rear
    // axle": the front's change measured as 6.6's "no changes can be observed" (RMS
    // difference under 5 % of the span)
    let front_change = (th.span(0) / m65t.span(0) - 1.0).abs();
    let front_rms = th.response_change(m65t, 0);
    let (p2, p2s) = (m65t.second_stroke(1), th.second_stroke(1));
    let stiff_ok = p2s < p2 && front_rms < 0.05;
    row(
        &mut rows,
        "6.7 tyres 1000 kN/m (stiffer), on the figure 6.7 model",
        "the rear improves (less second compression), the front hardly changes",
        format!(
            "rear second compression peak {p2:.3} -> {p2s:.3}; front RMS difference {:.1} % of the span (peak-to-peak change {:.1} %)",
            100.0 * front_rms,
            100.0 * front_change
        ),
        stiff_ok,
    );

    // --- the table ---
    let mut table = String::from("| quantity | thesis (where) | hydronet | agreement |\n|---|---|---|---|\n");
    for r in &rows {
        table.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            r.quantity,
            r.thesis,
            r.hydronet,
            if r.agrees { "yes" } else { "**no**" }
        ));
    }
    print!("{table}");
    assert!(must_agree.iter().all(|&b| b), "a row that agreed no longer does:\n{table}");

    let path = common::root().join("docs/ginaf.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    let (a, b) = (
        doc.find(BEGIN).expect("docs/ginaf.md lacks the fidelity:begin marker"),
        doc.find(END).expect("docs/ginaf.md lacks the fidelity:end marker"),
    );
    let generated = format!("{BEGIN}\n{table}{END}");
    if std::env::var_os("HYDRONET_WRITE_FIDELITY").is_some() {
        let new = format!("{}{generated}{}", &doc[..a], &doc[b + END.len()..]);
        std::fs::write(&path, new).unwrap();
    } else {
        assert_eq!(&doc[a..b + END.len()], generated, "docs/ginaf.md's fidelity table is stale: HYDRONET_WRITE_FIDELITY=1 cargo test --release --locked --test vehicle ginaf_fidelity::");
    }
}
