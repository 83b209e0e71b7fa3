//! The matching on two axles (docs/model.md §10.7, §10.8) against answers computed here: the
//! initial selection from the paper's formulas per axle, each sweep's grid around the axle's
//! current design, a map's start equal to the stages' start bit for bit, and decoupled
//! axles (DI = 1, no seat, two copies of one corner) finding the same stiffness range on the
//! front road and on the delayed rear one.

use std::path::Path;
use std::sync::atomic::AtomicU64;

use suspviz::two_axle::{Axle, VehiclePlan, VehicleStudy, map_designs, sweep_points};
use suspviz::{AnyScenario, Stage, VehicleScenario, parse_any};

fn scenario(text: &str) -> VehicleScenario {
    match parse_any(Path::new("test.toml"), text).expect("the scenario is valid") {
        AnyScenario::TwoAxle(s) => *s,
        AnyScenario::Quarter(_) => panic!("a two-axle scenario"),
    }
}

/// A short truck: the shipped truck's figures on a short random road.
fn truck(plan: &str) -> String {
    format!(
        r#"
name = "t"
[vehicle]
layout = "two_axle"
wheelbase_m = 4.5
[vehicle.empty]
front_axle_load_kg = 4300.0
rear_axle_load_kg = 2700.0
pitch_radius_of_gyration_m = 1.7
[vehicle.full]
front_axle_load_kg = 6500.0
rear_axle_load_kg = 11500.0
pitch_radius_of_gyration_m = 1.5
[axle.front]
unsprung_mass_kg = 350.0
tire_stiffness_n_per_mm = 900.0
tire_damping_ns_per_mm = 1.0
travel_mm = 190.0
[axle.rear]
unsprung_mass_kg = 650.0
tire_stiffness_n_per_mm = 1800.0
tire_damping_ns_per_mm = 2.0
travel_mm = 150.0
[seat]
x_from_front_axle_m = -0.4
mass_kg = 100.0
stiffness_n_per_mm = 10.0
damping_ns_per_mm = 0.8
[road]
kind = "random"
grade = "C"
duration_s = 8.0
[run]
speeds_kmh = [20.0, 40.0]
warmup_s = 1.0
dt_s = 0.0007
seeds = [1, 2]
[initial]
front_frequency_hz = 1.7
rear_frequency_hz = 1.9
front_damping_ratio = 0.3
rear_damping_ratio = 0.35
{plan}
"#
    )
}

const MATCHING: &str = r#"
[matching]
stiffness_coefficients = [0.7, 1.0, 1.3]
damping_coefficients = [0.8, 1.0, 1.5]
ratios = [1.0, 2.0]
"#;

#[test]
fn the_initial_selection_is_the_papers_formulas_per_axle() {
    let s = scenario(&truck(MATCHING));
    let i = s.initial.expect("[initial] is read");
    // Each axle's full-load sprung mass per corner: half its axle load less a corner's
    // unsprung mass.
    for (a, ms, f, zeta) in [
        (Axle::Front, 6500.0 / 2.0 - 350.0, 1.7, 0.3),
        (Axle::Rear, 11500.0 / 2.0 - 650.0, 1.9, 0.35),
    ] {
        let w = 2.0 * std::f64::consts::PI * f;
        let k0 = ms * w * w;
        let c0 = 2.0 * zeta * (k0 * ms).sqrt();
        let got = i.get(a);
        assert!(
            ((got.stiffness_n_per_m - k0) / k0).abs() < 1e-12,
            "{a:?}: k0 {} against m(2πf)² = {k0}",
            got.stiffness_n_per_m
        );
        assert!(
            ((got.damping_ns_per_m - c0) / c0).abs() < 1e-12,
            "{a:?}: c0 {} against 2ζ·sqrt(k0·m) = {c0}",
            got.damping_ns_per_m
        );
    }
    // The stages start there, ratio 1, on both axles.
    for a in Axle::ALL {
        let d = s.designs.get(a);
        assert_eq!(d.stiffness_n_per_m, i.get(a).stiffness_n_per_m);
        assert_eq!(d.tension_damping_ns_per_m, i.get(a).damping_ns_per_m);
        assert_eq!(d.compression_damping_ns_per_m, i.get(a).damping_ns_per_m);
    }
    // The default order: the rear first.
    let VehiclePlan::Matching(m) = &s.plan else {
        panic!("a matching plan")
    };
    assert_eq!(m.axles, [Axle::Rear, Axle::Front]);
}

