//! The interconnected axle of issue 21 (networks/interconnected_axle.yaml) against its closed
//! forms: static force, heave and roll stiffness (from the stiffness matrix and from a
//! simulated step), the 3.95x roll ratio of the cross-connection, and the energy its orifices
//! dissipate per cycle.

mod common;
use hydronet::characterize::modes::{modes, Position};
use hydronet::model::{load_circuit, Circuit};
use hydronet::network::CircuitSolver;
use hydronet::sim::{simulate, uniform_times, Drive, Signal, SimOptions};
use std::f64::consts::PI;

// the published figures
const P_S: f64 = 9.25e6;
const V_S: f64 = 1.2e-3;
const N: f64 = 1.4;
const RHO: f64 = 860.0;
const CD: f64 = 0.65;

fn areas() -> (f64, f64, f64) {
    let a_p = PI / 4.0 * 0.110f64.powi(2);
    let a_rod = PI / 4.0 * 0.090f64.powi(2);
    (a_p, a_p - a_rod, a_rod)
}

fn axle() -> Circuit {
    load_circuit(&common::root().join("networks/interconnected_axle.yaml")).unwrap_or_else(|r| panic!("{r}"))
}

/// The same struts, each rod chamber on its own side's accumulator: two independent struts.
fn independent() -> Circuit {
    let text = std::fs::read_to_string(common::root().join("networks/interconnected_axle.yaml")).unwrap();
    let text = text
        .replace("from: left.accumulator, to: right.rod,", "from: left.accumulator, to: left.rod,")
        .replace("from: right.accumulator, to: left.rod,", "from: right.accumulator, to: right.rod,");
    let d = common::temp_dir("independent_axle");
    let c = load_circuit(&common::write(&d, "independent.yaml", &text)).unwrap_or_else(|r| panic!("{r}"));
    let rv = c.branch("left.rod_valve").unwrap();
    assert_eq!(c.nodes[c.branches[rv].to].name, "left.rod");
    let rv = c.branch("right.rod_valve").unwrap();
    assert_eq!(c.nodes[c.branches[rv].to].name, "right.rod");
    c
}

#[test]
fn static_force_is_the_static_pressure_on_the_rod_area() {
    let c = axle();
    let (_, _, a_rod) = areas();
    // the accumulator given by its static gas volume: V0 = V_s p_s / p0
    let acc = c.node("left.accumulator").unwrap();
    let hydronet::model::NodeKind::Accumulator(a) = &c.nodes[acc].kind else { panic!() };
    assert!((a.static_gas_volume() / V_S - 1.0).abs() < 1e-12);
    assert!((a.gas_volume - V_S * P_S / 40e5).abs() < 1e-12);
    let s = CircuitSolver::new(&c).unwrap().solve().unwrap();
    for f in &s.cylinder_force {
        assert!((f / (P_S * a_rod) - 1.0).abs() < 1e-9, "{f}");
    }
    eprintln!("static force {:.2} kN per strut", s.cylinder_force[0] / 1e3);
    let m = modes(&c);
    assert_eq!(m.struts[0].position, Some(Position::Left));
    // the left strut's rod chamber is on the right accumulator
    assert_eq!(m.struts[0].rod_accumulator.as_deref(), Some("right.accumulator"));
    assert!((m.struts[0].force / (P_S * a_rod) - 1.0).abs() < 1e-9);
}

#[test]
fn heave_and_roll_stiffness_and_the_roll_ratio() {
    let (a_p, a_r, a_rod) = areas();
    let k_heave = N * P_S * a_rod * a_rod / V_S;
    let k_roll = N * P_S * (a_p + a_r).powi(2) / V_S;
    let ratio = (a_p + a_r).powi(2) / a_rod.powi(2);
    let m = modes(&axle());
    let get = |m: &hydronet::characterize::modes::Modes, name: &str| {
        m.modes.iter().find(|x| x.name == name).unwrap().stiffness
    };
    eprintln!(
        "heave {:.1} kN/m, roll {:.1} kN/m, ratio {:.3}",
        get(&m, "heave") / 1e3,
        get(&m, "roll") / 1e3,
        get(&m, "roll") / get(&m, "heave")
    );
    assert!((get(&m, "heave") / k_heave - 1.0).abs() < 1e-12);
    assert!((get(&m, "roll") / k_roll - 1.0).abs() < 1e-12);
    assert_eq!(m.modes.len(), 2, "one axle: heave and roll only");
    let mi = modes(&independent());
    assert!((get(&mi, "roll") / k_heave - 1.0).abs() < 1e-12, "independent struts: roll as stiff as heave");
    let r = get(&m, "roll") / get(&mi, "roll");
    assert!((r / ratio - 1.0).abs() < 1e-12);
    assert!((r - 3.95).abs() < 0.005, "{r}");
}

