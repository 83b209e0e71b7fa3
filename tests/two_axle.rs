//! The two-axle vehicle (docs/model.md §10) against exact and independent answers: static
//! equilibrium, the textbook bounce and pitch frequencies, an eigen-solve written here, the
//! decoupled axles against suspviz's own quarter car, energy in free decay, the rear wheel's
//! road, a rigid seat, and the stationary RMS by quadrature against long simulations.

use std::sync::Arc;

use nalgebra::{Complex, DMatrix, DVector};
use suspviz::physics::{
    Corner, DamageCount, Grade, Load, RoadGen, RoadKind, RoadStep, RoadTape, RunSpec, Sim,
    SimConfig, SimError, Stop, Suspension, wk_magnitude_analog,
};
use suspviz::two_axle::{
    Axle, AxleCorner, AxleDesigns, AxleLoads, DelayLine, ModeLabel, PerLoad, PitchPlane, Seat,
    TwoAxle, VehicleRun, VehicleSim, VehicleTraceBlock, check_vehicle, stationary_vehicle_at,
    stationary_vehicle_on,
};

const G: f64 = 9.81;

/// A two-axle truck with the figures of the two-axle issue's example keys (the shipped
/// scenarios/truck_two_axle.toml differs: 6.5 t front and 11.5 t rear full, 190 mm of travel
/// at the front).
fn truck(seat: bool) -> TwoAxle {
    TwoAxle {
        wheelbase_m: 4.5,
        loads: PerLoad::new(
            AxleLoads {
                front_axle_load_kg: 4300.0,
                rear_axle_load_kg: 2700.0,
                pitch_radius_of_gyration_m: 1.7,
            },
            AxleLoads {
                front_axle_load_kg: 6400.0,
                rear_axle_load_kg: 11600.0,
                pitch_radius_of_gyration_m: 1.5,
            },
        ),
        front: AxleCorner {
            unsprung_mass_kg: 350.0,
            tire_stiffness_n_per_m: 900e3,
            tire_damping_ns_per_m: 1e3,
            travel_m: 0.11,
            corner: Corner::default(),
        },
        rear: AxleCorner {
            unsprung_mass_kg: 650.0,
            tire_stiffness_n_per_m: 1800e3,
            tire_damping_ns_per_m: 2e3,
            travel_m: 0.15,
            corner: Corner::default(),
        },
        seat: seat.then_some(Seat {
            x_from_front_axle_m: -0.4,
            mass_kg: 100.0,
            stiffness_n_per_m: 10e3,
            damping_ns_per_m: 800.0,
        }),
    }
}

