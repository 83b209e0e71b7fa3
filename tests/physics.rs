//! The physics against exact answers (docs/model.md §7): Lyapunov RMS, ISO 8608 PSD, convergence
//! in dt, static deflections, free decay at the modal eigenvalue, the initial selection, the
//! trends of §5, hybrid joins, determinism, and the Wk weighting.

use suspviz::physics::Indexes;
use suspviz::physics::{self as sim, RunSpec, SimConfig};
use suspviz::physics::{
    G, LinearCorner, Load, Suspension, Vehicle, initial_selection, stationary_rms,
    stationary_rms_enveloped, stationary_rms_on,
};
use suspviz::physics::{
    Grade, Pulse, PulseShape, PulseTrain, Road, RoadGen, RoadKind, RoadStep, Segment, road_gain,
    road_pole,
};
use suspviz::physics::{WkFilter, wk_magnitude_analog};

fn truck() -> Vehicle {
    Vehicle {
        sprung_mass_empty_kg: 1500.0,
        sprung_mass_full_kg: 4200.0,
        unsprung_mass_kg: 450.0,
        tire_stiffness_n_per_m: 1.8e6,
        tire_damping_ns_per_m: 2.0e3,
        corner: Default::default(),
    }
}

fn both(s: Suspension) -> Vec<RunSpec> {
    vec![
        RunSpec {
            suspension: s,
            load: Load::Empty,
        },
        RunSpec {
            suspension: s,
            load: Load::Full,
        },
    ]
}

#[test]
fn initial_selection_matches_the_paper() {
    let (k0, c0) = initial_selection(4200.0, 1.8, 0.4136);
    assert!((k0 / 1e3 - 537.2).abs() < 0.05, "k0 = {} N/mm", k0 / 1e3);
    assert!((c0 / 1e3 - 39.3).abs() < 0.05, "c0 = {} N·s/mm", c0 / 1e3);
}

#[test]
fn partial_frequencies_of_the_paper_case() {
    let v = truck();
    let s = Suspension::symmetric(400e3, 27e3);
    let e = LinearCorner::new(&v, &s, Load::Empty).summary();
    let f = LinearCorner::new(&v, &s, Load::Full).summary();
    assert!(
        (e.partial_frequency_hz - 2.60).abs() < 0.01,
        "{}",
        e.partial_frequency_hz
    );
    assert!(
        (f.partial_frequency_hz - 1.55).abs() < 0.01,
        "{}",
        f.partial_frequency_hz
    );
    assert!(
        (e.partial_damping_ratio - 0.55).abs() < 0.01,
        "{}",
        e.partial_damping_ratio
    );
    assert!(
        (f.partial_damping_ratio - 0.33).abs() < 0.01,
        "{}",
        f.partial_damping_ratio
    );
    // Modal: body below wheel hop, wheel hop near sqrt((ks+kt)/mu)/2π.
    assert!(e.modes.body.frequency_hz < e.modes.wheel_hop.frequency_hz);
    let hop = ((400e3 + 1.8e6) / 450.0f64).sqrt() / std::f64::consts::TAU;
    assert!((f.modes.wheel_hop.frequency_hz - hop).abs() / hop < 0.05);
}

#[test]
fn overdamped_modes_are_reported_not_crashed() {
    let v = truck();
    let s = Suspension::symmetric(50e3, 400e3); // enormous damping
    let m = LinearCorner::new(&v, &s, Load::Empty).modes();
    // The damper locks the suspension: the relative motion is the overdamped pair (the
    // wheel hop's branch), and the mode in which the sprung mass moves most is the whole
    // vehicle bouncing on its tire, at √(kt/(ms + mu)) (docs/model.md §2.2).
    assert!(m.wheel_hop.overdamped, "{m:?}");
    assert!(m.wheel_hop.damping_ratio >= 1.0 && m.wheel_hop.frequency_hz.is_finite());
    let locked_hz = (v.tire_stiffness_n_per_m / (v.sprung_mass_empty_kg + v.unsprung_mass_kg))
        .sqrt()
        / std::f64::consts::TAU;
    assert!(
        !m.body.overdamped && (m.body.frequency_hz / locked_hz - 1.0).abs() < 0.01,
        "{m:?}: the locked corner's bounce is at {locked_hz} Hz"
    );
}

/// Test 1: simulated RMS within 3 % of the exact stationary values.
#[test]
fn random_road_rms_converges_to_lyapunov() {
    let v = truck();
    let cases = [
        (400e3, 27e3, 20.0),
        (537.2e3, 39.3e3, 40.0),
        (300e3, 15e3, 30.0),
    ];
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 1000.0,
        warmup_s: 20.0,
    };
    for (k, c, kmh) in cases {
        let s = Suspension::symmetric(k, c);
        let speed = kmh / 3.6;
        let road = RoadKind::Random { grade: Grade::C };
        // Three seeds pooled (mean squares averaged) keep the statistical error near 1 %.
        let seeds = [11u64, 12, 13];
        let mut ms = [[0.0f64; 3]; 2];
        for seed in seeds {
            let r = sim::Sim::new(&v, &both(s), &cfg)
                .road(&road, speed, seed)
                .stats();
            for (l, st) in r.iter().enumerate() {
                ms[l][0] += st.rms_sprung_acceleration_m_s2.powi(2) / 3.0;
                ms[l][1] += st.rms_workspace_m.powi(2) / 3.0;
                ms[l][2] += st.rms_tire_load_coefficient.powi(2) / 3.0;
            }
        }
        for (l, load) in Load::BOTH.iter().enumerate() {
            let exact = stationary_rms(
                &LinearCorner::new(&v, &s, *load),
                road_pole(),
                road_gain(Grade::C, speed),
            )
            .unwrap();
            let pairs = [
                (
                    "acceleration",
                    ms[l][0].sqrt(),
                    exact.sprung_acceleration_m_s2,
                ),
                ("workspace", ms[l][1].sqrt(), exact.workspace_m),
                ("tire load", ms[l][2].sqrt(), exact.tire_load_coefficient),
            ];
            for (what, sim, ex) in pairs {
                let err = (sim - ex).abs() / ex;
                assert!(
                    err < 0.03,
                    "{what} {load:?} k={k} c={c} v={kmh}: sim {sim} exact {ex} ({:.2} %)",
                    err * 100.0
                );
            }
        }
    }
}

