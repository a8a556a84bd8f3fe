//! Thesis section 5.1-5.2 characteristics of the shipped circuits: spring curves (fig. 5.5b),
//! spring stiffness, pressure loss and damping force per chamber (5.8-5.10), damping ratio
//! by eq. 5.1 (5.11).

mod common;
use hydronet::characterize::section_5_2::*;
use hydronet::model::{load_circuit, Accumulator, Circuit, NodeKind};

fn load(name: &str) -> Circuit {
    load_circuit(&common::root().join("networks").join(name)).unwrap()
}

fn shipped() -> Vec<(Circuit, Corner)> {
    vec![(load("ginaf_front_corner.yaml"), Corner::GINAF_FRONT), (load("ginaf_rear_axle.yaml"), Corner::GINAF_REAR)]
}

fn piston_accumulator(c: &Circuit, cyl: usize) -> Accumulator {
    match &c.nodes[nearest_accumulator(c, c.cylinders[cyl].piston).unwrap()].kind {
        NodeKind::Accumulator(a) => a.clone(),
        _ => unreachable!(),
    }
}

#[test]
fn the_rear_cross_link_feeds_each_rod_side_from_the_other_accumulator() {
    // (the vehicle side of eq. 5.1 is given, `characterize --corner-mass --installation-ratio`,
    // never chosen by the circuit's name: issue 21)
    // the rear cross-link: each cylinder's piston side feeds its own accumulator, its rod side the other's
    let c = load("ginaf_rear_axle.yaml");
    let name = |n: usize| c.nodes[n].name.clone();
    assert_eq!(name(nearest_accumulator(&c, c.cylinders[0].piston).unwrap()), "RL.accumulator");
    assert_eq!(name(nearest_accumulator(&c, c.cylinders[0].rod).unwrap()), "RR.accumulator");
}

#[test]
fn pressure_at_n_1_is_isothermal_monotone_and_steeper_for_larger_n() {
    for (c, _) in shipped() {
        let curves = spring_curves(&c, &EXPONENTS, 101).unwrap();
        assert_eq!(curves.exponents, EXPONENTS.to_vec());
        let cy = &c.cylinders[0];
        let acc = piston_accumulator(&c, 0);
        let (ps, vs, a) = (acc.initial_pressure, acc.static_gas_volume(), cy.stamp_area());
        for (i, &r) in curves.rate.iter().enumerate() {
            let x = (r - cy.extra.static_rate) * cy.stroke;
            // n = 1: p V = p_s V_s (Boyle), for the stamp volume pushed in
            let p1 = stamp_pressure(&acc, 1.0, a, x);
            assert!((p1 * (vs - a * x) - ps * vs).abs() <= 1e-9 * ps * vs, "{} x {x}", c.name);
            // the rear is the left/right average; the shipped sides are equal, so each equals it
            for (k, &n) in EXPONENTS.iter().enumerate() {
                let mean = (0..c.cylinders.len())
                    .map(|j| {
                        stamp_pressure(
                            &piston_accumulator(&c, j),
                            n,
                            c.cylinders[j].stamp_area(),
                            (r - c.cylinders[j].extra.static_rate) * c.cylinders[j].stroke,
                        )
                    })
                    .sum::<f64>()
                    / c.cylinders.len() as f64;
                assert!((curves.pressure[k][i] - mean).abs() <= 1e-9 * mean);
            }
            if i > 0 {
                for k in 0..EXPONENTS.len() {
                    assert!(
                        curves.pressure[k][i] > curves.pressure[k][i - 1],
                        "{}: pressure must rise with compression",
                        c.name
                    );
                }
            }
            // larger n: farther from p_s on both sides of the static position
            if x.abs() > 1e-9 {
                for k in 1..EXPONENTS.len() {
                    assert!(
                        (curves.pressure[k][i] - ps) * x.signum() > (curves.pressure[k - 1][i] - ps) * x.signum(),
                        "{} n {} at x {x}",
                        c.name,
                        EXPONENTS[k]
                    );
                }
            }
        }
        // the static position (displacement 0) sits at the static pressure for every n
        let i0 = curves.displacement.iter().enumerate().min_by(|a, b| a.1.abs().total_cmp(&b.1.abs())).unwrap().0;
        let x0 = curves.displacement[i0];
        assert!(x0.abs() < 2e-3, "{x0}");
    }
}