fn designs() -> AxleDesigns {
    AxleDesigns {
        front: Suspension {
            stiffness_n_per_m: 260e3,
            tension_damping_ns_per_m: 16e3,
            compression_damping_ns_per_m: 8e3,
        },
        rear: Suspension {
            stiffness_n_per_m: 700e3,
            tension_damping_ns_per_m: 30e3,
            compression_damping_ns_per_m: 15e3,
        },
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn static_equilibrium_reproduces_the_weighed_axle_loads() {
    for seat in [false, true] {
        let v = truck(seat);
        v.validate().unwrap();
        for load in Load::BOTH {
            let f = v.static_forces(&designs(), load);
            let l = v.loads[load];
            // Both tires of an axle carry the axle's load as weighed.
            assert!(
                rel(f.front_tire_n, l.front_axle_load_kg * G) < 1e-9,
                "{f:?}"
            );
            assert!(rel(f.rear_tire_n, l.rear_axle_load_kg * G) < 1e-9, "{f:?}");
            // The springs carry the sprung loads: the axle loads less the unsprung masses.
            let front_sprung = l.front_axle_load_kg - 700.0;
            assert!(rel(f.front_suspension_n, front_sprung * G) < 1e-9);
            let b = v.body(load);
            // The whole sprung mass's centre of gravity is where the loads put it, and the
            // body without the seat keeps the whole's first and second moments.
            assert!(
                rel(
                    b.sprung_mass_kg,
                    l.front_axle_load_kg + l.rear_axle_load_kg - 700.0 - 1300.0
                ) < 1e-12
            );
            if let Some(s) = v.seat {
                let moment = b.body_mass_kg * b.body_cg_from_front_axle_m
                    + s.mass_kg * s.x_from_front_axle_m;
                assert!(rel(moment, b.sprung_mass_kg * b.cg_from_front_axle_m) < 1e-12);
                let a = b.cg_from_front_axle_m;
                let inertia = b.body_pitch_inertia_kg_m2
                    + b.body_mass_kg * (b.body_cg_from_front_axle_m - a).powi(2)
                    + s.mass_kg * (s.x_from_front_axle_m - a).powi(2);
                assert!(rel(inertia, b.pitch_inertia_kg_m2) < 1e-12);
            }
        }
    }
}

/// The textbook pitch-plane car: m = 1600 kg, front springs 2 × 19 kN/m, rear 2 × 17 kN/m,
/// L = 2.9 m, the centre of gravity 1.6 m ahead of the rear axle, r = 0.95 m, rigid tires,
/// no damping: bounce 1.0655 Hz, pitch 1.6303 Hz.
#[test]
fn the_textbook_car_bounces_at_1_0655_and_pitches_at_1_6303_hz() {
    let (m, l, b) = (1600.0, 2.9, 1.6);
    let mu = 30.0;
    let front_sprung = m * b / l;
    let corner = |mu: f64| AxleCorner {
        unsprung_mass_kg: mu,
        tire_stiffness_n_per_m: 1e12,
        tire_damping_ns_per_m: 0.0,
        travel_m: 0.1,
        corner: Corner::default(),
    };
    let loads = AxleLoads {
        front_axle_load_kg: front_sprung + 2.0 * mu,
        rear_axle_load_kg: m - front_sprung + 2.0 * mu,
        pitch_radius_of_gyration_m: 0.95,
    };
    let v = TwoAxle {
        wheelbase_m: l,
        loads: PerLoad::new(loads, loads),
        front: corner(mu),
        rear: corner(mu),
        seat: None,
    };
    let d = AxleDesigns {
        front: Suspension::symmetric(19e3, 0.0),
        rear: Suspension::symmetric(17e3, 0.0),
    };
    let plane = PitchPlane::new(&v, &d, Load::Full);
    let bounce = plane.mode(ModeLabel::Bounce).unwrap();
    let pitch = plane.mode(ModeLabel::Pitch).unwrap();
    assert!((bounce.frequency_hz - 1.0655).abs() < 5e-5, "{bounce:?}");
    assert!((pitch.frequency_hz - 1.6303).abs() < 5e-5, "{pitch:?}");
    assert!(
        bounce.damping_ratio.abs() < 1e-6 && pitch.damping_ratio.abs() < 1e-6,
        "undamped: {bounce:?} {pitch:?}"
    );
    // The nodes: bounce's far outside the wheelbase, pitch's near the centre of gravity.
    let (nb, np) = (
        bounce.node_from_front_axle_m.unwrap(),
        pitch.node_from_front_axle_m.unwrap(),
    );
    assert!(!(0.0..=l).contains(&nb), "bounce node {nb}");
    assert!((0.0..=l).contains(&np), "pitch node {np}");
    // Rigid tires: each node from the 2-DOF shapes written out here.
    let (kf, kr, a) = (38e3, 34e3, l - b);
    let inertia = m * 0.95 * 0.95;
    for (mode, node) in [(bounce, nb), (pitch, np)] {
        let w2 = (std::f64::consts::TAU * mode.frequency_hz).powi(2);
        // (kf + kr − m·w²)·z + (kf·a − kr·b)·θ = 0 with θ nose up and the front at +a·θ.
        let ratio = -(kf * a - kr * b) / (kf + kr - m * w2);
        let _ = inertia;
        assert!(
            (node - (a + ratio)).abs() < 1e-3,
            "node {node} vs {}",
            a + ratio
        );
    }
}

/// An independent eigen-solve: M, C, K written here from the equations of §10 (not from
/// suspviz's matrices) for the truck with its seat, both loads.
#[test]
fn modal_frequencies_agree_with_an_eigen_solve_written_here() {
    let v = truck(true);
    let d = designs();
    for load in Load::BOTH {
        let l = v.loads[load];
        let (mf, mr) = (l.front_axle_load_kg - 700.0, l.rear_axle_load_kg - 1300.0);
        let m = mf + mr;
        let a = 4.5 * mr / m;
        let i_total = m * l.pitch_radius_of_gyration_m.powi(2);
        let (ms, xs) = (100.0, -0.4);
        let mb = m - ms;
        let xb = (m * a - ms * xs) / mb;
        let ib = i_total - mb * (xb - a).powi(2) - ms * (xs - a).powi(2);
        // Coordinates: body heave at its CG, pitch (nose up), front wheel, rear wheel, seat.
        let mut mm = DMatrix::<f64>::zeros(5, 5);
        for (i, x) in [mb, ib, 700.0, 1300.0, ms].into_iter().enumerate() {
            mm[(i, i)] = x;
        }
        let mut kk = DMatrix::<f64>::zeros(5, 5);
        let mut cc = DMatrix::<f64>::zeros(5, 5);
        let mut add = |e: [f64; 5], k: f64, c: f64| {
            for i in 0..5 {
                for j in 0..5 {
                    kk[(i, j)] += k * e[i] * e[j];
                    cc[(i, j)] += c * e[i] * e[j];
                }
            }
        };
        let cf = 0.5 * (16e3 + 8e3);
        let cr = 0.5 * (30e3 + 15e3);
        add([1.0, xb, -1.0, 0.0, 0.0], 2.0 * 260e3, 2.0 * cf);
        add([1.0, xb - 4.5, 0.0, -1.0, 0.0], 2.0 * 700e3, 2.0 * cr);
        add([0.0, 0.0, 1.0, 0.0, 0.0], 1800e3, 2e3);
        add([0.0, 0.0, 0.0, 1.0, 0.0], 3600e3, 4e3);
        add([-1.0, -(xb - xs), 0.0, 0.0, 1.0], 10e3, 800.0);
        let minv = mm.clone().try_inverse().unwrap();
        let mut s = DMatrix::<f64>::zeros(10, 10);
        s.view_mut((0, 5), (5, 5)).fill_with_identity();
        s.view_mut((5, 0), (5, 5)).copy_from(&(-&minv * &kk));
        s.view_mut((5, 5), (5, 5)).copy_from(&(-&minv * &cc));
        let mut mine: Vec<f64> = s
            .complex_eigenvalues()
            .iter()
            .filter(|l| l.im > 0.0)
            .map(|l| l.norm() / std::f64::consts::TAU)
            .collect();
        mine.sort_by(f64::total_cmp);
        let modes = PitchPlane::new(&v, &d, load).modes();
        assert_eq!(modes.len(), 5, "{modes:?}");
        let mut theirs: Vec<f64> = modes.iter().map(|m| m.frequency_hz).collect();
        theirs.sort_by(f64::total_cmp);
        assert_eq!(
            mine.len(),
            5,
            "every mode of the truck oscillates: {mine:?}"
        );
        for (x, y) in mine.iter().zip(&theirs) {
            assert!(rel(*y, *x) < 1e-9, "{load:?}: {theirs:?} vs {mine:?}");
        }
        // Labels by eigenvector: each wheel hop is the hop of its own (heavier, stiffer) axle.
        let hop = |label| {
            modes
                .iter()
                .find(|m| m.label == label)
                .unwrap()
                .frequency_hz
        };
        let (f_front, f_rear) = (hop(ModeLabel::FrontWheelHop), hop(ModeLabel::RearWheelHop));
        let uncoupled = |k: f64, mu: f64| (k / mu).sqrt() / std::f64::consts::TAU;
        assert!(
            rel(f_front, uncoupled(900e3 + 260e3, 350.0)) < 0.15,
            "{f_front}"
        );
        assert!(
            rel(f_rear, uncoupled(1800e3 + 700e3, 650.0)) < 0.15,
            "{f_rear}"
        );
        assert!(hop(ModeLabel::Seat) < 3.0 && hop(ModeLabel::Bounce) < 3.0);
    }
}

/// Every root of the state matrix is in one mode, an overdamped mode's two included even
/// when they move different coordinates most: each mode is `s² + 2ζω·s + ω²`, so the modes'
/// `2ζω` sum to minus the trace of the state matrix and their `ω²` multiply to its
/// determinant. The design is where the shipped truck's stages end (the rear damped hard):
/// at full load a pair of real roots there moves the pitch most in one and the rear wheel in
/// the other.
#[test]
fn every_root_is_in_one_mode_overdamped_pairs_included() {
    let v = truck(true);
    let d = AxleDesigns {
        front: Suspension {
            stiffness_n_per_m: 182e3,
            tension_damping_ns_per_m: 25.6e3,
            compression_damping_ns_per_m: 25.6e3,
        },
        rear: Suspension {
            stiffness_n_per_m: 436e3,
            tension_damping_ns_per_m: 75.5e3,
            compression_damping_ns_per_m: 75.5e3,
        },
    };
    let mut overdamped = 0;
    for load in Load::BOTH {
        let plane = PitchPlane::new(&v, &d, load);
        let a = plane.state_matrix();
        let modes = plane.modes();
        assert_eq!(modes.len(), 5, "{load:?}: {modes:?}");
        let mut labels: Vec<_> = modes.iter().map(|m| m.label).collect();
        labels.dedup();
        assert_eq!(labels.len(), 5, "one mode per label: {modes:?}");
        let w = |m: &suspviz::two_axle::VehicleMode| m.frequency_hz * std::f64::consts::TAU;
        let sum: f64 = modes.iter().map(|m| 2.0 * m.damping_ratio * w(m)).sum();
        assert!(
            rel(sum, -a.trace()) < 1e-9,
            "{load:?}: Σ2ζω {sum} vs −tr {}",
            -a.trace()
        );
        let log_prod: f64 = modes.iter().map(|m| 2.0 * w(m).ln()).sum();
        let log_det = a.clone().determinant().abs().ln();
        assert!(
            (log_prod - log_det).abs() < 1e-9 * log_det.abs(),
            "{load:?}: Σ ln ω² {log_prod} vs ln|det| {log_det}"
        );
        for m in &modes {
            if matches!(m.label, ModeLabel::Bounce | ModeLabel::Pitch) {
                assert!(
                    m.node_from_front_axle_m.is_some(),
                    "a body mode's node: {m:?}"
                );
            }
        }
        overdamped += modes.iter().filter(|m| m.overdamped).count();
    }
    assert!(overdamped > 0, "the design has an overdamped mode to pair");
}

/// Proportional damping, `C = β·K` (every damper β times its spring, the tires' and the
/// seat's too): the modes are the undamped ones, each mode `i` with `ω_i` and `ζ_i = β·ω_i/2`.
/// With β = 0.05 s both wheel hops are overdamped (two pairs of real roots): each pair must
/// be the two roots of one undamped mode, so the pairing is checked, not only that every
/// root is used.
#[test]
fn proportional_damping_pairs_each_overdamped_modes_own_roots() {
    let beta = 0.05;
    let mut v = truck(true);
    for a in [&mut v.front, &mut v.rear] {
        a.tire_damping_ns_per_m = beta * a.tire_stiffness_n_per_m;
    }
    let seat = v.seat.as_mut().expect("a seat");
    seat.damping_ns_per_m = beta * seat.stiffness_n_per_m;
    let proportional = |k: f64| Suspension {
        stiffness_n_per_m: k,
        tension_damping_ns_per_m: beta * k,
        compression_damping_ns_per_m: beta * k,
    };
    let d = AxleDesigns {
        front: proportional(260e3),
        rear: proportional(700e3),
    };
    let mut undamped_v = v;
    for a in [&mut undamped_v.front, &mut undamped_v.rear] {
        a.tire_damping_ns_per_m = 0.0;
    }
    undamped_v.seat.as_mut().expect("a seat").damping_ns_per_m = 0.0;
    let undamped_d = AxleDesigns {
        front: Suspension::with_ratio(260e3, 0.0, 1.0),
        rear: Suspension::with_ratio(700e3, 0.0, 1.0),
    };
    for load in Load::BOTH {
        // The undamped ω_i from the state matrix's eigenvalues (±i·ω_i).
        let mut omegas: Vec<f64> = PitchPlane::new(&undamped_v, &undamped_d, load)
            .state_matrix()
            .complex_eigenvalues()
            .iter()
            .filter(|l| l.im > 0.0)
            .map(|l| l.im)
            .collect();
        omegas.sort_by(f64::total_cmp);
        assert_eq!(omegas.len(), 5, "{omegas:?}");
        let modes = PitchPlane::new(&v, &d, load).modes();
        assert_eq!(modes.len(), 5);
        let over = modes.iter().filter(|m| m.overdamped).count();
        assert!(
            over >= 2,
            "{load:?}: two overdamped modes to pair: {modes:?}"
        );
        let mut theirs: Vec<f64> = modes
            .iter()
            .map(|m| m.frequency_hz * std::f64::consts::TAU)
            .collect();
        theirs.sort_by(f64::total_cmp);
        for (w, x) in omegas.iter().zip(&theirs) {
            assert!(
                rel(*x, *w) < 1e-7,
                "{load:?}: ω {theirs:?} vs undamped {omegas:?}"
            );
        }
        for m in &modes {
            let w = m.frequency_hz * std::f64::consts::TAU;
            assert!(
                rel(m.damping_ratio, beta * w / 2.0) < 1e-7,
                "{load:?}: {m:?}: ζ is β·ω/2 = {}",
                beta * w / 2.0
            );
        }
    }
}

/// Decoupled axles: with r² = a·b and no seat, each axle's body point moves as a quarter car
/// with that axle's sprung mass per corner; the rear one on the front's road L/v later.
#[test]
fn decoupled_axles_equal_the_quarter_car_of_each_corner() {
    let mut v = truck(false);
    // Elements on both axles, so the corner kernels are compared too.
    v.front.corner = Corner {
        lift_off: true,
        ..Corner::default()
    };
    v.rear.corner = Corner {
        bump_stop: Some(Stop::new(0.03, &[[0.0, 0.0], [0.02, 20e3], [0.04, 120e3]])),
        ..Corner::default()
    };
    for load in Load::BOTH {
        let b = v.body(load);
        let a = b.cg_from_front_axle_m;
        let r = (a * (4.5 - a)).sqrt();
        let mut loads = v.loads;
        match load {
            Load::Empty => loads.empty.pitch_radius_of_gyration_m = r,
            Load::Full => loads.full.pitch_radius_of_gyration_m = r,
        }
        v.loads = loads;
    }
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 8.0,
        warmup_s: 0.5,
    };
    // 36 km/h: the rear wheel is 450 steps behind.
    let speed = 10.0;
    let road = RoadKind::Random { grade: Grade::D };
    let runs: Vec<VehicleRun> = Load::BOTH
        .map(|load| VehicleRun {
            designs: designs(),
            load,
        })
        .to_vec();
    check_vehicle(&v, &runs, speed, &cfg).unwrap();
    // Each axle counts its load cycles as the quarter car's corner does.
    let damage = Some(DamageCount {
        exponent: 5.0,
        suspension_force: true,
        tire_force: true,
        speed_m_s: speed,
    });
    let stats = VehicleSim::new(&v, &runs, &cfg)
        .road(road.clone(), speed, 3)
        .count_damage(damage)
        .stats();
    let front_tape = Arc::new(RoadTape::record(road.clone(), speed, 3, &cfg));
    let mut delayed = vec![RoadStep::default(); front_tape.steps()];
    DelayLine::new(4.5 / speed, cfg.dt_s).fill(front_tape.road_steps(), &mut delayed);
    let rear_tape = Arc::new(RoadTape::from_steps(delayed, cfg.dt_s));
    for (axle, tape) in [(Axle::Front, &front_tape), (Axle::Rear, &rear_tape)] {
        let qv = v.corner_vehicle(axle);
        let specs: Vec<RunSpec> = runs
            .iter()
            .map(|r| RunSpec {
                suspension: *r.designs.get(axle),
                load: r.load,
            })
            .collect();
        let quarter = Sim::new(&qv, &specs, &cfg)
            .tape(tape)
            .count_damage(damage)
            .stats();
        for (s, q) in stats.iter().zip(&quarter) {
            let s = s.axle(axle);
            assert!(!s.diverged && !q.diverged);
            for (name, x, y) in [
                (
                    "rms acc",
                    s.rms_sprung_acceleration_m_s2,
                    q.rms_sprung_acceleration_m_s2,
                ),
                ("rms workspace", s.rms_workspace_m, q.rms_workspace_m),
                (
                    "rms tire",
                    s.rms_tire_load_coefficient,
                    q.rms_tire_load_coefficient,
                ),
                ("max workspace", s.max_workspace_m, q.max_workspace_m),
                ("min workspace", s.min_workspace_m, q.min_workspace_m),
                ("a_w", s.weighted_rms_m_s2, q.weighted_rms_m_s2),
                ("vdv", s.vdv_m_s175, q.vdv_m_s175),
                (
                    "peak tire force",
                    s.peak_tire_force_n.unwrap(),
                    q.peak_tire_force_n.unwrap(),
                ),
                ("off ground", s.time_off_ground_s, q.time_off_ground_s),
            ] {
                assert!(
                    (x - y).abs() <= 1e-9 * y.abs().max(1e-12),
                    "{axle:?} {name}: {x} vs quarter car {y}"
                );
            }
            assert_eq!(s.bump_stop_contact_s, q.bump_stop_contact_s);
            // The same forces to 1e-9 give the same cycles: the damage to its fifth power.
            for (name, x, y) in [
                (
                    "suspension damage",
                    s.suspension_damage_per_km,
                    q.suspension_damage_per_km,
                ),
                ("tire damage", s.tire_damage_per_km, q.tire_damage_per_km),
            ] {
                let (x, y) = (x.unwrap(), y.unwrap());
                assert!(
                    y > 0.0 && (x - y).abs() <= 1e-7 * y,
                    "{axle:?} {name}: {x} vs quarter car {y}"
                );
            }
        }
    }
    // The rear's bump stop was hit, so the comparison covered the stop.
    assert!(
        stats
            .iter()
            .any(|s| s.rear.bump_stop_contact_s.unwrap() > 0.0)
    );
}

/// The kernel integrates its own coordinates (docs/model.md §10.2: the travels, the wheels,
/// the seat's travel). A plain RK4 of the heave and pitch equations as §10.2 writes them, in
/// `[z, θ, z_uf, z_ur, z_s]`, one run at a time, holds it to the model: the coupled truck
/// with and without its seat, both dampers' switches, on a D road with the rear on the
/// delayed road, ten runs (more than one slice of lanes on every instruction set).
#[test]
fn the_kernel_equals_a_plain_rk4_of_the_heave_and_pitch_equations() {
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 8.0,
        warmup_s: 0.5,
    };
    let dt = cfg.dt_s;
    let speed = 10.0;
    let road = RoadKind::Random { grade: Grade::D };
    let steps = cfg.steps() as usize;
    let mut front = vec![RoadStep::default(); steps];
    RoadGen::new(road.clone(), speed, dt, 3).fill(&mut front);
    let warm = (cfg.warmup_s / dt).round() as usize;
    let scaled = |f: f64, s: Suspension| Suspension {
        stiffness_n_per_m: f * s.stiffness_n_per_m,
        tension_damping_ns_per_m: f * s.tension_damping_ns_per_m,
        compression_damping_ns_per_m: s.compression_damping_ns_per_m / f,
    };
    let runs: Vec<VehicleRun> = [0.8, 0.9, 1.0, 1.1, 1.25]
        .into_iter()
        .flat_map(|f| {
            let d = designs();
            let designs = AxleDesigns {
                front: scaled(f, d.front),
                rear: scaled(1.0 / f, d.rear),
            };
            Load::BOTH.map(|load| VehicleRun { designs, load })
        })
        .collect();
    for with_seat in [true, false] {
        let v = truck(with_seat);
        let sim = VehicleSim::new(&v, &runs, &cfg).road(road.clone(), speed, 3);
        let (stats, ends) = (sim.stats(), sim.final_states());
        let mut rear = vec![RoadStep::default(); steps];
        DelayLine::new(v.delay_s(speed), dt).fill(&front, &mut rear);
        let l = v.wheelbase_m;
        for ((run, got), end) in runs.iter().zip(&stats).zip(&ends) {
            let b = v.body(run.load);
            let (mb, ib, xb) = (
                b.body_mass_kg,
                b.body_pitch_inertia_kg_m2,
                b.body_cg_from_front_axle_m,
            );
            let d = run.designs;
            let corners = [(&v.front, d.front, 0.0), (&v.rear, d.rear, l)];
            let ls = v.seat.map_or(0.0, |s| xb - s.x_from_front_axle_m);
            // §10.2 as written: the state `[z, θ, z_uf, z_ur, z_s]` and its velocities.
            let f = |x: [f64; 10], j: usize, kr: usize| -> [f64; 10] {
                let mut dx = [0.0; 10];
                dx[..5].copy_from_slice(&x[5..]);
                let (mut fz, mut mth) = (0.0, 0.0);
                for (i, (c, s, xi)) in corners.iter().enumerate() {
                    let r = if i == 0 { &front[kr] } else { &rear[kr] };
                    let w = x[0] + (xb - xi) * x[1] - x[2 + i];
                    let vw = x[5] + (xb - xi) * x[6] - x[7 + i];
                    let damping = if vw > 0.0 {
                        s.tension_damping_ns_per_m
                    } else {
                        s.compression_damping_ns_per_m
                    };
                    let fs = s.stiffness_n_per_m * w + damping * vw;
                    let ft = c.tire_stiffness_n_per_m * (x[2 + i] - r.z[j])
                        + c.tire_damping_ns_per_m * (x[7 + i] - r.zd[j]);
                    fz -= 2.0 * fs;
                    mth -= 2.0 * fs * (xb - xi);
                    dx[7 + i] = (fs - ft) / c.unsprung_mass_kg;
                }
                if let Some(seat) = v.seat {
                    let fseat = seat.stiffness_n_per_m * (x[4] - x[0] - ls * x[1])
                        + seat.damping_ns_per_m * (x[9] - x[5] - ls * x[6]);
                    fz += fseat;
                    mth += fseat * ls;
                    dx[9] = -fseat / seat.mass_kg;
                }
                dx[5] = fz / mb;
                dx[6] = mth / ib;
                dx
            };
            let add = |x: [f64; 10], k: [f64; 10], h: f64| {
                std::array::from_fn::<f64, 10, _>(|i| x[i] + h * k[i])
            };
            let mut x = [0.0; 10];
            // Mean squares after the warm-up: pitch, the body above each axle, each travel,
            // the seat's acceleration and travel.
            let mut ms = [0.0f64; 7];
            for k in 0..steps {
                let k1 = f(x, 0, k);
                let k2 = f(add(x, k1, dt / 2.0), 1, k);
                let k3 = f(add(x, k2, dt / 2.0), 2, k);
                let k4 = f(add(x, k3, dt), 3, k);
                x = std::array::from_fn(|i| {
                    x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                });
                if k >= warm {
                    let a = f(x, 3, k);
                    for (m, y) in ms.iter_mut().zip([
                        a[6],
                        a[5] + xb * a[6],
                        a[5] + (xb - l) * a[6],
                        x[0] + xb * x[1] - x[2],
                        x[0] + (xb - l) * x[1] - x[3],
                        a[9],
                        x[4] - x[0] - ls * x[1],
                    ]) {
                        *m += y * y;
                    }
                }
            }
            let rms = ms.map(|m| (m / (steps - warm) as f64).sqrt());
            let mut checks = vec![
                ("pitch", got.rms_pitch_acceleration_rad_s2, rms[0]),
                ("front body", got.front.rms_sprung_acceleration_m_s2, rms[1]),
                ("rear body", got.rear.rms_sprung_acceleration_m_s2, rms[2]),
                ("front travel", got.front.rms_workspace_m, rms[3]),
                ("rear travel", got.rear.rms_workspace_m, rms[4]),
            ];
            if let Some(s) = got.seat {
                checks.push(("seat", s.rms_acceleration_m_s2, rms[5]));
                checks.push(("seat travel", s.travel_rms_m, rms[6]));
            }
            assert_eq!(got.seat.is_some(), with_seat);
            for (name, mine, theirs) in checks {
                assert!(theirs > 0.0, "{name}: nothing moved");
                assert!(
                    rel(mine, theirs) < 1e-9,
                    "seat {with_seat}, {:?} {name}: kernel {mine}, plain RK4 {theirs}",
                    run.load
                );
            }
            // The end state, converted back from the kernel's coordinates (without a seat,
            // the seat's entries are not the model's).
            let scale = x.iter().fold(0.0f64, |m, y| m.max(y.abs()));
            for (i, (mine, theirs)) in end.iter().zip(&x).enumerate() {
                if !with_seat && i % 5 == 4 {
                    continue;
                }
                assert!(
                    (mine - theirs).abs() < 1e-9 * scale,
                    "seat {with_seat}, {:?} state {i}: kernel {mine}, plain RK4 {theirs}",
                    run.load
                );
            }
        }
    }
}