/// The tire's envelope (docs/model.md §3.5) on a sine road is the exact steady state of the
/// first-order low-pass `e' = (z − e)/τ`, `τ = L/(2V)`: amplitude `1/√(1 + (ωτ)²)`, lag
/// `atan(ωτ)`, and the velocity the tire reads is its derivative.
#[test]
fn the_envelope_of_a_sine_road_is_the_first_order_low_pass() {
    let (a, lambda, l, v, dt) = (0.01, 2.0, 0.25, 40.0 / 3.6, 0.001);
    let road = Road {
        kind: RoadKind::Sine {
            amplitude_m: a,
            wavelength_m: lambda,
        },
        contact_length_m: l,
    };
    let (tau, w) = (l / (2.0 * v), std::f64::consts::TAU * v / lambda);
    assert_eq!(road.envelope_time_constant_s(v), Some(tau));
    let (gain, lag) = (1.0 / (1.0 + (w * tau).powi(2)).sqrt(), (w * tau).atan());
    let mut steps = vec![RoadStep::default(); 3000];
    RoadGen::new(road, v, dt, 1).fill(&mut steps);
    let (mut worst_z, mut worst_zd) = (0.0f64, 0.0f64);
    // After 1 s (90 time constants) the start-up transient is gone.
    for (k, s) in steps.iter().enumerate().skip(1000) {
        let t_end = (k + 1) as f64 * dt;
        worst_z = worst_z.max((s.z_end - a * gain * (w * t_end - lag).sin()).abs());
        let t = k as f64 * dt;
        worst_zd = worst_zd.max((s.zd[0] - a * gain * w * (w * t - lag).cos()).abs());
    }
    assert!(
        worst_z < 1e-6 * a,
        "enveloped height off the exact steady state by {worst_z:e} m"
    );
    assert!(
        worst_zd < 1e-5 * a * w,
        "enveloped velocity off the exact steady state by {worst_zd:e} m/s"
    );
    // The envelope is felt: the attenuation here is 7 %, far beyond the tolerance.
    assert!(1.0 - gain > 0.05);
}

/// The envelope's unrolled stages (folded with the road filter's on a random road, applied to
/// the generated stages when the road has pulses) are the RK4 of `e' = (z − e)/τ` stepped
/// plainly, stage after stage, on the point follower's road.
#[test]
fn the_envelope_is_the_rk4_of_its_equation_on_the_generated_road() {
    let (v, dt, l) = (40.0 / 3.6, 0.001, 0.25);
    let tau = l / (2.0 * v);
    let pulses = PulseTrain {
        pulse: Pulse {
            shape: PulseShape::Cosine,
            height_m: 0.05,
            length_m: 1.0,
            start_m: 5.0,
        },
        spacing_m: 8.0,
        count: None,
    };
    for kind in [
        RoadKind::Random { grade: Grade::D },
        RoadKind::RandomPulse {
            grade: Grade::D,
            train: pulses,
        },
    ] {
        let n = 20_000;
        let (mut point, mut env) = (vec![RoadStep::default(); n], vec![RoadStep::default(); n]);
        RoadGen::new(Road::point(kind.clone()), v, dt, 7).fill(&mut point);
        RoadGen::new(
            Road {
                kind: kind.clone(),
                contact_length_m: l,
            },
            v,
            dt,
            7,
        )
        .fill(&mut env);
        let mut e = 0.0;
        let mut worst = 0.0f64;
        let scale = point.iter().map(|s| s.z_end.abs()).fold(0.0, f64::max);
        for (p, got) in point.iter().zip(&env) {
            let f = |z: f64, e: f64| (z - e) / tau;
            let e1 = e;
            let k1 = f(p.z[0], e1);
            let e2 = e + 0.5 * dt * k1;
            let k2 = f(p.z[1], e2);
            let e3 = e + 0.5 * dt * k2;
            let k3 = f(p.z[2], e3);
            let e4 = e + dt * k3;
            let k4 = f(p.z[3], e4);
            e += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            for (a, b) in [
                (e1, got.z[0]),
                (e2, got.z[1]),
                (e3, got.z[2]),
                (e4, got.z[3]),
                (e, got.z_end),
            ] {
                worst = worst.max((a - b).abs() / scale);
            }
            for (a, b) in [
                (k1, got.zd[0]),
                (k2, got.zd[1]),
                (k3, got.zd[2]),
                (k4, got.zd[3]),
            ] {
                worst = worst.max((a - b).abs() * tau / scale);
            }
        }
        assert!(
            worst < 1e-12,
            "{}: the envelope differs from its plain RK4 by {worst:e} of the road's range",
            kind.name()
        );
        // And it is not the point follower's road.
        let moved = point
            .iter()
            .zip(&env)
            .map(|(p, g)| (p.zd[0] - g.zd[0]).abs())
            .fold(0.0, f64::max);
        assert!(
            moved * tau / scale > 1e-3,
            "{}: the envelope changes nothing",
            kind.name()
        );
    }
}

