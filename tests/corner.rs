//! The corner at its limits (docs/model.md §8): the batched corner kernel against the
//! nonlinear model written out plainly and integrated with RK4 one run at a time; energy in
//! free decay through the bump stop and a wheel leaving the ground; convergence in dt with
//! contacts; the levelled spring; the tire that can only push.

mod common;
use common::truck;

use suspviz::physics::{self as sim, RunSpec, SimConfig};
use suspviz::physics::{BlowOff, Corner, SpringKind, Stop};
use suspviz::physics::{
    G, Grade, Indexes, LinearCorner, Load, Pulse, PulseShape, PulseTrain, Road, RoadGen, RoadKind,
    RoadStep, Suspension, Vehicle, WkFilter,
};

const BUMP_TABLE_MM: [[f64; 2]; 4] = [[0.0, 0.0], [10.0, 4000.0], [20.0, 15000.0], [30.0, 45000.0]];
const REBOUND_TABLE_MM: [[f64; 2]; 3] = [[0.0, 0.0], [5.0, 5000.0], [10.0, 30000.0]];

fn table_m(t: &[[f64; 2]]) -> Vec<[f64; 2]> {
    t.iter().map(|p| [p[0] / 1e3, p[1]]).collect()
}

/// The paper's corner (docs/model.md §6) with every element.
fn corner(bump_clearance_mm: f64, rebound_clearance_mm: f64) -> Corner {
    Corner {
        lift_off: true,
        bump_stop: Some(Stop::new(bump_clearance_mm / 1e3, &table_m(&BUMP_TABLE_MM))),
        rebound_stop: Some(Stop::new(
            rebound_clearance_mm / 1e3,
            &table_m(&REBOUND_TABLE_MM),
        )),
        damper: Some(BlowOff {
            tension_knee_m_s: 0.15,
            compression_knee_m_s: 0.12,
            slope_after_knee: 0.35,
        }),
        spring: SpringKind::Linear,
        damper_table: None,
        spring_table: None,
    }
}

fn both(s: Suspension) -> Vec<RunSpec> {
    Load::BOTH
        .iter()
        .map(|&load| RunSpec {
            suspension: s,
            load,
        })
        .collect()
}

/// Signs of the four elements' contributions in the plain model: +1 as modelled, −1 reversed.
#[derive(Clone, Copy)]
struct Signs {
    bump: f64,
    rebound: f64,
    blow_off: f64,
    lift_off: f64,
}

const AS_MODELLED: Signs = Signs {
    bump: 1.0,
    rebound: 1.0,
    blow_off: 1.0,
    lift_off: 1.0,
};

/// A force table evaluated by plain interpolation, written here again (not the library's).
fn table_force(t: &[[f64; 2]], clearance: f64, deformation_beyond: f64) -> f64 {
    let p = (deformation_beyond - clearance).max(0.0);
    if p == 0.0 {
        return 0.0;
    }
    let mut i = 0;
    while i + 2 < t.len() && p > t[i + 1][0] {
        i += 1;
    }
    let (a, b) = (t[i], t[i + 1]);
    a[1] + (b[1] - a[1]) * (p - a[0]) / (b[0] - a[0])
}