#[test]
fn six_sweeps_each_from_the_choice_before_on_its_own_axle() {
    let s = scenario(&truck(MATCHING));
    let study = VehicleStudy::run(&s, &|_| {}, &AtomicU64::new(0));
    let m = study.matched.as_ref().expect("the stages ran");
    let order: Vec<(Stage, Axle)> = m.stages.iter().map(|st| (st.stage, st.axle())).collect();
    assert_eq!(
        order,
        [
            (Stage::Stiffness, Axle::Rear),
            (Stage::Stiffness, Axle::Front),
            (Stage::Damping, Axle::Rear),
            (Stage::Damping, Axle::Front),
            (Stage::Ratio, Axle::Rear),
            (Stage::Ratio, Axle::Front),
        ]
    );
    let VehiclePlan::Matching(plan) = &s.plan else {
        unreachable!()
    };
    let mut current = s.designs;
    for st in &m.stages {
        // The grid is built from the swept axle's current design; the other axle is as it is.
        let (grid, start) = sweep_points(plan, st.stage, st.axle(), &current);
        assert_eq!(start, st.start);
        let other = match st.axle() {
            Axle::Front => Axle::Rear,
            Axle::Rear => Axle::Front,
        };
        for ((coefficient, d), p) in grid.iter().zip(&st.points) {
            assert_eq!(*coefficient, p.coefficient);
            assert_eq!(*d, p.designs);
            assert_eq!(p.designs.get(other), current.get(other));
        }
        let swept = st.param.param;
        let base = swept.value(current.get(st.axle()));
        for p in &st.points {
            let v = swept.value(p.designs.get(st.axle()));
            let expect = match st.stage {
                Stage::Ratio => p.coefficient,
                _ => base * p.coefficient,
            };
            assert!(
                (v - expect).abs() <= 1e-12 * expect.abs(),
                "{}: {v} against {expect}",
                st.title()
            );
        }
        // The chosen point is feasible where any is, with the lowest objective.
        let chosen = st.chosen_point();
        if st.any_feasible {
            assert!(chosen.feasible);
            for p in st.points.iter().filter(|p| p.feasible) {
                assert!(chosen.objective <= p.objective);
            }
        }
        // The start point's objective is the sum of its weights over their sum: 1.
        assert!((st.start_point().objective - 1.0).abs() < 1e-12);
        current = chosen.designs;
    }
    assert_eq!(m.designs, current);
}

#[test]
fn a_maps_start_is_the_stages_start_bit_for_bit() {
    let plan = format!(
        "{MATCHING}\n[map]\nx = \"front_stiffness\"\ny = \"rear_stiffness\"\nx_coefficients = [0.8, 1.0]\ny_coefficients = [1.0, 1.2]\n"
    );
    // The map alone (around the initial selection) and the stages alone.
    let map_only = scenario(&truck(
        "[map]\nx = \"front_stiffness\"\ny = \"rear_stiffness\"\nx_coefficients = [0.8, 1.0]\ny_coefficients = [1.0, 1.2]\n",
    ));
    let stages = scenario(&truck(MATCHING));
    let a = VehicleStudy::run(&map_only, &|_| {}, &AtomicU64::new(0));
    let b = VehicleStudy::run(&stages, &|_| {}, &AtomicU64::new(0));
    let (map, _) = a.map.as_ref().expect("the map ran");
    let first = &b.matched.as_ref().unwrap().stages[0];
    let (mp, sp) = (map.start_point(), first.start_point());
    assert_eq!((mp.coefficient, mp.y_coefficient), (1.0, Some(1.0)));
    assert_eq!(mp.designs, sp.designs, "the same design");
    assert_eq!(mp.designs, stages.designs, "the initial selection");
    for (x, y) in mp.cells.iter().zip(&sp.cells) {
        assert_eq!(x.stats, y.stats, "{} km/h, seed {}", x.speed_kmh, x.seed);
    }
    // With the stages, the map is drawn around their choice, and shows their path.
    let both = scenario(&truck(&plan));
    let (designs, start) = map_designs(
        both.map.as_ref().unwrap(),
        both.initial.as_ref().unwrap(),
        &both.designs,
    );
    assert_eq!(designs[start].2, both.designs);
}