/// With a contact length the Lyapunov estimate (docs/model.md §7.1) carries the envelope as a
/// sixth state, and the simulation through the enveloped road converges to it; the point
/// follower's estimate differs by more than the tolerance, so the test sees the envelope.
#[test]
fn enveloped_random_road_rms_converges_to_the_six_state_lyapunov() {
    let v = truck();
    let (s, kmh, l) = (Suspension::symmetric(537.2e3, 39.3e3), 40.0, 1.0);
    let speed = kmh / 3.6;
    let road = Road {
        kind: RoadKind::Random { grade: Grade::C },
        contact_length_m: l,
    };
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 1000.0,
        warmup_s: 20.0,
    };
    let seeds = [11u64, 12, 13];
    let mut ms = [[0.0f64; 3]; 2];
    for seed in seeds {
        for (l, st) in sim::Sim::new(&v, &both(s), &cfg)
            .road(&road, speed, seed)
            .stats()
            .iter()
            .enumerate()
        {
            ms[l][0] += st.rms_sprung_acceleration_m_s2.powi(2) / 3.0;
            ms[l][1] += st.rms_workspace_m.powi(2) / 3.0;
            ms[l][2] += st.rms_tire_load_coefficient.powi(2) / 3.0;
        }
    }
    for (i, load) in Load::BOTH.iter().enumerate() {
        let lin = LinearCorner::new(&v, &s, *load);
        let exact = stationary_rms_enveloped(
            &lin,
            road_pole(),
            road_gain(Grade::C, speed),
            l / (2.0 * speed),
        )
        .unwrap();
        assert_eq!(stationary_rms_on(&road, &lin, speed), Some(exact));
        let point = stationary_rms(&lin, road_pole(), road_gain(Grade::C, speed)).unwrap();
        let pairs = [
            (
                "acceleration",
                ms[i][0].sqrt(),
                exact.sprung_acceleration_m_s2,
                point.sprung_acceleration_m_s2,
            ),
            (
                "workspace",
                ms[i][1].sqrt(),
                exact.workspace_m,
                point.workspace_m,
            ),
            (
                "tire load",
                ms[i][2].sqrt(),
                exact.tire_load_coefficient,
                point.tire_load_coefficient,
            ),
        ];
        for (what, sim, ex, pt) in pairs {
            let err = (sim - ex).abs() / ex;
            eprintln!("{what} {load:?}: sim {sim:.5} enveloped {ex:.5} point {pt:.5}");
            assert!(
                err < 0.03,
                "{what} {load:?}: sim {sim} exact {ex} ({:.2} %)",
                err * 100.0
            );
            if what == "acceleration" {
                assert!(
                    (pt - ex).abs() / ex > 0.06,
                    "{what} {load:?}: the envelope changes nothing ({pt} vs {ex})"
                );
            }
        }
    }
}

/// Radix-2 FFT magnitude squared (test helper).
fn fft_power(x: &[f64]) -> Vec<f64> {
    use std::f64::consts::PI;
    let n = x.len();
    assert!(n.is_power_of_two());
    let mut re: Vec<f64> = x.to_vec();
    let mut im = vec![0.0; n];
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = (ang * k as f64).sin_cos();
                let (a, b) = (start + k, start + k + len / 2);
                let tr = re[b] * c - im[b] * s;
                let ti = re[b] * s + im[b] * c;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len <<= 1;
    }
    re.iter().zip(&im).map(|(r, i)| r * r + i * i).collect()
}

/// Test 2: Welch PSD of the generated profile vs the ISO 8608 line, in spatial frequency.
#[test]
fn road_psd_matches_iso_8608() {
    let dt = 0.001;
    for grade in [Grade::B, Grade::D] {
        for kmh in [36.0, 72.0] {
            let v = kmh / 3.6;
            // Several road realisations of 2400 s each, sampled at the step (no decimation,
            // so no aliasing), Hann-windowed 65.5 s segments with 50 % overlap.
            let fs = 1.0 / dt;
            let seg = 1 << 16;
            let hann: Vec<f64> = (0..seg)
                .map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / seg as f64).cos())
                .collect();
            let u: f64 = hann.iter().map(|w| w * w).sum();
            let mut psd = vec![0.0; seg / 2];
            let mut count = 0.0;
            for seed in 1..=6 {
                let mut g = RoadGen::new(RoadKind::Random { grade }, v, dt, seed);
                let mut buf = vec![RoadStep::default(); (2400.0 / dt) as usize];
                g.fill(&mut buf);
                let z: Vec<f64> = buf.iter().map(|s| s.z_end).collect();
                let mut start = 0;
                while start + seg <= z.len() {
                    let mean = z[start..start + seg].iter().sum::<f64>() / seg as f64;
                    let x: Vec<f64> = (0..seg).map(|i| (z[start + i] - mean) * hann[i]).collect();
                    let p = fft_power(&x);
                    for k in 1..seg / 2 {
                        psd[k] += 2.0 * p[k] / (fs * u); // one-sided temporal PSD, m²/Hz
                    }
                    count += 1.0;
                    start += seg / 2;
                }
            }
            // Compare in 8 log bands over 0.05–2 1/m; spatial PSD = temporal PSD · V.
            let edges: Vec<f64> = (0..=8)
                .map(|i| 0.05 * (40f64).powf(i as f64 / 8.0))
                .collect();
            for b in 0..8 {
                let (mut s, mut ref_, mut n) = (0.0, 0.0, 0);
                for (k, p) in psd.iter().enumerate().take(seg / 2).skip(1) {
                    let f = k as f64 * fs / seg as f64;
                    let nn = f / v;
                    if nn >= edges[b] && nn < edges[b + 1] {
                        s += p / count * v;
                        ref_ += grade.spatial_psd_m3(nn);
                        n += 1;
                    }
                }
                assert!(n > 3);
                let ratio = s / ref_;
                assert!(
                    (ratio - 1.0).abs() < 0.05,
                    "grade {grade:?} {kmh} km/h band {b} ({:.3}-{:.3}): ratio {ratio:.4}",
                    edges[b],
                    edges[b + 1]
                );
            }
        }
    }
}