/// Free decay with the dampers and the tire damping off: energy is conserved.
#[test]
fn free_decay_without_damping_conserves_energy() {
    let mut v = truck(true);
    v.front.tire_damping_ns_per_m = 0.0;
    v.rear.tire_damping_ns_per_m = 0.0;
    if let Some(s) = v.seat.as_mut() {
        s.damping_ns_per_m = 0.0;
    }
    let d = AxleDesigns {
        front: Suspension::symmetric(260e3, 0.0),
        rear: Suspension::symmetric(700e3, 0.0),
    };
    let cfg = SimConfig {
        dt_s: 0.0005,
        duration_s: 10.0,
        warmup_s: 0.0,
    };
    let x0 = [0.05, 0.02, -0.01, 0.015, 0.03, 0.1, -0.05, 0.2, 0.0, -0.1];
    for load in Load::BOTH {
        let runs = [VehicleRun { designs: d, load }];
        let end = VehicleSim::new(&v, &runs, &cfg)
            .from_state(x0)
            .final_states()[0];
        let p = PitchPlane::new(&v, &d, load);
        let energy = |x: &[f64; 10]| {
            let (q, w) = (
                nalgebra::DVector::from_column_slice(&x[..5]),
                nalgebra::DVector::from_column_slice(&x[5..]),
            );
            0.5 * (w.transpose() * &p.mass * &w)[(0, 0)]
                + 0.5 * (q.transpose() * &p.stiffness * &q)[(0, 0)]
        };
        let (e0, e1) = (energy(&x0), energy(&end));
        assert!(rel(e1, e0) < 1e-3, "{load:?}: {e0} J → {e1} J");
        // And it did move: the state is not where it started.
        assert!((end[0] - x0[0]).abs() > 1e-3);
    }
}