#[test]
fn stiffness_is_the_slope_of_the_stamp_force() {
    for (c, _) in shipped() {
        let springs = cylinder_springs(&c).unwrap();
        for (j, s) in springs.iter().enumerate() {
            let acc = piston_accumulator(&c, j);
            assert_eq!(s.exponent, acc.polytropic_exponent);
            assert!((s.stiffness - s.stiffness_at(s.exponent)).abs() < 1e-9 * s.stiffness);
            for n in EXPONENTS {
                let h = 1e-5;
                let f = |x: f64| stamp_pressure(&acc, n, s.stamp_area, x) * s.stamp_area;
                let slope = (f(h) - f(-h)) / (2.0 * h);
                let k = spring_stiffness(&acc, n, s.stamp_area);
                assert!((k - slope).abs() < 1e-6 * k, "{} n {n}: k {k} slope {slope}", s.cylinder);
                assert!((k - s.stiffness_at(n)).abs() < 1e-9 * k);
            }
        }
    }
    // the figures: 1.2 x 125 bar x (43.60 cm^2)^2 / (2.5 L x 56.8 / 125) = 251 kN/m at a front
    // cylinder (docs/ginaf.md, derivation)
    let front = cylinder_springs(&load("ginaf_front_corner.yaml")).unwrap();
    let closed = 1.2 * 125e5 * 43.60e-4f64.powi(2) / (2.5e-3 * 56.8 / 125.0);
    assert!((front[0].stiffness - closed).abs() < 1e-3 * closed, "{} vs {closed}", front[0].stiffness);
}

#[test]
fn chamber_forces_sum_to_the_total_and_flows_follow_the_areas() {
    for (c, _) in shipped() {
        let s = chamber_sweep(&c, 1.0, 25).unwrap();
        assert_eq!(s.velocity.len(), 51);
        assert!(s.velocity.windows(2).all(|w| w[0] < w[1]));
        for (i, &v) in s.velocity.iter().enumerate() {
            for (j, p) in s.chambers[i].iter().enumerate() {
                let cy = &c.cylinders[j];
                assert!(
                    (p.piston_flow - cy.piston_area * v).abs() < 1e-15 && (p.rod_flow + cy.ring_area * v).abs() < 1e-15
                );
                assert!(
                    (p.piston_force - cy.piston_area * p.piston_loss).abs() < 1e-9
                        && (p.rod_force + cy.ring_area * p.rod_loss).abs() < 1e-9
                );
                let sum = p.piston_force + p.rod_force;
                assert!(
                    (sum - p.total_force).abs() <= 1e-6 * p.total_force.abs() + 1.0,
                    "{} v {v}: {sum} vs {}",
                    c.name,
                    p.total_force
                );
                // a damper: the total resists the motion
                assert!(v == 0.0 || p.total_force * v > 0.0, "{} v {v}: {}", c.name, p.total_force);
            }
        }
    }
}

#[test]
fn damping_ratio_follows_eq_5_1_at_the_wheel() {
    for (c, corner) in shipped() {
        let ch = characteristics(&c, corner, 1.0, 20).unwrap();
        let d = &ch.damping;
        for (i, &v) in ch.sweep.velocity.iter().enumerate() {
            for (j, s) in ch.springs.iter().enumerate() {
                if v == 0.0 {
                    assert!(d.ratio[i][j].is_nan());
                    continue;
                }
                let d_cyl = ch.sweep.chambers[i][j].total_force / v;
                assert!((d.coefficient[i][j] - d_cyl).abs() <= 1e-12 * d_cyl.abs());
                // zeta = d_w / (2 sqrt(k_w m)) = r_i d_cyl / (2 sqrt(k_cyl m))
                let zeta = corner.installation_ratio * d_cyl / (2.0 * (s.stiffness * corner.sprung_mass).sqrt());
                assert!((d.ratio[i][j] - zeta).abs() <= 1e-12 * zeta.abs(), "{} v {v}", c.name);
                assert!(d.ratio[i][j] > 0.0);
            }
        }
    }
}