/// Test 3: halving dt (same road realisation, refined) changes each index by < 0.5 %.
#[test]
fn halving_dt_changes_indexes_little() {
    let v = truck();
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 60.0,
        warmup_s: 0.0,
    };
    let runs = both(Suspension::with_ratio(400e3, 27e3, 1.5));
    for road in [
        RoadKind::Random { grade: Grade::C },
        RoadKind::SinglePulse {
            pulse: Pulse {
                shape: PulseShape::Cosine,
                height_m: 0.05,
                length_m: 1.0,
                start_m: 20.0,
            },
        },
    ] {
        let a = sim::Sim::new(&v, &runs, &cfg)
            .road(&road, 30.0 / 3.6, 3)
            .refine(0)
            .stats();
        let b = sim::Sim::new(&v, &runs, &cfg)
            .road(&road, 30.0 / 3.6, 3)
            .refine(1)
            .stats();
        let (ia, ib) = (
            Indexes::new(&a[0], &a[1]).to_array(),
            Indexes::new(&b[0], &b[1]).to_array(),
        );
        for (i, (x, y)) in ia.iter().zip(ib).enumerate() {
            let rel = (x - y).abs() / x.abs().max(1e-12);
            assert!(
                rel < 0.005,
                "{}: index{} {x} vs {y} ({:.3} %)",
                road.name(),
                i + 1,
                rel * 100.0
            );
        }
    }
}

/// Test 4: zero road, zero response; static deflections m·g/k.
#[test]
fn zero_road_gives_zero_response() {
    let v = truck();
    let road = RoadKind::Sine {
        amplitude_m: 0.0,
        wavelength_m: 10.0,
    };
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 5.0,
        warmup_s: 0.0,
    };
    let s = Suspension::with_ratio(400e3, 27e3, 2.0);
    let r = sim::Sim::new(&v, &both(s), &cfg)
        .road(&road, 10.0, 1)
        .stats();
    for (st, load) in r.iter().zip(Load::BOTH) {
        assert_eq!(st.rms_sprung_acceleration_m_s2, 0.0);
        assert_eq!(st.rms_workspace_m, 0.0);
        let ms = v.sprung_mass_kg(load);
        assert!((st.static_deflection_m - ms * G / 400e3).abs() < 1e-15);
    }
    let ix = Indexes::new(&r[0], &r[1]);
    assert!((ix.index4 + 1500.0 * G / 400e3).abs() < 1e-12);
    assert!((ix.index5 + 4200.0 * G / 400e3).abs() < 1e-12);
}

/// Test 5: free decay from an initial displacement oscillates and decays at the body
/// eigenvalue's frequency and rate.
#[test]
fn free_decay_follows_the_body_eigenvalue() {
    let v = truck();
    let s = Suspension::symmetric(400e3, 8e3);
    let cfg = SimConfig {
        dt_s: 0.0005,
        duration_s: 6.0,
        warmup_s: 0.0,
    };
    let modes = LinearCorner::new(&v, &s, Load::Full).modes();
    for (initial, what) in [
        (
            sim::InitialState {
                sprung_m: 0.05,
                ..Default::default()
            },
            "sprung displaced",
        ),
        (
            sim::InitialState {
                sprung_m: 0.03,
                unsprung_m: 0.01,
                ..Default::default()
            },
            "both displaced",
        ),
    ] {
        let runs = vec![RunSpec {
            suspension: s,
            load: Load::Full,
        }];
        let mut zs = vec![initial.sprung_m];
        let mut t = vec![0.0];
        sim::Sim::new(&v, &runs, &cfg)
            .from_state(initial)
            .trace(1, |b| {
                t.extend_from_slice(&b.t_s);
                zs.extend_from_slice(&b.runs[0].sprung_m);
                Ok(())
            })
            .unwrap();
        // Peaks of zs once the (fast, well damped) wheel-hop transient has died out.
        let mut peaks = Vec::new();
        for i in 1..zs.len() - 1 {
            if t[i] > 0.5 && zs[i] > zs[i - 1] && zs[i] >= zs[i + 1] && zs[i] > 0.0 {
                peaks.push((t[i], zs[i]));
            }
        }
        assert!(peaks.len() >= 3, "{what}: {peaks:?}");
        let fd = 2.0 / (peaks[2].0 - peaks[0].0);
        assert!(
            (fd - modes.body.damped_frequency_hz).abs() / modes.body.damped_frequency_hz < 0.01,
            "{what}: fd {fd} vs {:?}",
            modes.body
        );
        let rate = (peaks[0].1 / peaks[2].1).ln() / (peaks[2].0 - peaks[0].0);
        assert!(
            (rate - modes.body.decay_rate_per_s).abs() / modes.body.decay_rate_per_s < 0.02,
            "{what}: rate {rate} vs {:?}",
            modes.body
        );
    }
}