#[test]
fn the_rear_road_is_the_front_road_l_over_v_later() {
    let dt = 0.001;
    let mut g = RoadGen::new(RoadKind::Random { grade: Grade::C }, 12.5, dt, 7);
    let mut front = vec![RoadStep::default(); 3000];
    for b in front.chunks_mut(64) {
        g.fill(b);
    }
    // 4.5 m at 12.5 m/s: 360 steps exactly.
    let mut rear = vec![RoadStep::default(); front.len()];
    let mut line = DelayLine::new(4.5 / 12.5, dt);
    assert_eq!(line.steps(), (360, 0.0));
    for (f, r) in front.chunks(64).zip(rear.chunks_mut(64)) {
        line.fill(f, r);
    }
    for k in 0..front.len() {
        if k < 360 {
            assert_eq!(rear[k], RoadStep::default(), "flat before the road's start");
        } else {
            assert_eq!(rear[k], front[k - 360], "sample for sample at step {k}");
        }
    }
    // A delay between steps: 4.5 m at 11 m/s is 409.09 steps.
    let mut line = DelayLine::new(4.5 / 11.0, dt);
    let (n, phi) = line.steps();
    assert_eq!(n, 409);
    assert!((phi - (4.5 / 11.0 / dt - 409.0)).abs() < 1e-9);
    let mut rear = vec![RoadStep::default(); front.len()];
    line.fill(&front, &mut rear);
    for k in 500..front.len() {
        let want = (1.0 - phi) * front[k - n].z[1] + phi * front[k - n - 1].z[1];
        assert!((rear[k].z[1] - want).abs() < 1e-15);
    }
}