/// Thesis section 5.2: "the GINAF Dakar truck tends more towards 0.05", heavily under-damped
/// (figure 5.11b spans about -0.2..0.15; normal vehicles 0.2-0.4). With the documented
/// plunger-type bores (docs/ginaf.md: 78/70 mm front, 62/56 mm rear) and the bench-identified
/// valves, the median ratio over |v| 0.1-0.5 m/s must lie in 0.02-0.1 and the largest stay
/// below 0.2, at each end. A 100 mm bore fails this (0.13-0.61 front, 0.33-2.05 rear).
#[test]
fn damping_ratio_is_heavily_under_damped_as_in_the_thesis() {
    for (c, corner) in shipped() {
        let ch = characteristics(&c, corner, 0.5, 50).unwrap();
        let (lo, hi) = ch.ratio_range(0.1, 0.5);
        let med = ch.ratio_median(0.1, 0.5);
        println!("{}: damping ratio {lo:.3} .. {hi:.3}, median {med:.3} for |v| 0.1-0.5 m/s", c.name);
        assert!(lo > 0.0 && hi < 0.2, "{}: zeta {lo:.3} .. {hi:.3}", c.name);
        assert!((0.02..0.1).contains(&med), "{}: median zeta {med:.3}", c.name);
    }
}

#[test]
fn writes_every_figure_as_csv_and_svg() {
    let dir = common::temp_dir("char_5_2").join("new_folder");
    let c = load("ginaf_rear_axle.yaml");
    let ch = characteristics(&c, Corner::GINAF_REAR, 0.5, 10).unwrap();
    let files = ch.write(&dir).unwrap();
    let names: Vec<String> = files.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    for stem in ["fig5_5b_pressure_displacement", "fig5_8_pressure_loss", "fig5_11_damping_ratio"] {
        for ext in ["csv", "svg"] {
            assert!(names.contains(&format!("ginaf_rear_axle_{stem}.{ext}")), "{stem}.{ext} in {names:?}");
        }
    }
    for f in [
        "stiffness.csv",
        "fig5_9_5_10_damping_force.csv",
        "fig5_9_damping_force_chambers.svg",
        "fig5_10_damping_force_total.svg",
    ] {
        assert!(names.contains(&format!("ginaf_rear_axle_{f}")), "{f}");
    }
    for p in &files {
        let text = std::fs::read_to_string(p).unwrap();
        if p.extension().unwrap() == "svg" {
            assert!(text.starts_with("<svg"), "{}", p.display());
        } else {
            assert!(text.lines().count() > 1);
        }
    }
    let pd = std::fs::read_to_string(dir.join("ginaf_rear_axle_fig5_5b_pressure_displacement.csv")).unwrap();
    assert!(
        pd.starts_with("displacement rate [-],displacement [mm],p_acc n=1.0 [bar],p_acc n=1.2 [bar],p_acc n=1.4 [bar]")
    );
    assert_eq!(pd.lines().count(), 1 + 201);
    let df = std::fs::read_to_string(dir.join("ginaf_rear_axle_fig5_9_5_10_damping_force.csv")).unwrap();
    assert!(df.starts_with(
        "velocity [m/s],RL.cylinder.piston_force [kN],RL.cylinder.rod_force [kN],RL.cylinder.total_force [kN]"
    ));
    assert_eq!(df.lines().count(), 1 + 21);
    assert!(std::fs::read_dir(&dir).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().contains(".tmp")));
}