/// Test 7: the trends of docs/model.md §5 on a hybrid A–D road.
#[test]
fn trends_hold_on_a_hybrid_road() {
    let v = truck();
    let road = RoadKind::Hybrid {
        segments: [Grade::A, Grade::B, Grade::C, Grade::D]
            .map(|grade| Segment {
                grade,
                duration_s: 30.0,
            })
            .to_vec(),
    };
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 120.0,
        warmup_s: 0.0,
    };
    let (k0, c0) = initial_selection(4200.0, 1.8, 0.4136);
    let index = |s: Suspension| {
        let r = sim::Sim::new(&v, &both(s), &cfg)
            .road(&road, 30.0 / 3.6, 1)
            .stats();
        Indexes::new(&r[0], &r[1])
    };
    let (soft, stiff) = (
        index(Suspension::symmetric(0.5 * k0, c0)),
        index(Suspension::symmetric(1.5 * k0, c0)),
    );
    assert!(
        stiff.index1 > soft.index1 && stiff.index2 > soft.index2 && stiff.index3 > soft.index3,
        "{soft:?} {stiff:?}"
    );
    let (low, high) = (
        index(Suspension::symmetric(k0, 0.5 * c0)),
        index(Suspension::symmetric(k0, 1.5 * c0)),
    );
    assert!(
        high.index1 > low.index1 && high.index2 > low.index2 && high.index3 > low.index3,
        "{low:?} {high:?}"
    );
    assert!(
        high.index6 < low.index6 && high.index7 < low.index7,
        "{low:?} {high:?}"
    );
}

/// Test 8: no jump at a hybrid join; same seed same output, another seed another.
#[test]
fn hybrid_joins_are_continuous_and_seeds_reproduce() {
    let road = RoadKind::Hybrid {
        segments: vec![
            Segment {
                grade: Grade::A,
                duration_s: 1.0,
            },
            Segment {
                grade: Grade::D,
                duration_s: 1.0,
            },
        ],
    };
    let dt = 0.001;
    let mut g = RoadGen::new(road.clone(), 10.0, dt, 5);
    let mut buf = vec![RoadStep::default(); 2000];
    g.fill(&mut buf);
    let z: Vec<f64> = buf.iter().map(|s| s.z_end).collect();
    let typical = z
        .windows(2)
        .skip(1000)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    let jump = (z[1000] - z[999]).abs();
    assert!(
        jump <= typical * 1.0001,
        "jump {jump} vs largest step in segment D {typical}"
    );
    // The filter state carries across: the road right after the join continues from the
    // value right before it (one step of change, not a reset to zero).
    assert!((buf[1000].z[0] - buf[999].z_end).abs() < 1e-15);

    let v = truck();
    let cfg = SimConfig {
        dt_s: dt,
        duration_s: 2.0,
        warmup_s: 0.0,
    };
    let runs = both(Suspension::symmetric(400e3, 27e3));
    let a = sim::Sim::new(&v, &runs, &cfg).road(&road, 10.0, 5).stats();
    let b = sim::Sim::new(&v, &runs, &cfg).road(&road, 10.0, 5).stats();
    let c = sim::Sim::new(&v, &runs, &cfg).road(&road, 10.0, 6).stats();
    assert_eq!(a, b);
    assert_ne!(
        a[0].rms_sprung_acceleration_m_s2,
        c[0].rms_sprung_acceleration_m_s2
    );
}

/// Test 9: |Wk| against ISO 2631-1's check values, analog definition and digital filter.
#[test]
fn wk_matches_iso_2631_check_values() {
    let checks = [
        (0.5, 0.418),
        (1.0, 0.482),
        (4.0, 0.967),
        (6.3, 1.054),
        (10.0, 0.988),
        (16.0, 0.768),
        (80.0, 0.132),
    ];
    let dt = 0.001;
    let digital = WkFilter::new(dt);
    for (f, want) in checks {
        let a = wk_magnitude_analog(f);
        assert!(
            (a - want).abs() / want < 0.02,
            "analog |Wk({f})| = {a}, ISO {want}"
        );
        let d = digital.magnitude(f, dt);
        assert!(
            (d - want).abs() / want < 0.02,
            "digital |Wk({f})| = {d} at dt = {dt}, ISO {want}"
        );
    }
}

/// A batch gives the same statistics whichever lane a run sits in and whatever runs share it.
#[test]
fn lanes_are_independent() {
    let v = truck();
    let road = RoadKind::Random { grade: Grade::C };
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 3.0,
        warmup_s: 0.0,
    };
    let s = Suspension::with_ratio(450e3, 30e3, 1.5);
    let alone = sim::Sim::new(&v, &both(s), &cfg)
        .road(&road, 8.0, 2)
        .stats();
    let mut many: Vec<RunSpec> = (0..20)
        .map(|i| RunSpec {
            suspension: Suspension::symmetric(300e3 + 1e4 * i as f64, 20e3),
            load: Load::Full,
        })
        .collect();
    many.splice(17..17, both(s));
    let r = sim::Sim::new(&v, &many, &cfg).road(&road, 8.0, 2).stats();
    assert_eq!(r[17], alone[0]);
    assert_eq!(r[18], alone[1]);
}