/// A very stiff seat moves with the floor it is mounted on.
#[test]
fn a_rigid_seat_feels_the_floor() {
    let mut v = truck(true);
    if let Some(s) = v.seat.as_mut() {
        s.stiffness_n_per_m = 1e8;
        s.damping_ns_per_m = 2e4;
    }
    let cfg = SimConfig {
        dt_s: 0.0001,
        duration_s: 6.0,
        warmup_s: 1.0,
    };
    let runs: Vec<VehicleRun> = Load::BOTH
        .map(|load| VehicleRun {
            designs: designs(),
            load,
        })
        .to_vec();
    check_vehicle(&v, &runs, 15.0, &cfg).unwrap();
    let stats = VehicleSim::new(&v, &runs, &cfg)
        .road(RoadKind::Random { grade: Grade::C }, 15.0, 1)
        .stats();
    for s in &stats {
        let seat = s.seat.unwrap();
        assert!(
            (seat.seat_effective_amplitude_pct - 100.0).abs() < 0.5,
            "SEAT {}",
            seat.seat_effective_amplitude_pct
        );
        assert!(seat.travel_rms_m < 1e-4, "{seat:?}");
    }
    // A soft seat isolates: its a_w is below the floor's.
    let soft = VehicleSim::new(&truck(true), &runs, &SimConfig { dt_s: 0.001, ..cfg })
        .road(RoadKind::Random { grade: Grade::C }, 15.0, 1)
        .stats();
    for s in &soft {
        assert!(s.seat.unwrap().seat_effective_amplitude_pct < 100.0);
    }
}

