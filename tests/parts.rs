//! Measured parts (docs/model.md §8.10): a damper's force–velocity curve and a spring's
//! force–deflection curve. Linear curves reproduce the coefficients' run; a curve shaped like
//! §8.4's knee reproduces the blow-off damper; a degressive, asymmetric damper and a
//! progressive spring in the batched kernel equal a plain RK4 of the model written out here
//! (interpolation by search, the static deflection by bisection), at several scales; the
//! frequency domain takes the tangent rate and the slope at zero velocity.

mod common;
use common::truck;

use suspviz::physics::{self as sim, RunSpec, SimConfig};
use suspviz::physics::{BlowOff, Corner, Curve, DamperTable, SpringTable};
use suspviz::physics::{
    G, Grade, LinearCorner, Load, RoadGen, RoadKind, RoadStep, Suspension, Vehicle,
};

/// The synthetic truck damper of scenarios/parts (N against m/s).
const DAMPER: [[f64; 2]; 11] = [
    [-1.0, -19500.0],
    [-0.52, -14300.0],
    [-0.3, -10000.0],
    [-0.1, -3800.0],
    [-0.05, -2000.0],
    [0.0, 0.0],
    [0.05, 4300.0],
    [0.1, 8000.0],
    [0.3, 20000.0],
    [0.52, 28700.0],
    [1.0, 38500.0],
];

/// The synthetic leaf pack with a helper of scenarios/parts (N against m of compression).
const SPRING: [[f64; 2]; 5] = [
    [0.0, 0.0],
    [0.06, 24000.0],
    [0.1, 50000.0],
    [0.14, 82000.0],
    [0.18, 118000.0],
];

fn cfg() -> SimConfig {
    SimConfig {
        dt_s: 0.0005,
        duration_s: 8.0,
        warmup_s: 0.5,
    }
}

/// A road on which the parts work over their whole curves: D grade at 40 km/h.
fn road() -> RoadKind {
    RoadKind::Random { grade: Grade::D }
}

fn stats(v: &Vehicle, runs: &[RunSpec]) -> Vec<sim::RunStats> {
    sim::Sim::new(v, runs, &cfg())
        .road(road(), 40.0 / 3.6, 3)
        .stats()
}

fn runs_of(designs: &[Suspension]) -> Vec<RunSpec> {
    designs
        .iter()
        .flat_map(|&s| {
            Load::BOTH.map(|load| RunSpec {
                suspension: s,
                load,
            })
        })
        .collect()
}

/// The statistics both kernels give.
fn common(s: &sim::RunStats) -> [(&'static str, f64); 9] {
    [
        ("rms acceleration", s.rms_sprung_acceleration_m_s2),
        ("rms workspace", s.rms_workspace_m),
        ("rms tire load", s.rms_tire_load_coefficient),
        ("max workspace", s.max_workspace_m),
        ("min workspace", s.min_workspace_m),
        ("peak acceleration", s.peak_sprung_acceleration_m_s2),
        ("peak tire load", s.peak_tire_load_coefficient),
        ("weighted rms", s.weighted_rms_m_s2),
        ("vdv", s.vdv_m_s175),
    ]
}

fn assert_close(what: &str, got: &[sim::RunStats], want: &[sim::RunStats], tol: f64) {
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(!g.diverged && !w.diverged, "{what}: run {i} diverged");
        for ((name, a), (_, b)) in common(g).into_iter().zip(common(w)) {
            let rel = (a - b).abs() / b.abs().max(1e-12);
            assert!(
                rel <= tol,
                "{what}: run {i} {name}: {a} against {b} (relative {rel:e} > {tol:e})"
            );
        }
    }
}