#[test]
fn decoupled_axles_find_the_same_stiffness_range_on_both_roads() {
    // Two copies of one corner: equal axle loads put the centre of gravity midway, and
    // r = L/2 makes r² = a·b (DI = 1); no seat, the body's comfort.
    let text = r#"
name = "decoupled"
[vehicle]
layout = "two_axle"
wheelbase_m = 4.0
[vehicle.empty]
front_axle_load_kg = 2400.0
rear_axle_load_kg = 2400.0
pitch_radius_of_gyration_m = 2.0
[vehicle.full]
front_axle_load_kg = 6000.0
rear_axle_load_kg = 6000.0
pitch_radius_of_gyration_m = 2.0
[axle.front]
unsprung_mass_kg = 300.0
tire_stiffness_n_per_mm = 1000.0
travel_mm = 120.0
[axle.rear]
unsprung_mass_kg = 300.0
tire_stiffness_n_per_mm = 1000.0
travel_mm = 120.0
[road]
kind = "random"
grade = "C"
duration_s = 60.0
[run]
speeds_kmh = [30.0]
warmup_s = 2.0
dt_s = 0.0008
seeds = [1]
[initial]
front_frequency_hz = 1.8
rear_frequency_hz = 1.8
damping_ratio = 0.3
[matching]
stiffness_coefficients = { from = 0.5, to = 4.0, step = 0.1 }
damping_coefficients = [1.0]
ratios = [1.0]
objective = "body"
"#;
    let s = scenario(text);
    assert!(s.vehicle.seat.is_none());
    let study = VehicleStudy::run(&s, &|_| {}, &AtomicU64::new(0));
    let m = study.matched.as_ref().unwrap();
    let range = |a: Axle| {
        let st = m
            .stages
            .iter()
            .find(|st| st.stage == Stage::Stiffness && st.axle() == a)
            .unwrap();
        assert_eq!(st.ranges.len(), 1, "{}: one feasible range", st.title());
        st.ranges[0]
    };
    let (f, r) = (range(Axle::Front), range(Axle::Rear));
    eprintln!("front {f:?}\nrear {r:?}");
    assert!(
        f.low_limit.is_some() && f.high_limit.is_some(),
        "a limit sets both edges, not the grid's ends: {f:?}"
    );
    let k0 = s.initial.unwrap().front.stiffness_n_per_m / 1e3;
    let step = 0.1 * k0;
    // Both edges within a grid step of each other: the same corner on the same road, the
    // rear's L/v later.
    for (ef, er, which) in [(f.low, r.low, "low"), (f.high, r.high, "high")] {
        assert!(
            (ef - er).abs() < step,
            "{which} edge: front {ef:.1} N/mm, rear {er:.1} N/mm (grid step {step:.1})"
        );
    }
    // The limits that set them are the same, each on its own axle.
    let axle_of = |l: Option<suspviz::two_axle::VehicleLimit>| l.map(|l| l.describe());
    assert_eq!(
        axle_of(f.low_limit).map(|d| d.replace("front", "AXLE")),
        axle_of(r.low_limit).map(|d| d.replace("rear", "AXLE"))
    );
}

#[test]
fn the_design_evaluated_at_the_end_is_the_last_sweeps_choice_bit_for_bit() {
    let s = scenario(&truck(MATCHING));
    let study = VehicleStudy::run(&s, &|_| {}, &AtomicU64::new(0));
    let last = study.matched.as_ref().unwrap().stages.last().unwrap();
    let evaluated = VehicleScenario {
        designs: study.design(&s),
        ..s.clone()
    };
    let (o, _) = suspviz::two_axle::evaluate(&evaluated, &|_| {}, None).unwrap();
    let chosen = last.chosen_point();
    assert_eq!(chosen.designs, evaluated.designs);
    assert_eq!(o.cells.len(), chosen.cells.len());
    for (a, b) in o.cells.iter().zip(&chosen.cells) {
        // Run in a batch of two lanes, or among the sweep's points: the same bits.
        assert_eq!(a.stats, b.stats, "{} km/h, seed {}", a.speed_kmh, a.seed);
        assert_eq!(a.margins, b.margins);
    }
}