/// Statistics of one run of the plain model, in the order of [`kernel_stats`].
fn plain_run(
    v: &Vehicle,
    run: &RunSpec,
    samples: &[RoadStep],
    dt: f64,
    warm: usize,
    sign: Signs,
) -> Vec<(&'static str, f64)> {
    let c = v.corner;
    let (b, r, d) = (
        c.bump_stop.unwrap(),
        c.rebound_stop.unwrap(),
        c.damper.unwrap(),
    );
    let (bt, rt) = (table_m(&BUMP_TABLE_MM), table_m(&REBOUND_TABLE_MM));
    let (mu, kt, ctire) = (
        v.unsprung_mass_kg,
        v.tire_stiffness_n_per_m,
        v.tire_damping_ns_per_m,
    );
    let ms = v.sprung_mass_kg(run.load);
    let s = run.suspension;
    let ks = s.stiffness_n_per_m;
    let delta = ms * G / ks;
    let w_static = (ms + mu) * G;
    // Forces at state x = [zs, zs', zu, zu'] with road zr, zr': (fs, bump, rebound, tire).
    let forces = |x: [f64; 4], zr: f64, zrd: f64| {
        let [zs, vs, zu, vu] = x;
        let def = zs - zu - delta;
        let rel = vs - vu;
        let cdir = if rel > 0.0 {
            s.tension_damping_ns_per_m
        } else {
            s.compression_damping_ns_per_m
        };
        let linear_damper = cdir * rel;
        let blow_off = if rel > d.tension_knee_m_s {
            cdir * (d.tension_knee_m_s + d.slope_after_knee * (rel - d.tension_knee_m_s))
        } else if rel < -d.compression_knee_m_s {
            cdir * (-d.compression_knee_m_s + d.slope_after_knee * (rel + d.compression_knee_m_s))
        } else {
            linear_damper
        };
        let bump = table_force(&bt, b.clearance_m, -def);
        let rebound = table_force(&rt, r.clearance_m, def);
        let fs = ks * (zs - zu)
            + linear_damper
            + sign.blow_off * (blow_off - linear_damper)
            + sign.rebound * rebound
            - sign.bump * bump;
        let linear_tire = w_static + kt * (zr - zu) + ctire * (zrd - vu);
        let tire = linear_tire + sign.lift_off * (linear_tire.max(0.0) - linear_tire);
        (fs, bump, rebound, tire)
    };
    let f = |x: [f64; 4], zr: f64, zrd: f64| {
        let (fs, _, _, tire) = forces(x, zr, zrd);
        [x[1], -fs / ms, x[3], (fs + tire - w_static) / mu]
    };
    let add =
        |x: [f64; 4], k: [f64; 4], h: f64| std::array::from_fn::<f64, 4, _>(|i| x[i] + h * k[i]);
    let wk = WkFilter::new(dt);
    let mut wk_state = [[0.0f64; 2]; 4];
    let mut x = [0.0; 4];
    let (mut acc2, mut ws2, mut tire2, mut aw2, mut aw4) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut ws_max, mut ws_min, mut acc_peak, mut tire_peak, mut aw_peak) =
        (f64::NEG_INFINITY, f64::INFINITY, 0.0f64, 0.0f64, 0.0f64);
    let (mut bump_n, mut bump_peak, mut reb_n, mut reb_peak, mut tf_peak, mut off) =
        (0usize, 0.0f64, 0usize, 0.0f64, f64::NEG_INFINITY, 0usize);
    for (k, rs) in samples.iter().enumerate() {
        let k1 = f(x, rs.z[0], rs.zd[0]);
        let k2 = f(add(x, k1, dt / 2.0), rs.z[1], rs.zd[1]);
        let k3 = f(add(x, k2, dt / 2.0), rs.z[2], rs.zd[2]);
        let k4 = f(add(x, k3, dt), rs.z[3], rs.zd[3]);
        x = std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        // Outputs at the step's end: zr at the end, zr' of the last stage.
        let (fs, bump, rebound, tire_force) = forces(x, rs.z_end, rs.zd[3]);
        let acc = -fs / ms;
        let ws = x[0] - x[2];
        let kd = (w_static - tire_force) / w_static;
        let mut u = acc;
        for (bq, st) in wk.sections.iter().zip(wk_state.iter_mut()) {
            let y = bq.b0 * u + st[0];
            st[0] = bq.b1 * u - bq.a1 * y + st[1];
            st[1] = bq.b2 * u - bq.a2 * y;
            u = y;
        }
        if k >= warm {
            acc2 += acc * acc;
            ws2 += ws * ws;
            tire2 += kd * kd;
            aw2 += u * u;
            aw4 += u.powi(4);
            ws_max = ws_max.max(ws);
            ws_min = ws_min.min(ws);
            acc_peak = acc_peak.max(acc.abs());
            tire_peak = tire_peak.max(kd.abs());
            aw_peak = aw_peak.max(u.abs());
            bump_n += usize::from(bump > 0.0);
            bump_peak = bump_peak.max(bump);
            reb_n += usize::from(rebound > 0.0);
            reb_peak = reb_peak.max(rebound);
            tf_peak = tf_peak.max(tire_force);
            off += usize::from(tire_force <= 0.0);
        }
    }
    let n = (samples.len() - warm) as f64;
    vec![
        ("rms acceleration", (acc2 / n).sqrt()),
        ("rms workspace", (ws2 / n).sqrt()),
        ("rms tire load", (tire2 / n).sqrt()),
        ("max workspace", ws_max),
        ("min workspace", ws_min),
        ("peak acceleration", acc_peak),
        ("peak tire load", tire_peak),
        ("weighted rms", (aw2 / n).sqrt()),
        ("vdv", (aw4 * dt).powf(0.25)),
        ("peak bump-stop force", bump_peak),
        ("peak rebound-stop force", reb_peak),
        ("peak tire force", tf_peak),
        ("bump-stop contact", bump_n as f64 * dt),
        ("rebound-stop contact", reb_n as f64 * dt),
        ("time off the ground", off as f64 * dt),
    ]
}