/// A time step too coarse for the fastest mode is refused naming the part that sets it: a
/// stiff seat's own stiffness, or the axle's spring for a wheel hop, with that mode's
/// frequency from an eigen-solve of the state matrix written here.
#[test]
fn an_absurd_damper_is_refused_by_the_step_check_not_a_hang() {
    // 1.6e266 N·s/mm (a fuzzed scenario's): the modes' shapes overflow to infinities, on which
    // an SVD never converges. The step check still refuses the design, and at once.
    let mut d = designs();
    d.front.compression_damping_ns_per_m = 1.6e269;
    let runs: Vec<VehicleRun> = Load::BOTH
        .map(|load| VehicleRun { designs: d, load })
        .to_vec();
    let cfg = SimConfig {
        dt_s: 1e-3,
        duration_s: 6.0,
        warmup_s: 1.0,
    };
    let t = std::time::Instant::now();
    let got = check_vehicle(&truck(true), &runs, 15.0, &cfg);
    assert!(
        matches!(got, Err(SimError::StepTooCoarse { .. })),
        "refused as too coarse a step: {got:?}"
    );
    assert!(t.elapsed().as_secs_f64() < 5.0, "{:?}", t.elapsed());
    // The mode's frequency, about 9e265 Hz, with an exponent, not 266 digits.
    let message = got.expect_err("refused").to_string();
    assert!(
        message.contains("e265 Hz") && message.len() < 400,
        "{message}"
    );
    for load in Load::BOTH {
        assert!(!PitchPlane::new(&truck(true), &d, load).modes().is_empty());
    }
}

#[test]
fn a_too_coarse_step_names_the_part_of_the_fastest_mode() {
    let runs: Vec<VehicleRun> = Load::BOTH
        .map(|load| VehicleRun {
            designs: designs(),
            load,
        })
        .to_vec();
    let fastest_hz = |v: &TwoAxle, load: Load| {
        PitchPlane::new(v, &designs(), load)
            .state_matrix()
            .complex_eigenvalues()
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max)
            / std::f64::consts::TAU
    };
    let coarse = |hz: f64| SimConfig {
        // Ten steps per period of the fastest mode, half what the check asks.
        dt_s: 1.0 / (10.0 * hz),
        duration_s: 6.0,
        warmup_s: 1.0,
    };
    let refused = |v: &TwoAxle, cfg: &SimConfig| match check_vehicle(v, &runs, 15.0, cfg) {
        Err(SimError::StepTooCoarse {
            mode,
            mode_hz,
            stiffness_n_per_mm,
            load,
            ..
        }) => (mode, mode_hz, stiffness_n_per_mm, load),
        other => panic!("a step of {} s must be refused: {other:?}", cfg.dt_s),
    };
    // A stiff seat: 20 000 N/mm under 100 kg, about 71 Hz, far above either wheel hop.
    let mut stiff = truck(true);
    stiff.seat.as_mut().expect("a seat").stiffness_n_per_m = 2e7;
    let hz = fastest_hz(&stiff, Load::Empty).max(fastest_hz(&stiff, Load::Full));
    assert!(hz > 50.0, "the seat is the fastest mode: {hz} Hz");
    let (mode, mode_hz, k, _) = refused(&stiff, &coarse(hz));
    assert_eq!(mode, "seat");
    assert!(
        (k - 20_000.0).abs() < 1e-9,
        "the seat's stiffness, N/mm: {k}"
    );
    // The eigen-solve's frequency (the check's damper is each direction's in turn, this
    // one's the design's own; the seat's own mass on its spring alone would be 2 % lower).
    assert!(
        rel(mode_hz, hz) < 1e-3,
        "{mode_hz} Hz against the eigen-solve's {hz} Hz"
    );
    // Without a seat the fastest mode is a wheel hop, and the error names that axle's spring.
    let bare = truck(false);
    let hz = fastest_hz(&bare, Load::Empty).max(fastest_hz(&bare, Load::Full));
    let (mode, _, k, load) = refused(&bare, &coarse(hz));
    let want = match mode {
        "front wheel-hop" => designs().front.stiffness_n_per_m,
        "rear wheel-hop" => designs().rear.stiffness_n_per_m,
        other => panic!("a wheel hop is the fastest mode, not {other:?}"),
    };
    assert!(
        (k - want / 1000.0).abs() < 1e-9,
        "{mode} at {load} load: {k} N/mm"
    );
    // Its frequency is that wheel hop's, as the mode table labels it.
    let modes = PitchPlane::new(
        &bare,
        &designs(),
        if load == "empty" {
            Load::Empty
        } else {
            Load::Full
        },
    )
    .modes();
    let label = if mode == "front wheel-hop" {
        ModeLabel::FrontWheelHop
    } else {
        ModeLabel::RearWheelHop
    };
    let hop = modes
        .iter()
        .find(|m| m.label == label)
        .expect("the wheel hop");
    let others = modes
        .iter()
        .filter(|m| m.label != label)
        .map(|m| m.frequency_hz)
        .fold(0.0, f64::max);
    assert!(hop.frequency_hz > others, "{modes:?}");
    // A rear damper 300 times the design's sets an overdamped root far above every hop: the
    // refusal names the rear axle, with that damper's coefficient (the branch checked).
    let mut hard = designs();
    hard.rear.tension_damping_ns_per_m *= 300.0;
    hard.rear.compression_damping_ns_per_m *= 300.0;
    let runs: Vec<VehicleRun> = Load::BOTH
        .map(|load| VehicleRun {
            designs: hard,
            load,
        })
        .to_vec();
    let cfg = SimConfig {
        dt_s: 7e-4,
        duration_s: 6.0,
        warmup_s: 1.0,
    };
    match check_vehicle(&bare, &runs, 15.0, &cfg) {
        Err(SimError::StepTooCoarse {
            mode,
            stiffness_n_per_mm,
            damping_ns_per_mm,
            ..
        }) => {
            assert_eq!(mode, "fastest vehicle (rear axle)");
            assert_eq!(stiffness_n_per_mm, hard.rear.stiffness_n_per_m / 1000.0);
            assert!(
                [
                    hard.rear.tension_damping_ns_per_m,
                    hard.rear.compression_damping_ns_per_m
                ]
                .iter()
                .any(|c| rel(damping_ns_per_mm, c / 1000.0) < 1e-12),
                "{damping_ns_per_mm} N·s/mm"
            );
        }
        other => panic!("a damper 300 times the design's must be refused: {other:?}"),
    }
}