/// Force change per compression after a slow step of `x` (m) in the shape `shape`.
fn stepped_stiffness(c: &Circuit, shape: [f64; 2], x: f64) -> [f64; 2] {
    let drive = Drive {
        cylinders: shape.iter().map(|s| Signal::Step { amplitude: s * x, time: 0.02, rise: 0.1 }).collect(),
        controls: vec![],
    };
    let res = simulate(c, &drive, &uniform_times(0.3, 1e-3), SimOptions::default(), None).unwrap();
    let f = |name: &str| {
        let v = &res.recording.channel(name).unwrap().values;
        v[v.len() - 1] - v[0]
    };
    [f("left.strut.F") / (shape[0] * x), f("right.strut.F") / (shape[1] * x)]
}

#[test]
fn simulated_steps_give_the_closed_form_stiffness() {
    let (a_p, a_r, a_rod) = areas();
    let c = axle();
    let x = 0.1e-3;
    let heave = stepped_stiffness(&c, [1.0, 1.0], x);
    let roll = stepped_stiffness(&c, [1.0, -1.0], x);
    let k_heave = N * P_S * a_rod * a_rod / V_S;
    let k_roll = N * P_S * (a_p + a_r).powi(2) / V_S;
    eprintln!("simulated: heave {:?} kN/m, roll {:?} kN/m", heave.map(|k| k / 1e3), roll.map(|k| k / 1e3));
    // secant over 0.1 mm of a polytrope: (n + 1)/2 dV/V_s above the tangent, 0.13 % at most
    for k in heave {
        assert!((k / k_heave - 1.0).abs() < 3e-3, "{k}");
    }
    for k in roll {
        assert!((k / k_roll - 1.0).abs() < 3e-3, "{k}");
    }
    assert!((roll[0] / heave[0] - 3.95).abs() < 0.02);
}

#[test]
fn energy_per_cycle_is_the_orifice_losses() {
    let (a_p, a_r, _) = areas();
    let c = axle();
    let (x0, f) = (0.02, 1.0);
    let w = 2.0 * PI * f;
    let drive =
        Drive { cylinders: vec![Signal::Sine { amplitude: x0, frequency: f, phase: 0.0 }; 2], controls: vec![] };
    let res = simulate(&c, &drive, &uniform_times(1.0 / f, 1e-3), SimOptions::default(), None).unwrap();
    let work = |name: &str| {
        let v = &res.recording.channel(name).unwrap().values;
        v[v.len() - 1] - v[0]
    };
    let e = work("left.strut.W") + work("right.strut.W");
    // int |v|^3 dt over a cycle of x0 sin(w t) = (8/3) x0^3 w^2; an orifice carrying alpha v
    // dissipates rho alpha^3 |v|^3 / (2 Cd^2 a^2)
    let per_strut = 8.0 / 3.0 * x0.powi(3) * w * w * RHO / (2.0 * CD * CD)
        * (a_p.powi(3) / 80e-6f64.powi(2) + a_r.powi(3) / 40e-6f64.powi(2));
    eprintln!("energy per cycle {e:.2} J, closed form {:.2} J", 2.0 * per_strut);
    assert!((e / (2.0 * per_strut) - 1.0).abs() < 4e-3, "{e}");
}

#[test]
fn strokes_past_the_bump_stop_or_the_gas_volume_are_named_with_the_part_and_the_time() {
    use hydronet::characterize::modes::stroke_warnings;
    let c = axle();
    let (a_p, a_r, _) = areas();
    let times: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
    // heave: a ramp to 130 mm by t = 1 s; the compression stop is at (0.6 - 0.3) 300 mm = 90 mm
    let w = stroke_warnings(&c, &times, |_, t| 0.13 * t);
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].contains(
            "cylinder `left.strut` is driven past its compression bump stop from t = 0.7000 s, up to 40.0 mm beyond it"
        ),
        "{w:?}"
    );
    // roll: the left accumulator takes (A_piston + A_ring) x and runs out of gas at
    // x = V_s / (A_piston + A_ring) = 94.9 mm
    let x_empty = V_S / (a_p + a_r);
    let w = stroke_warnings(&c, &times, |k, t| if k == 0 { 0.1 * t } else { -0.1 * t });
    let t_empty = (x_empty / 0.1 / 0.01).ceil() * 0.01;
    assert!(
        w.iter().any(|m| m.contains(&format!(
            "accumulator `left.accumulator`: the strokes push more oil into it than it has gas from t = {t_empty:.4} s"
        ))),
        "{w:?} {t_empty}"
    );
    assert!(!w.iter().any(|m| m.contains("right.accumulator`:")), "{w:?}");
    // within the stops and the gas: nothing
    assert!(stroke_warnings(&c, &times, |_, t| 0.05 * t).is_empty());
}