#[test]
fn linear_curves_reproduce_the_coefficients_run() {
    let (ct, cc, k) = (30e3, 15e3, 500e3);
    let damper = DamperTable {
        curve: Curve::new(&[[-1.0, -cc], [0.0, 0.0], [1.0, ct]]),
        rating_velocity_m_s: 0.52,
    };
    let spring = SpringTable::new(Curve::new(&[[0.0, 0.0], [0.5, 0.5 * k]]), 4200.0);
    assert_eq!(spring.nominal_rate_n_per_m, k);
    let measured = truck(Corner {
        damper_table: Some(damper),
        spring_table: Some(spring),
        ..Corner::default()
    });
    let paper = truck(Corner::default());
    // As measured, and scaled (the stages' points): each the same run as its coefficients.
    let designs = [
        Suspension {
            stiffness_n_per_m: k,
            tension_damping_ns_per_m: ct,
            compression_damping_ns_per_m: cc,
        },
        Suspension::with_ratio(1.3 * k, 0.8 * (ct * cc).sqrt(), 2.5),
    ];
    let runs = runs_of(&designs);
    let (got, want) = (stats(&measured, &runs), stats(&paper, &runs));
    assert_close("linear curves", &got, &want, 1e-12);
    for r in &runs {
        let (a, b) = (
            LinearCorner::new(&measured, &r.suspension, r.load),
            LinearCorner::new(&paper, &r.suspension, r.load),
        );
        assert!((a.ks - b.ks).abs() <= 1e-9 * b.ks && (a.cs - b.cs).abs() <= 1e-9 * b.cs);
        let (da, db) = (
            measured.static_deflection_m(r.suspension.stiffness_n_per_m, r.load),
            paper.static_deflection_m(r.suspension.stiffness_n_per_m, r.load),
        );
        assert!((da - db).abs() <= 1e-12 * db, "{da} against {db}");
    }
}

#[test]
fn a_curve_shaped_like_the_knee_reproduces_the_blow_off_damper() {
    let (kt, kc, s) = (0.15, 0.12, 0.35);
    let (ct, cc) = (30e3, 15e3);
    // Two points per side: the knee and one beyond it; read below the knees.
    let damper = DamperTable {
        curve: Curve::new(&[
            [-1.0, -cc * (kc + s * (1.0 - kc))],
            [-kc, -cc * kc],
            [0.0, 0.0],
            [kt, ct * kt],
            [1.0, ct * (kt + s * (1.0 - kt))],
        ]),
        rating_velocity_m_s: 0.1,
    };
    assert!((damper.tension_coefficient() - ct).abs() < 1e-9 * ct);
    assert!((damper.compression_coefficient() - cc).abs() < 1e-9 * cc);
    let table = truck(Corner {
        damper_table: Some(damper),
        ..Corner::default()
    });
    let knee = truck(Corner {
        damper: Some(BlowOff {
            tension_knee_m_s: kt,
            compression_knee_m_s: kc,
            slope_after_knee: s,
        }),
        ..Corner::default()
    });
    let designs = [
        Suspension {
            stiffness_n_per_m: 450e3,
            tension_damping_ns_per_m: ct,
            compression_damping_ns_per_m: cc,
        },
        Suspension::with_ratio(450e3, 1.4 * (ct * cc).sqrt(), 3.0),
    ];
    let runs = runs_of(&designs);
    let got = stats(&table, &runs);
    // The damper works past its knees on this road (else the test shows nothing).
    let linear = stats(&truck(Corner::default()), &runs);
    assert!(
        (got[0].rms_sprung_acceleration_m_s2 - linear[0].rms_sprung_acceleration_m_s2).abs()
            > 1e-3 * linear[0].rms_sprung_acceleration_m_s2,
        "the knees are never passed"
    );
    assert_close("knee-shaped curve", &got, &stats(&knee, &runs), 1e-9);
}

/// Linear interpolation by search, the end slopes continued (written here again).
fn interp(t: &[[f64; 2]], x: f64) -> f64 {
    let mut i = 0;
    while i + 2 < t.len() && x > t[i + 1][0] {
        i += 1;
    }
    let (a, b) = (t[i], t[i + 1]);
    a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0])
}