/// The frequency-domain RMS (the quadrature of |H|²·G) against the simulated RMS on a long
/// random road, for the seat, both body points and both tires.
#[test]
fn stationary_rms_agrees_with_long_simulations() {
    let v = truck(true);
    // A symmetric damper: the linear model the frequency domain describes.
    let d = AxleDesigns {
        front: Suspension::symmetric(260e3, 12e3),
        rear: Suspension::symmetric(700e3, 22.5e3),
    };
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 400.0,
        warmup_s: 5.0,
    };
    let road = RoadKind::Random { grade: Grade::C };
    for speed in [8.0, 20.0] {
        let runs: Vec<VehicleRun> = Load::BOTH
            .map(|load| VehicleRun { designs: d, load })
            .to_vec();
        // Several seeds: each a long realisation.
        let seeds = [11, 12, 13];
        let mut ms = vec![[0.0; 6]; 2];
        for seed in seeds {
            let stats = VehicleSim::new(&v, &runs, &cfg)
                .road(road.clone(), speed, seed)
                .stats();
            for (m, s) in ms.iter_mut().zip(&stats) {
                let seat = s.seat.unwrap();
                let x = [
                    seat.rms_acceleration_m_s2,
                    seat.weighted_rms_m_s2,
                    s.front.rms_sprung_acceleration_m_s2,
                    s.rear.rms_sprung_acceleration_m_s2,
                    s.front.rms_tire_load_coefficient,
                    s.rear.rms_tire_load_coefficient,
                ];
                for (a, b) in m.iter_mut().zip(x) {
                    *a += b * b / seeds.len() as f64;
                }
            }
        }
        for (load, m) in Load::BOTH.iter().zip(&ms) {
            let plane = PitchPlane::new(&v, &d, *load);
            let st = stationary_vehicle_on(
                &road.clone().into(),
                &plane,
                4.5 / speed,
                speed,
                &wk_magnitude_analog,
            )
            .unwrap();
            assert!(st.quadrature_relative_error < 1e-4, "{st:?}");
            for (name, sim, fd) in [
                ("seat", m[0].sqrt(), st.seat_acceleration_m_s2),
                ("seat a_w", m[1].sqrt(), st.seat_weighted_m_s2),
                ("front body", m[2].sqrt(), st.front_body_acceleration_m_s2),
                ("rear body", m[3].sqrt(), st.rear_body_acceleration_m_s2),
                ("front tire", m[4].sqrt(), st.front_tire_load_coefficient),
                ("rear tire", m[5].sqrt(), st.rear_tire_load_coefficient),
            ] {
                assert!(fd > 0.0 && sim > 0.0, "{name}: {sim} {fd}");
                assert!(
                    rel(sim, fd) < 0.03,
                    "{speed} m/s {load:?} {name}: simulated {sim} vs frequency domain {fd}"
                );
            }
        }
    }
}

/// The quadrature's two shortcuts keep the bits: the response solved on the stack is
/// nalgebra's dynamic LU solve of `D(s)·q = f` (with and without a seat, where the plane has
/// five and four coordinates), and the stationary RMS at several speeds at once, which share
/// each node's factored `D(s)`, is each speed's alone.
#[test]
fn the_quadratures_shortcuts_keep_the_bits() {
    let d = designs();
    let hybrid = suspviz::physics::Road {
        kind: RoadKind::Hybrid {
            segments: vec![
                suspviz::physics::Segment {
                    grade: Grade::B,
                    duration_s: 30.0,
                },
                suspviz::physics::Segment {
                    grade: Grade::D,
                    duration_s: 10.0,
                },
            ],
        },
        contact_length_m: 0.3,
    };
    let roads: [suspviz::physics::Road; 2] = [RoadKind::Random { grade: Grade::C }.into(), hybrid];
    for seat in [true, false] {
        let v = truck(seat);
        for load in Load::BOTH {
            let plane = PitchPlane::new(&v, &d, load);
            for f_hz in [0.05, 1.3, 7.7, 42.0, 900.0] {
                for delay in [0.1, 0.45, 1.7] {
                    // The response as the quadrature made it before: nalgebra's dynamic solve.
                    let w = std::f64::consts::TAU * f_hz;
                    let s = Complex::new(0.0, w);
                    let mut f = DVector::from_element(plane.n, Complex::new(0.0, 0.0));
                    let zr = [Complex::new(1.0, 0.0), Complex::from_polar(1.0, -w * delay)];
                    for (i, zr) in zr.iter().enumerate() {
                        let (kt, ct) = plane.tire[i];
                        f[2 + i] = (s * ct + kt) * 2.0 * zr;
                    }
                    let q = plane.dynamic_stiffness(s).lu().solve(&f).unwrap();
                    let s2 = s * s;
                    let at = |x: f64| q[0] + q[1] * (plane.x_b - x);
                    let x_floor = plane.x_seat.unwrap_or(0.0);
                    let seat_q = if seat { q[4] } else { at(x_floor) };
                    let tire =
                        |i: usize| (q[2 + i] - zr[i]) * (plane.tire[i].0 / plane.corner_load_n[i]);
                    let expected = suspviz::two_axle::VehicleResponse {
                        frequency_hz: f_hz,
                        seat_acceleration: if seat {
                            seat_q * s2
                        } else {
                            Complex::new(0.0, 0.0)
                        },
                        floor_acceleration: at(x_floor) * s2,
                        front_body_acceleration: at(0.0) * s2,
                        rear_body_acceleration: at(plane.wheelbase_m) * s2,
                        pitch_acceleration: q[1] * s2,
                        front_tire_load: tire(0),
                        rear_tire_load: tire(1),
                        front_workspace: at(0.0) - q[2],
                        rear_workspace: at(plane.wheelbase_m) - q[3],
                        seat_travel: seat_q - at(x_floor),
                    };
                    assert_eq!(
                        format!("{:?}", plane.response(f_hz, delay)),
                        format!("{expected:?}"),
                        "seat {seat}, {load:?}, {f_hz} Hz, delay {delay} s"
                    );
                }
            }
            // 2 m/s integrates on finer panels than the others (its wheelbase filter's period
            // is under 6 rad/s), which share theirs; the hybrid road has two grades and an
            // envelope whose time constant differs per speed.
            let speeds: Vec<(f64, f64)> = [5.0, 2.0, 8.0, 20.0].map(|v| (4.5 / v, v)).to_vec();
            for road in &roads {
                let together = stationary_vehicle_at(road, &plane, &speeds, &wk_magnitude_analog);
                assert_eq!(together.len(), speeds.len());
                for (&(delay, speed), st) in speeds.iter().zip(&together) {
                    let alone =
                        stationary_vehicle_on(road, &plane, delay, speed, &wk_magnitude_analog);
                    let st = st.expect("a random road has stationary values");
                    assert_eq!(
                        format!("{:?}", alone.expect("and alone too")),
                        format!("{st:?}"),
                        "seat {seat}, {load:?}, {} road, {speed} m/s",
                        road.name()
                    );
                    assert!(st.front_body_acceleration_m_s2 > 0.0);
                }
            }
        }
    }
}