fn kernel_stats(s: &sim::RunStats) -> Vec<f64> {
    vec![
        s.rms_sprung_acceleration_m_s2,
        s.rms_workspace_m,
        s.rms_tire_load_coefficient,
        s.max_workspace_m,
        s.min_workspace_m,
        s.peak_sprung_acceleration_m_s2,
        s.peak_tire_load_coefficient,
        s.weighted_rms_m_s2,
        s.vdv_m_s175,
        s.peak_bump_stop_force_n.unwrap(),
        s.peak_rebound_stop_force_n.unwrap(),
        s.peak_tire_force_n.unwrap(),
        s.bump_stop_contact_s.unwrap(),
        s.rebound_stop_contact_s.unwrap(),
        s.time_off_ground_s,
    ]
}

/// A road on which every element acts: a D-grade random road with bumps of `height_m` at
/// 40 km/h.
fn bumpy_road(height_m: f64) -> RoadKind {
    RoadKind::RandomPulse {
        grade: Grade::D,
        train: PulseTrain {
            pulse: Pulse {
                shape: PulseShape::Cosine,
                height_m,
                length_m: 1.0,
                start_m: 20.0,
            },
            spacing_m: 25.0,
            count: Some(3),
        },
    }
}

fn harsh_road() -> RoadKind {
    bumpy_road(0.12)
}

/// Largest relative difference between the kernel and the plain model, per statistic.
fn disagreements(v: &Vehicle, runs: &[RunSpec], sign: Signs) -> Vec<(String, f64)> {
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 10.0,
        warmup_s: 0.5,
    };
    let (road, speed) = (harsh_road(), 40.0 / 3.6);
    let batched = sim::Sim::new(v, runs, &cfg).road(&road, speed, 5).stats();
    let mut samples = vec![RoadStep::default(); cfg.steps() as usize];
    RoadGen::new(road, speed, cfg.dt_s, 5).fill(&mut samples);
    let warm = (cfg.warmup_s / cfg.dt_s).round() as usize;
    let mut out = Vec::new();
    for (run, got) in runs.iter().zip(&batched) {
        assert!(!got.diverged);
        for ((what, want), g) in plain_run(v, run, &samples, cfg.dt_s, warm, sign)
            .into_iter()
            .zip(kernel_stats(got))
        {
            let scale = if what.contains("contact") || what.contains("off the ground") {
                1.0
            } else {
                want.abs().max(1e-9)
            };
            out.push((
                format!("{:?} {what}: kernel {g}, plain {want}", run.load),
                (want - g).abs() / scale,
            ));
        }
    }
    out
}