/// The deflection at which `scale·curve` carries `force`, by bisection.
fn deflection(t: &[[f64; 2]], scale: f64, force: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if scale * interp(t, mid) < force {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// RMS acceleration, RMS and extremes of the workspace of the plain model with the parts.
fn plain_run(v: &Vehicle, run: &RunSpec, samples: &[RoadStep], dt: f64, warm: usize) -> [f64; 4] {
    let (mu, kt, ctire) = (
        v.unsprung_mass_kg,
        v.tire_stiffness_n_per_m,
        v.tire_damping_ns_per_m,
    );
    let ms = v.sprung_mass_kg(run.load);
    let s = run.suspension;
    let damper = v.corner.damper_table.unwrap();
    let spring = v.corner.spring_table.unwrap();
    // The equivalent coefficients at the rating velocity, read here again.
    let vr = damper.rating_velocity_m_s;
    let (ct0, cc0) = (interp(&DAMPER, vr) / vr, -interp(&DAMPER, -vr) / vr);
    let a = s.stiffness_n_per_m / spring.nominal_rate_n_per_m;
    let delta = deflection(&SPRING, a, ms * G);
    let forces = |x: [f64; 4], zr: f64, zrd: f64| {
        let [zs, vs, zu, vu] = x;
        let rel = vs - vu;
        let fd = if rel > 0.0 {
            s.tension_damping_ns_per_m / ct0 * interp(&DAMPER, rel)
        } else {
            s.compression_damping_ns_per_m / cc0 * interp(&DAMPER, rel)
        };
        // Positive in extension: the spring pushes the masses apart less as it extends.
        let fk = a * (interp(&SPRING, delta) - interp(&SPRING, delta - (zs - zu)));
        (fk + fd, kt * (zr - zu) + ctire * (zrd - vu))
    };
    let f = |x: [f64; 4], zr: f64, zrd: f64| {
        let (fs, ft) = forces(x, zr, zrd);
        [x[1], -fs / ms, x[3], (fs + ft) / mu]
    };
    let add =
        |x: [f64; 4], k: [f64; 4], h: f64| std::array::from_fn::<f64, 4, _>(|i| x[i] + h * k[i]);
    let mut x = [0.0; 4];
    let (mut acc2, mut ws2, mut ws_max, mut ws_min) = (0.0, 0.0, f64::NEG_INFINITY, f64::INFINITY);
    for (k, rs) in samples.iter().enumerate() {
        let k1 = f(x, rs.z[0], rs.zd[0]);
        let k2 = f(add(x, k1, dt / 2.0), rs.z[1], rs.zd[1]);
        let k3 = f(add(x, k2, dt / 2.0), rs.z[2], rs.zd[2]);
        let k4 = f(add(x, k3, dt), rs.z[3], rs.zd[3]);
        x = std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        let (fs, _) = forces(x, rs.z_end, rs.zd[3]);
        let ws = x[0] - x[2];
        if k >= warm {
            acc2 += (fs / ms).powi(2);
            ws2 += ws * ws;
            ws_max = ws_max.max(ws);
            ws_min = ws_min.min(ws);
        }
    }
    let n = (samples.len() - warm) as f64;
    [(acc2 / n).sqrt(), (ws2 / n).sqrt(), ws_max, ws_min]
}

fn measured_truck() -> Vehicle {
    truck(Corner {
        damper_table: Some(DamperTable {
            curve: Curve::new(&DAMPER),
            rating_velocity_m_s: 0.52,
        }),
        spring_table: Some(SpringTable::new(Curve::new(&SPRING), 4200.0)),
        ..Corner::default()
    })
}

#[test]
fn measured_parts_in_the_kernel_equal_a_plain_rk4_of_their_curves() {
    let v = measured_truck();
    let t = v.corner.damper_table.unwrap();
    let (ct0, cc0) = (t.tension_coefficient(), t.compression_coefficient());
    let k0 = v.corner.spring_table.unwrap().nominal_rate_n_per_m;
    // As measured, the whole curve scaled, and rebound against compression.
    let designs = [
        Suspension {
            stiffness_n_per_m: k0,
            tension_damping_ns_per_m: ct0,
            compression_damping_ns_per_m: cc0,
        },
        Suspension {
            stiffness_n_per_m: 0.7 * k0,
            tension_damping_ns_per_m: 1.4 * ct0,
            compression_damping_ns_per_m: 1.4 * cc0,
        },
        Suspension::with_ratio(1.3 * k0, (ct0 * cc0).sqrt(), 1.0),
    ];
    let runs = runs_of(&designs);
    let got = stats(&v, &runs);
    let c = cfg();
    let mut samples = vec![RoadStep::default(); c.steps() as usize];
    RoadGen::new(road(), 40.0 / 3.6, c.dt_s, 3).fill(&mut samples);
    let warm = (c.warmup_s / c.dt_s).round() as usize;
    let mut reached = [false; 2];
    for (r, g) in runs.iter().zip(&got) {
        assert!(!g.diverged);
        let want = plain_run(&v, r, &samples, c.dt_s, warm);
        let have = [
            g.rms_sprung_acceleration_m_s2,
            g.rms_workspace_m,
            g.max_workspace_m,
            g.min_workspace_m,
        ];
        for (name, (a, b)) in [
            "rms acceleration",
            "rms workspace",
            "max workspace",
            "min workspace",
        ]
        .iter()
        .zip(have.iter().zip(want))
        {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs(),
                "{:?} {:?}: {name} {a} against the plain model's {b}",
                r.load,
                r.suspension
            );
        }
        // The spring's travel crosses a breakpoint of its curve, either way.
        let a = r.suspension.stiffness_n_per_m / k0;
        let delta = deflection(&SPRING, a, v.sprung_mass_kg(r.load) * G);
        let crosses = |p: f64| delta - g.max_workspace_m < p && delta - g.min_workspace_m > p;
        reached[usize::from(r.load == Load::Full)] |= SPRING[1..4].iter().any(|q| crosses(q[0]));
    }
    assert!(
        reached.iter().all(|&r| r),
        "the runs never cross a breakpoint of the spring's curve"
    );
}

#[test]
fn the_frequency_domain_takes_the_tangent_rate_and_the_slope_at_zero() {
    let v = measured_truck();
    let t = v.corner.damper_table.unwrap();
    let k0 = v.corner.spring_table.unwrap().nominal_rate_n_per_m;
    // Full load: 4200 kg·g = 41.2 kN lies on the helper's segment, 26 kN over 40 mm.
    assert!((k0 - 26000.0 / 0.04).abs() < 1e-6 * k0, "{k0}");
    let s = Suspension {
        stiffness_n_per_m: 0.5 * k0,
        tension_damping_ns_per_m: 2.0 * t.tension_coefficient(),
        compression_damping_ns_per_m: 0.5 * t.compression_coefficient(),
    };
    for load in Load::BOTH {
        let lin = LinearCorner::new(&v, &s, load);
        // Half the force: the deflection where the curve carries twice the weight.
        let delta = deflection(&SPRING, 0.5, v.sprung_mass_kg(load) * G);
        let i = SPRING.windows(2).position(|w| delta <= w[1][0]).unwrap();
        let slope = (SPRING[i + 1][1] - SPRING[i][1]) / (SPRING[i + 1][0] - SPRING[i][0]);
        assert!(
            (lin.ks - 0.5 * slope).abs() < 1e-9 * lin.ks,
            "{load:?}: {} against {}",
            lin.ks,
            0.5 * slope
        );
        assert!((v.static_deflection_m(s.stiffness_n_per_m, load) - delta).abs() < 1e-9);
    }
    // The damping: the mean of each side's slope at zero, times its scale.
    let (rt, rc) = (2.0, 0.5);
    let want = 0.5 * (rt * 4300.0 / 0.05 + rc * 2000.0 / 0.05);
    let lin = LinearCorner::new(&v, &s, Load::Full);
    assert!(
        (lin.cs - want).abs() < 1e-9 * want,
        "{} against {want}",
        lin.cs
    );
}