/// `hydronet new circuit NAME --template interconnected` scaffolds this axle: every field
/// commented, and the same stiffness matrix and modes as `networks/interconnected_axle.yaml`
/// (a wrong cross-link, area or gas volume in the template changes the roll stiffness); the
/// CLI writes it and `validate` accepts it.
#[test]
fn the_interconnected_template_is_this_axle() {
    use hydronet::templates::{circuit_files_from, CircuitTemplate};
    let files = circuit_files_from("my_axle", CircuitTemplate::Interconnected).unwrap();
    assert_eq!(files.len(), 1);
    for (i, line) in files[0].text.lines().enumerate() {
        let t = line.trim();
        if !(t.is_empty() || t.starts_with('#')) {
            assert!(t.contains(':') && line.contains(" #"), "line {}: `{line}` has no comment", i + 1);
        }
    }
    let d = common::temp_dir("new_interconnected");
    let c = load_circuit(&common::write(&d, "my_axle.yaml", &files[0].text)).unwrap_or_else(|r| panic!("{r}"));
    assert_eq!(c.name, "my_axle");
    let (mine, shipped) = (modes(&c), modes(&axle()));
    assert_eq!(mine.matrix.len(), 2);
    for (a, b) in mine.matrix.iter().flatten().zip(shipped.matrix.iter().flatten()) {
        assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} vs {b}");
    }
    let names: Vec<&str> = mine.modes.iter().map(|m| m.name).collect();
    assert_eq!(names, ["heave", "roll"]);
    let (ok, out) = {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet"))
            .args(["new", "circuit", "cli_axle", "--template", "interconnected"])
            .current_dir(&d)
            .output()
            .unwrap();
        (o.status.success(), String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr))
    };
    assert!(ok, "{out}");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet"))
        .args(["validate", "cli_axle.yaml"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet"))
        .args(["new", "circuit", "x", "--template", "tandem"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(
        !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("interconnected"),
        "an unknown template lists the known ones"
    );
}

/// `hydronet characterize` writes the mode figures to `NAME_modes.csv` (issue 21: they were
/// only printed): heave and roll stiffness at the closed forms, and each mode's damping
/// coefficient at the two printed velocities, positive and growing with velocity (orifice
/// losses grow with the square of the flow, so the secant coefficient grows with speed).
#[test]
fn characterize_writes_the_modes_to_csv() {
    let (a_p, a_r, a_rod) = areas();
    let d = common::temp_dir("modes_csv");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet"))
        .current_dir(common::root())
        .args([
            "characterize",
            "networks/interconnected_axle.yaml",
            "--corner-mass",
            "3000kg",
            "--installation-ratio",
            "1",
            "--steps",
            "9",
            "-o",
        ])
        .arg(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(d.join("interconnected_axle_modes.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(head[..2], ["mode", "stiffness [kN/m]"]);
    assert_eq!(head.len(), 4, "two damping columns: {head:?}");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let get = |name: &str| rows.iter().find(|r| r[0] == name).unwrap_or_else(|| panic!("{name}: {text}"));
    let num = |s: &str| s.parse::<f64>().unwrap();
    let (heave, roll) = (get("heave"), get("roll"));
    assert!((num(heave[1]) * 1e3 / (N * P_S * a_rod * a_rod / V_S) - 1.0).abs() < 1e-6, "{text}");
    assert!((num(roll[1]) * 1e3 / (N * P_S * (a_p + a_r).powi(2) / V_S) - 1.0).abs() < 1e-6, "{text}");
    for r in [heave, roll] {
        let (slow, fast) = (num(r[2]), num(r[3]));
        assert!(slow > 0.0 && fast > slow, "{r:?}");
    }
}