/// A traced run gives the same statistics, bit for bit, as the same run untraced, and its
/// samples are every `decimate`-th step's state: the rear road L/v behind the front's.
#[test]
fn traced_runs_are_the_same_runs() {
    let v = truck(true);
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 5.0,
        warmup_s: 0.5,
    };
    let runs: Vec<VehicleRun> = Load::BOTH
        .map(|load| VehicleRun {
            designs: designs(),
            load,
        })
        .to_vec();
    // 4.5 m at 12.5 m/s: 360 steps, 36 samples of 10.
    let sim = VehicleSim::new(&v, &runs, &cfg).road(RoadKind::Random { grade: Grade::C }, 12.5, 3);
    let plain = sim.stats();
    let mut blocks: Vec<VehicleTraceBlock> = Vec::new();
    let traced = sim
        .traced(10, |b| {
            blocks.push(b.clone());
            Ok(())
        })
        .unwrap();
    assert_eq!(format!("{plain:?}"), format!("{traced:?}"));
    let (t, front, rear): (Vec<f64>, Vec<f64>, Vec<f64>) =
        blocks
            .iter()
            .fold((vec![], vec![], vec![]), |(mut t, mut f, mut r), b| {
                t.extend(&b.t_s);
                f.extend(&b.road_m[0]);
                r.extend(&b.road_m[1]);
                (t, f, r)
            });
    assert_eq!(t.len(), 500);
    assert!((t[0] - 0.01).abs() < 1e-15 && (t[499] - 5.0).abs() < 1e-12);
    for k in 36..t.len() {
        assert_eq!(rear[k], front[k - 36], "sample {k}");
    }
    assert!(rear[..35].iter().all(|&z| z == 0.0));
    // The seat's signals are there, and each run's samples are its own.
    let runs0 = &blocks[0].runs;
    assert_eq!(runs0.len(), 2);
    assert_eq!(runs0[0].seat_m.len(), blocks[0].t_s.len());
    assert_ne!(
        runs0[0].axles[1].deformation_m,
        runs0[1].axles[1].deformation_m
    );
}

/// The sweeps pack several roads' runs into one batch (`VehicleSim::stats_packed`): each run
/// must keep the bits it has in its own road's batches, with and without a seat, with a bump
/// stop on the rear axle and a tire envelope on the road, and with each axle's damage
/// counted (the same count on every road of one speed).
#[test]
fn packed_batches_keep_each_runs_bits() {
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 3.0,
        warmup_s: 0.5,
    };
    let road = suspviz::physics::Road {
        kind: RoadKind::Random { grade: Grade::D },
        contact_length_m: 0.2,
    };
    // Eleven runs a road: batches of 16 lanes hold two roads, and the last one part.
    let runs: Vec<VehicleRun> = (0..11)
        .map(|i| {
            let mut d = designs();
            d.rear.stiffness_n_per_m *= 0.6 + 0.1 * i as f64;
            d.front.tension_damping_ns_per_m *= 1.0 + 0.05 * i as f64;
            VehicleRun {
                designs: d,
                load: if i % 2 == 0 { Load::Empty } else { Load::Full },
            }
        })
        .collect();
    for (seat, stop) in [(true, false), (false, true), (true, true)] {
        let mut v = truck(seat);
        if stop {
            v.rear.corner.bump_stop =
                Some(Stop::new(0.02, &[[0.0, 0.0], [0.01, 30e3], [0.03, 200e3]]));
        }
        // Three speeds, two seeds each, and the same runs on every road.
        let sims: Vec<VehicleSim> = [6.0, 11.0, 17.5]
            .iter()
            .flat_map(|&speed| [1, 2].map(move |seed| (speed, seed)))
            .map(|(speed, seed)| VehicleSim::new(&v, &runs, &cfg).road(road.clone(), speed, seed))
            .collect();
        let own: Vec<_> = sims.iter().flat_map(VehicleSim::stats).collect();
        let packed = VehicleSim::stats_packed(&sims);
        assert_eq!(packed.len(), runs.len() * sims.len());
        for (k, (a, b)) in own.iter().zip(&packed).enumerate() {
            assert_eq!(
                format!("{a:?}"),
                format!("{b:?}"),
                "seat {seat}, stop {stop}: run {} on road {}",
                k % runs.len(),
                k / runs.len()
            );
        }
        // The runs differ from road to road: the packed lanes read their own roads.
        assert_ne!(
            own[0].rear.rms_sprung_acceleration_m_s2,
            own[runs.len()].rear.rms_sprung_acceleration_m_s2
        );
    }
    // With each axle's cycles counted: the roads of one speed, which share the count.
    let v = truck(true);
    let damage = Some(DamageCount {
        exponent: 5.0,
        suspension_force: true,
        tire_force: true,
        speed_m_s: 11.0,
    });
    let sims: Vec<VehicleSim> = [1, 2, 3]
        .map(|seed| {
            VehicleSim::new(&v, &runs, &cfg)
                .road(road.clone(), 11.0, seed)
                .count_damage(damage)
        })
        .to_vec();
    let own: Vec<_> = sims.iter().flat_map(VehicleSim::stats).collect();
    assert_eq!(
        format!("{own:?}"),
        format!("{:?}", VehicleSim::stats_packed(&sims))
    );
}