/// Batches of one road stepped together (`Sim::stats` makes the road once for up to four of
/// them) give each run the bits of its batch stepped alone, on its own generated road: on a
/// random road with pulses and an envelope, refined, on a tape, and counting load cycles.
#[test]
fn batches_in_step_equal_batches_alone() {
    let v = truck();
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 2.0,
        warmup_s: 0.3,
    };
    let road = Road {
        kind: RoadKind::RandomPulse {
            grade: Grade::C,
            train: PulseTrain {
                pulse: Pulse {
                    shape: PulseShape::HalfSine,
                    height_m: 0.04,
                    length_m: 0.4,
                    start_m: 2.0,
                },
                spacing_m: 5.0,
                count: None,
            },
        },
        contact_length_m: 0.2,
    };
    // Five batches (the last short): four in step, then one.
    let runs: Vec<RunSpec> = (0..75)
        .map(|i| RunSpec {
            suspension: Suspension::with_ratio(
                250e3 + 7e3 * i as f64,
                15e3 + 400.0 * i as f64,
                1.0 + 0.02 * i as f64,
            ),
            load: if i % 2 == 0 { Load::Empty } else { Load::Full },
        })
        .collect();
    let damage = Some(sim::DamageCount {
        exponent: 5.0,
        suspension_force: true,
        tire_force: true,
        speed_m_s: 9.0,
    });
    let tape = std::sync::Arc::new(sim::RoadTape::record(&road, 9.0, 4, &cfg));
    type Make<'a> = Box<dyn Fn(&'a [RunSpec]) -> sim::Sim<'a> + 'a>;
    let (v, cfg, road, tape) = (&v, &cfg, &road, &tape);
    let sources: [(&str, Make); 4] = [
        (
            "generated",
            Box::new(move |r| sim::Sim::new(v, r, cfg).road(road, 9.0, 4)),
        ),
        (
            "refined",
            Box::new(move |r| sim::Sim::new(v, r, cfg).road(road, 9.0, 4).refine(1)),
        ),
        (
            "tape",
            Box::new(move |r| sim::Sim::new(v, r, cfg).tape(tape)),
        ),
        (
            "damage",
            Box::new(move |r| {
                sim::Sim::new(v, r, cfg)
                    .count_damage(damage)
                    .road(road, 9.0, 4)
            }),
        ),
    ];
    for (what, make) in &sources {
        let together = make(&runs).stats();
        let alone: Vec<_> = runs
            .chunks(sim::LANES)
            .flat_map(|batch| make(batch).stats())
            .collect();
        assert_eq!(together.len(), runs.len());
        for (i, (a, b)) in together.iter().zip(&alone).enumerate() {
            assert_eq!(a, b, "{what}: run {i}");
            assert!(!a.diverged, "{what}: run {i}");
        }
        if *what == "damage" {
            assert!(together.iter().all(|s| s.tire_damage_per_km.unwrap() > 0.0));
        }
    }
}

#[test]
fn a_step_too_coarse_is_refused_with_dt_and_the_mode() {
    let v = truck();
    let cfg = SimConfig {
        dt_s: 0.008,
        duration_s: 10.0,
        warmup_s: 0.0,
    };
    let e = sim::check(&v, &both(Suspension::symmetric(400e3, 27e3)), 10.0, &cfg)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("dt_s = 0.008") && e.contains("wheel-hop") && e.contains("Hz"),
        "{e}"
    );
}

#[test]
fn non_physical_parameters_are_errors_naming_the_value() {
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 10.0,
        warmup_s: 0.0,
    };
    let runs = both(Suspension::symmetric(400e3, 27e3));
    let mut v = truck();
    v.sprung_mass_empty_kg = -3.0;
    let e = sim::check(&v, &runs, 10.0, &cfg).unwrap_err().to_string();
    assert!(
        e.contains("sprung_mass_empty_kg") && e.contains("-3") && e.contains("> 0"),
        "{e}"
    );
    let mut v = truck();
    v.unsprung_mass_kg = f64::NAN;
    assert!(
        sim::check(&v, &runs, 10.0, &cfg)
            .unwrap_err()
            .to_string()
            .contains("NaN")
    );
    let bad = both(Suspension::symmetric(400e3, -1.0));
    assert!(
        sim::check(&truck(), &bad, 10.0, &cfg)
            .unwrap_err()
            .to_string()
            .contains("damping")
    );
    for (dt, dur) in [(0.0, 10.0), (-0.001, 10.0), (0.001, 0.0), (0.001, -5.0)] {
        let cfg = SimConfig {
            dt_s: dt,
            duration_s: dur,
            warmup_s: 0.0,
        };
        assert!(
            sim::check(&truck(), &runs, 10.0, &cfg).is_err(),
            "dt {dt} duration {dur}"
        );
    }
    assert!(
        Grade::parse("Z")
            .unwrap_err()
            .to_string()
            .contains("A, B, C")
    );
}