#[test]
fn corner_kernel_equals_a_plain_rk4_of_the_nonlinear_model() {
    let v = truck(corner(110.0, 5.0));
    let designs = [
        Suspension::with_ratio(400e3, 27e3, 2.0),
        Suspension::with_ratio(450e3, 30e3, 0.7),
    ];
    let runs: Vec<RunSpec> = designs.iter().flat_map(|&s| both(s)).collect();
    let batched = sim::Sim::new(
        &v,
        &runs,
        &SimConfig {
            dt_s: 0.001,
            duration_s: 10.0,
            warmup_s: 0.5,
        },
    )
    .road(harsh_road(), 40.0 / 3.6, 5)
    .stats();
    // Every element acts on this road: both stops touched, the wheel airborne.
    for (run, s) in runs.iter().zip(&batched) {
        assert!(
            s.peak_bump_stop_force_n.unwrap() > 0.0 || run.load == Load::Empty,
            "{:?}: bump stop never touched",
            run.load
        );
        assert!(
            s.peak_rebound_stop_force_n.unwrap() > 0.0 || run.load == Load::Full,
            "{:?}: rebound stop never touched",
            run.load
        );
    }
    let empty = &batched[0];
    let full = &batched[1];
    assert!(
        empty.time_off_ground_s > 0.0,
        "the wheel never left the ground"
    );
    assert!(empty.rebound_stop_contact_s.unwrap() > 0.0 && full.bump_stop_contact_s.unwrap() > 0.0);
    // The damper passes its knee (peak relative speed well beyond 0.15 m/s) is shown by
    // the blow-off sign test below: reversing it changes the result.
    for (what, d) in disagreements(&v, &runs, AS_MODELLED) {
        assert!(d <= 1e-9, "{what} (relative difference {d:.2e})");
    }
}

#[test]
fn reversing_any_one_element_breaks_the_agreement() {
    let v = truck(corner(110.0, 5.0));
    let runs = both(Suspension::with_ratio(400e3, 27e3, 2.0));
    let flips = [
        (
            "bump stop",
            Signs {
                bump: -1.0,
                ..AS_MODELLED
            },
        ),
        (
            "rebound stop",
            Signs {
                rebound: -1.0,
                ..AS_MODELLED
            },
        ),
        (
            "blow-off damper",
            Signs {
                blow_off: -1.0,
                ..AS_MODELLED
            },
        ),
        (
            "tire lift-off",
            Signs {
                lift_off: -1.0,
                ..AS_MODELLED
            },
        ),
    ];
    for (name, sign) in flips {
        let worst = disagreements(&v, &runs, sign)
            .into_iter()
            .map(|d| d.1)
            .fold(0.0, f64::max);
        assert!(
            worst > 1e-3,
            "with the {name} reversed the plain model still agrees ({worst:.2e}): the test cannot see that element"
        );
    }
}

#[test]
fn free_decay_through_the_bump_stop_and_off_the_ground_conserves_energy() {
    let mut c = corner(110.0, 5.0);
    c.damper = None;
    let mut v = truck(c);
    v.tire_damping_ns_per_m = 0.0;
    let ks = 400e3;
    let run = RunSpec {
        suspension: Suspension::symmetric(ks, 0.0),
        load: Load::Empty,
    };
    let (ms, mu, kt) = (
        v.sprung_mass_empty_kg,
        v.unsprung_mass_kg,
        v.tire_stiffness_n_per_m,
    );
    let delta = ms * G / ks;
    let w_static = (ms + mu) * G;
    let (bump, rebound) = (c.bump_stop.unwrap(), c.rebound_stop.unwrap());
    // 25 mm into the bump stop: d = −(clearance + 25 mm).
    let w0 = -(bump.clearance_m + 0.025) + delta;
    let x0 = sim::InitialState {
        sprung_m: w0,
        ..Default::default()
    };
    let dt = 1e-4;
    let cfg = SimConfig {
        dt_s: dt,
        duration_s: 2.0,
        warmup_s: 0.0,
    };
    let (mut zs, mut zu, mut fb, mut ft): (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) =
        (vec![x0.sprung_m], vec![0.0], vec![], vec![]);
    sim::Sim::new(&v, &[run], &cfg)
        .from_state(x0)
        .trace(1, |b| {
            zs.extend(&b.runs[0].sprung_m);
            zu.extend(&b.runs[0].unsprung_m);
            fb.extend(&b.runs[0].bump_stop_force_n);
            ft.extend(&b.runs[0].tire_force_n);
            Ok(())
        })
        .unwrap();
    assert!(
        fb.iter().any(|&f| f > 0.0) && ft.contains(&0.0),
        "the decay must touch the stop and lift the wheel"
    );
    let tire_energy = |z: f64| {
        let z0 = w_static / kt;
        if z <= z0 {
            0.5 * kt * z * z
        } else {
            0.5 * kt * z0 * z0 + w_static * (z - z0)
        }
    };
    let potential = |zs: f64, zu: f64| {
        let w = zs - zu;
        let d = w - delta;
        0.5 * ks * w * w
            + bump.energy(-d - bump.clearance_m)
            + rebound.energy(d - rebound.clearance_m)
            + tire_energy(zu)
    };
    let e0 = potential(zs[0], zu[0]);
    let mut worst: f64 = 0.0;
    for k in 1..zs.len() - 1 {
        let (vs, vu) = (
            (zs[k + 1] - zs[k - 1]) / (2.0 * dt),
            (zu[k + 1] - zu[k - 1]) / (2.0 * dt),
        );
        let e = 0.5 * ms * vs * vs + 0.5 * mu * vu * vu + potential(zs[k], zu[k]);
        worst = worst.max((e - e0).abs() / e0);
    }
    assert!(worst < 1e-3, "energy drifts by {:.3} %", worst * 100.0);
}

/// Every index, contact time and peak force of one design on `road`, at `dt` and at `dt/2`
/// on the same road realisation (Brownian refinement), with the relative change of each.
fn halving_dt(v: &Vehicle, road: &Road) -> Vec<(String, f64, f64, f64)> {
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 10.0,
        warmup_s: 0.0,
    };
    // The levelled spring sags by its full-load deflection at both loads: a stiffer one keeps
    // both stops within reach.
    let k = if v.corner.spring == SpringKind::Levelled {
        700e3
    } else {
        400e3
    };
    let runs = both(Suspension::with_ratio(k, 27e3, 1.5));
    let a = sim::Sim::new(v, &runs, &cfg)
        .road(road, 40.0 / 3.6, 3)
        .refine(0)
        .stats();
    let b = sim::Sim::new(v, &runs, &cfg)
        .road(road, 40.0 / 3.6, 3)
        .refine(1)
        .stats();
    // The contacts happen, at one load or the other: the comparison includes them.
    let most = |f: &dyn Fn(&sim::RunStats) -> f64| a.iter().map(f).fold(0.0, f64::max);
    assert!(
        most(&|s| s.bump_stop_contact_s.unwrap()) > 0.1,
        "no bump-stop contact: {a:?}"
    );
    assert!(
        most(&|s| s.rebound_stop_contact_s.unwrap()) > 0.05,
        "no rebound-stop contact: {a:?}"
    );
    assert!(
        most(&|s| s.time_off_ground_s) > 0.1,
        "the wheel never leaves the ground: {a:?}"
    );
    let values = |s: &[sim::RunStats]| {
        let mut x: Vec<(String, f64)> = Indexes::new(&s[0], &s[1])
            .to_array()
            .iter()
            .enumerate()
            .map(|(i, v)| (format!("index{}", i + 1), *v))
            .collect();
        for (l, st) in Load::BOTH.iter().zip(s) {
            for (name, val) in [
                ("bump-stop contact", st.bump_stop_contact_s.unwrap()),
                ("peak bump-stop force", st.peak_bump_stop_force_n.unwrap()),
                ("rebound-stop contact", st.rebound_stop_contact_s.unwrap()),
                (
                    "peak rebound-stop force",
                    st.peak_rebound_stop_force_n.unwrap(),
                ),
                ("peak tire force", st.peak_tire_force_n.unwrap()),
                ("time off the ground", st.time_off_ground_s),
                ("peak tire load coefficient", st.peak_tire_load_coefficient),
            ] {
                x.push((format!("{name} {l:?}"), val));
            }
        }
        x
    };
    values(&a)
        .into_iter()
        .zip(values(&b))
        .filter(|((_, x), (_, y))| *x != 0.0 || *y != 0.0) // an element that never acts at this load
        .map(|((name, x), (_, y))| (name, x, y, (x - y).abs() / x.abs().max(1e-12)))
        .collect()
}