/// The batched kernel (transformed coordinates, three passes, runtime dispatch) against a
/// plain one-run RK4 of docs/model.md §1 in `(zs, zs', zu, zu')`, written out here from the
/// equations, on the same road samples: asymmetric dampers both ways round (ratio 2 and 0.5),
/// a random road and a pulse, every statistic.
#[test]
fn batched_kernel_equals_a_plain_rk4_of_the_model() {
    let v = truck();
    let (mu, kt, ctire) = (
        v.unsprung_mass_kg,
        v.tire_stiffness_n_per_m,
        v.tire_damping_ns_per_m,
    );
    let cfg = SimConfig {
        dt_s: 0.001,
        duration_s: 8.0,
        warmup_s: 0.5,
    };
    let dt = cfg.dt_s;
    let designs = [
        Suspension::with_ratio(400e3, 27e3, 2.0),
        Suspension::with_ratio(350e3, 30e3, 0.5),
    ];
    let runs: Vec<RunSpec> = designs.iter().flat_map(|&s| both(s)).collect();
    for road in [
        RoadKind::Random { grade: Grade::D },
        RoadKind::SinglePulse {
            pulse: Pulse {
                shape: PulseShape::Cosine,
                height_m: 0.08,
                length_m: 0.8,
                start_m: 10.0,
            },
        },
    ] {
        let speed = 40.0 / 3.6;
        let batched = sim::Sim::new(&v, &runs, &cfg).road(&road, speed, 5).stats();
        let steps = cfg.steps() as usize;
        let mut samples = vec![RoadStep::default(); steps];
        RoadGen::new(road.clone(), speed, dt, 5).fill(&mut samples);
        for (run, got) in runs.iter().zip(&batched) {
            let (s, ms) = (run.suspension, v.sprung_mass_kg(run.load));
            let f = |x: [f64; 4], zr: f64, zrd: f64| {
                let [zs, vs, zu, vu] = x;
                let rel = vs - vu;
                let c = if rel > 0.0 {
                    s.tension_damping_ns_per_m
                } else {
                    s.compression_damping_ns_per_m
                };
                let fs = s.stiffness_n_per_m * (zs - zu) + c * rel;
                let ft = kt * (zu - zr) + ctire * (vu - zrd);
                [vs, -fs / ms, vu, (fs - ft) / mu]
            };
            let add = |x: [f64; 4], k: [f64; 4], h: f64| {
                std::array::from_fn::<f64, 4, _>(|i| x[i] + h * k[i])
            };
            let wk = WkFilter::new(dt);
            let mut wk_state = [[0.0f64; 2]; 4];
            let mut x = [0.0; 4];
            let warm = (cfg.warmup_s / dt).round() as usize;
            let (mut acc2, mut ws2, mut tire2, mut aw2, mut aw4) = (0.0, 0.0, 0.0, 0.0, 0.0);
            let (mut ws_max, mut ws_min, mut acc_peak, mut tire_peak, mut aw_peak, mut off) = (
                f64::NEG_INFINITY,
                f64::INFINITY,
                0.0f64,
                0.0f64,
                0.0f64,
                0usize,
            );
            for (k, r) in samples.iter().enumerate() {
                let k1 = f(x, r.z[0], r.zd[0]);
                let k2 = f(add(x, k1, dt / 2.0), r.z[1], r.zd[1]);
                let k3 = f(add(x, k2, dt / 2.0), r.z[2], r.zd[2]);
                let k4 = f(add(x, k3, dt), r.z[3], r.zd[3]);
                x = std::array::from_fn(|i| {
                    x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                });
                let acc = f(x, 0.0, 0.0)[1];
                let ws = x[0] - x[2];
                let tire = (x[2] - r.z_end) * kt / ((ms + mu) * G);
                // Wk in direct form I of each section: y = b·[x, x1, x2] − a·[y1, y2].
                let mut u = acc;
                for (b, st) in wk.sections.iter().zip(wk_state.iter_mut()) {
                    let y = b.b0 * u + st[0];
                    st[0] = b.b1 * u - b.a1 * y + st[1];
                    st[1] = b.b2 * u - b.a2 * y;
                    u = y;
                }
                if k >= warm {
                    acc2 += acc * acc;
                    ws2 += ws * ws;
                    tire2 += tire * tire;
                    aw2 += u * u;
                    aw4 += u.powi(4);
                    ws_max = ws_max.max(ws);
                    ws_min = ws_min.min(ws);
                    acc_peak = acc_peak.max(acc.abs());
                    tire_peak = tire_peak.max(tire.abs());
                    aw_peak = aw_peak.max(u.abs());
                    off += usize::from(tire > 1.0);
                }
            }
            let n = (steps - warm) as f64;
            let want = [
                (
                    "rms acceleration",
                    (acc2 / n).sqrt(),
                    got.rms_sprung_acceleration_m_s2,
                ),
                ("rms workspace", (ws2 / n).sqrt(), got.rms_workspace_m),
                (
                    "rms tire load",
                    (tire2 / n).sqrt(),
                    got.rms_tire_load_coefficient,
                ),
                ("max workspace", ws_max, got.max_workspace_m),
                ("min workspace", ws_min, got.min_workspace_m),
                (
                    "peak acceleration",
                    acc_peak,
                    got.peak_sprung_acceleration_m_s2,
                ),
                ("peak tire load", tire_peak, got.peak_tire_load_coefficient),
                ("weighted rms", (aw2 / n).sqrt(), got.weighted_rms_m_s2),
                ("vdv", (aw4 * dt).powf(0.25), got.vdv_m_s175),
                ("crest factor", aw_peak / (aw2 / n).sqrt(), got.crest_factor),
            ];
            for (what, w, g) in want {
                assert!(
                    (w - g).abs() <= 1e-9 * w.abs().max(1e-9),
                    "{} {:?} r={:.1}: {what} {g} vs plain RK4 {w}",
                    road.name(),
                    run.load,
                    s.ratio()
                );
            }
            assert!(
                (off as f64 * dt - got.time_off_ground_s).abs() < 0.5 * dt,
                "{}: time off ground",
                road.name()
            );
            assert!(!got.diverged);
        }
    }
}