#[test]
fn halving_dt_with_contacts_and_tire_damping_changes_every_index_little() {
    // The real tire damping (2 N·s/mm) and every element acting. The tire follows the road
    // enveloped over its 0.25 m contact patch (docs/model.md §3.5), so zr' is continuous and
    // the damping part ct·(zr' − zu') of the tire force that decides contact converges.
    // The road of the plain-RK4 agreement test, on which both stops are touched at both
    // loads, the wheel leaves the ground and the damper passes its knee: every contact lasts
    // long against dt (a contact time counts steps, so it resolves dt per contact). The
    // steel spring and the levelled air spring, each with every other element.
    let road = Road {
        kind: harsh_road(),
        contact_length_m: 0.25,
    };
    for spring in [SpringKind::Linear, SpringKind::Levelled] {
        let v = truck(Corner {
            spring,
            ..corner(110.0, 5.0)
        });
        assert_eq!(v.tire_damping_ns_per_m, 2.0e3);
        let changes = halving_dt(&v, &road);
        assert!(
            changes.len() >= 7 + 2 * 5,
            "every index and every element's figures compared: {changes:?}"
        );
        for (name, x, y, rel) in &changes {
            eprintln!(
                "{spring:?}, {name}: {x} at dt, {y} at dt/2 ({:.3} %)",
                rel * 100.0
            );
        }
        for (name, x, y, rel) in changes {
            assert!(
                rel < 0.01,
                "{spring:?}, {name}: {x} at dt vs {y} at dt/2 ({:.3} %)",
                rel * 100.0
            );
        }
    }
}

#[test]
fn without_the_envelope_tire_damping_on_white_noise_does_not_converge() {
    // The point follower reads zr' = the road filter's white noise: the sampled tire force,
    // and the contact it decides, move by more than 1 % on halving dt (docs/model.md §8.3).
    // The test above passes because of the envelope, not by luck of the road.
    let v = truck(corner(110.0, 5.0));
    let changes = halving_dt(&v, &Road::point(harsh_road()));
    for (name, x, y, rel) in &changes {
        eprintln!(
            "point follower, {name}: {x} at dt, {y} at dt/2 ({:.3} %)",
            rel * 100.0
        );
    }
    let (name, _, _, worst) = changes
        .into_iter()
        .max_by(|a, b| a.3.total_cmp(&b.3))
        .unwrap();
    assert!(
        worst > 0.01,
        "the point follower converges too ({name}: {:.3} %): the envelope test shows nothing",
        worst * 100.0
    );
    // Without tire damping the point follower converges: it is ct·zr' that does not.
    let mut v0 = v;
    v0.tire_damping_ns_per_m = 0.0;
    for (name, x, y, rel) in halving_dt(&v0, &Road::point(harsh_road())) {
        assert!(
            rel < 0.01,
            "ct = 0, {name}: {x} at dt vs {y} at dt/2 ({:.3} %)",
            rel * 100.0
        );
    }
}

#[test]
fn a_levelled_spring_has_the_same_ride_height_and_frequency_empty_and_full() {
    let c = Corner {
        spring: SpringKind::Levelled,
        ..Corner::default()
    };
    let v = truck(c);
    let s = Suspension::symmetric(400e3, 27e3);
    let (e, f) = (
        LinearCorner::new(&v, &s, Load::Empty),
        LinearCorner::new(&v, &s, Load::Full),
    );
    assert!((e.ks - 400e3 * 1500.0 / 4200.0).abs() < 1e-6 && f.ks == 400e3);
    assert!((e.static_deflection_m() - f.static_deflection_m()).abs() < 1e-12);
    let (pe, pf) = (
        e.summary().partial_frequency_hz,
        f.summary().partial_frequency_hz,
    );
    assert!(
        (pe - pf).abs() < 1e-12,
        "partial frequency {pe} empty vs {pf} full"
    );
    // The simulation uses the same stiffness: Index4 at rest is −Δ_F.
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 2.0,
        warmup_s: 0.0,
    };
    let flat = RoadKind::Sine {
        amplitude_m: 0.0,
        wavelength_m: 1.0,
    };
    let r = sim::Sim::new(&v, &both(s), &cfg)
        .road(&flat, 10.0, 1)
        .stats();
    assert!((r[0].static_deflection_m - r[1].static_deflection_m).abs() < 1e-15);
}

#[test]
fn with_lift_off_the_tire_only_pushes() {
    // The paper's design on the D segment at 40 km/h: the linear tire's load coefficient
    // passes 1 when empty; with lift-off it never exceeds 1 and the wheel flies instead.
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 30.0,
        warmup_s: 0.0,
    };
    let s = Suspension::with_ratio(400e3, 27e3, 1.5);
    let road = RoadKind::Random { grade: Grade::D };
    let linear = sim::Sim::new(&truck(Corner::default()), &both(s), &cfg)
        .road(&road, 40.0 / 3.6, 1)
        .stats();
    assert!(linear[0].peak_tire_load_coefficient > 1.0 && linear[0].time_off_ground_s > 0.0);
    assert_eq!(linear[0].peak_tire_force_n, None);
    let lifted = sim::Sim::new(
        &truck(Corner {
            lift_off: true,
            ..Corner::default()
        }),
        &both(s),
        &cfg,
    )
    .road(&road, 40.0 / 3.6, 1)
    .stats();
    assert!(lifted[0].time_off_ground_s > 0.0);
    assert!(lifted[0].peak_tire_force_n.unwrap() > (1500.0 + 450.0) * G);
    assert_eq!(lifted[0].bump_stop_contact_s, None);
    // The traced run has the tire force, 0 whenever the wheel is off the ground.
    let (mut forces, mut kd): (Vec<f64>, Vec<f64>) = (vec![], vec![]);
    sim::Sim::new(
        &truck(Corner {
            lift_off: true,
            ..Corner::default()
        }),
        &both(s)[..1],
        &cfg,
    )
    .road(&road, 40.0 / 3.6, 1)
    .trace(1, |b| {
        forces.extend(&b.runs[0].tire_force_n);
        kd.extend(&b.runs[0].tire_load_coefficient);
        Ok(())
    })
    .unwrap();
    assert!(forces.iter().all(|&f| f >= 0.0));
    assert!(
        kd.iter().all(|&k| k <= 1.0) && kd.contains(&1.0),
        "with lift-off the load coefficient reaches 1 and never exceeds it"
    );
    let airborne = forces.iter().filter(|&&f| f == 0.0).count() as f64 * cfg.dt_s;
    assert!((airborne - lifted[0].time_off_ground_s).abs() < 1e-9);
}