/// A recorded road replays the generator's values: every run on a tape gives the statistics
/// of the same run on its own generated road, bit for bit, over several batches, with a
/// warm-up that ends inside a block, on a hybrid road and on a pulse train.
#[test]
fn a_recorded_road_gives_the_same_bits() {
    let v = truck();
    let runs: Vec<RunSpec> = (0..20)
        .map(|i| RunSpec {
            suspension: Suspension::with_ratio(3e5 + 2e4 * i as f64, 2.5e4, 1.0 + 0.1 * i as f64),
            load: if i % 2 == 0 { Load::Empty } else { Load::Full },
        })
        .collect();
    let cfg = SimConfig {
        dt_s: 1e-3,
        duration_s: 7.0,
        warmup_s: 0.3337,
    };
    let hybrid = RoadKind::Hybrid {
        segments: vec![
            Segment {
                grade: Grade::B,
                duration_s: 3.0,
            },
            Segment {
                grade: Grade::D,
                duration_s: 4.0,
            },
        ],
    };
    let train = RoadKind::RandomPulse {
        grade: Grade::C,
        train: PulseTrain {
            pulse: Pulse {
                shape: PulseShape::Cosine,
                height_m: -0.05,
                length_m: 0.5,
                start_m: 3.0,
            },
            spacing_m: 7.0,
            count: None,
        },
    };
    for road in [hybrid, train] {
        for seed in [1, 7] {
            let tape = std::sync::Arc::new(sim::RoadTape::record(&road, 11.0, seed, &cfg));
            let on_tape = sim::Sim::new(&v, &runs, &cfg).tape(&tape).stats();
            let generated = sim::Sim::new(&v, &runs, &cfg)
                .road(&road, 11.0, seed)
                .stats();
            assert_eq!(on_tape, generated, "{road:?}, seed {seed}");
        }
    }
}

/// The eigenvector of `a` for eigenvalue `l` by inverse iteration (complex LU of `A − l·I`,
/// shifted a hair off the eigenvalue): independent of the library's own formula.
fn eigenvector(
    a: &nalgebra::Matrix4<f64>,
    l: nalgebra::Complex<f64>,
) -> Vec<nalgebra::Complex<f64>> {
    use nalgebra::{Complex, DMatrix, DVector};
    let shift = l * (1.0 + 1e-9) + Complex::new(1e-9, 1e-9);
    let m = DMatrix::<Complex<f64>>::from_fn(4, 4, |i, j| {
        Complex::new(a[(i, j)], 0.0)
            - if i == j {
                shift
            } else {
                Complex::new(0.0, 0.0)
            }
    });
    let lu = m.lu();
    let mut x = DVector::from_fn(4, |i, _| Complex::new(1.0 + i as f64, 0.3));
    for _ in 0..4 {
        x = lu
            .solve(&x)
            .expect("A − l·I is invertible off the eigenvalue");
        let n = x.norm();
        x /= Complex::new(n, 0.0);
    }
    x.iter().copied().collect()
}

/// `ms·|zs|² / (ms·|zs|² + mu·|zu|²)` of the eigenvectors of `mode`, averaged over its roots.
fn sprung_share_of(
    a: &nalgebra::Matrix4<f64>,
    c: &LinearCorner,
    mode: &suspviz::physics::Mode,
) -> f64 {
    use nalgebra::Complex;
    let w = std::f64::consts::TAU * mode.frequency_hz;
    let roots = if mode.overdamped {
        let l1 = -mode.decay_rate_per_s;
        vec![
            Complex::new(l1, 0.0),
            Complex::new(-w * w / mode.decay_rate_per_s, 0.0),
        ]
    } else {
        vec![Complex::new(
            -mode.decay_rate_per_s,
            std::f64::consts::TAU * mode.damped_frequency_hz,
        )]
    };
    let share = |l: Complex<f64>| {
        let v = eigenvector(a, l);
        let (es, eu) = (c.ms * v[0].norm_sqr(), c.mu * v[2].norm_sqr());
        es / (es + eu)
    };
    roots.iter().map(|&l| share(l)).sum::<f64>() / roots.len() as f64
}

#[test]
fn modes_are_labelled_by_eigenvector_where_frequency_order_swaps_them() {
    // The paper's truck empty over hybrid_ad's soft end of the stiffness sweep, damped at
    // up to 1.5 times the initial selection: the body's roots turn real and, paired, can sit
    // above the wheel-hop frequency, where labelling by frequency order swapped the two.
    let v = truck();
    let (k0, c0) = initial_selection(v.sprung_mass_full_kg, 1.8, 0.4136);
    let mut swapped_by_frequency = 0;
    for a in [0.5, 0.55, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5] {
        for b in [0.5, 1.0, 1.5, 2.0, 3.0] {
            let s = Suspension::symmetric(a * k0, b * c0);
            for load in [Load::Empty, Load::Full] {
                let c = LinearCorner::new(&v, &s, load);
                let m = c.modes();
                let a_mat = c.state_matrix();
                let (body, hop) = (
                    sprung_share_of(&a_mat, &c, &m.body),
                    sprung_share_of(&a_mat, &c, &m.wheel_hop),
                );
                assert!(
                    body > hop,
                    "k = {a}·k0, c = {b}·c0, {load:?}: the body mode moves the sprung mass less \
                     ({body:.3}) than the wheel-hop mode ({hop:.3}): {m:?}"
                );
                if m.body.frequency_hz > m.wheel_hop.frequency_hz {
                    swapped_by_frequency += 1;
                }
            }
        }
    }
    // hybrid_ad's softest point at the initial damping, empty: followed down from the stiff
    // end of the sweep root by root, the body's pair stays complex (5.0 Hz) while the wheel
    // hop's turns real (paired, 4.3 Hz): frequency order called the overdamped pair the body.
    let soft = LinearCorner::new(&v, &Suspension::symmetric(0.5 * k0, c0), Load::Empty).modes();
    assert!(
        !soft.body.overdamped && soft.wheel_hop.overdamped,
        "the soft end's body mode is the oscillating one: {soft:?}"
    );
    assert!(
        soft.body.frequency_hz > soft.wheel_hop.frequency_hz,
        "{soft:?}"
    );
    assert!(
        swapped_by_frequency > 0,
        "the sweep holds no design whose body mode lies above its wheel hop: it does not test \
         the case that frequency order mislabels"
    );
}
