//! A road described as the simulation sees it (what `suspviz road` prints and writes,
//! docs/model.md §3.7): a profile file as read, or a scenario's road (generated at its step
//! and seed, or read from its profile), each with the RMS road velocity at its speeds.

use std::sync::Arc;

use crate::error::Num;
use crate::road::profile::{self, Profile, ProfileRoad};
use crate::road::roughness::{self, Described, SpeedRms, Summary};
use crate::road::{Road, RoadGen, RoadKind, RoadStep};
use crate::units::Speed;

/// A scenario's road as the runs drive it: what describing it needs from the scenario.
#[derive(Debug, Clone, Copy)]
pub struct Drive<'a> {
    /// The scenario's name (for the title).
    pub scenario_name: &'a str,
    pub road: &'a Road,
    /// A profile road's description, made when the scenario was loaded.
    pub summary: Option<&'a Summary>,
    pub speeds_kmh: &'a [f64],
    /// Simulated time at each speed, s.
    pub durations_s: &'a [f64],
    /// Simulated time at a speed the scenario does not have, s.
    pub duration_s: f64,
    pub dt_s: f64,
    /// The seed a generated road is drawn with.
    pub seed: u64,
    /// How many times the run at each speed covers a profile (empty on a generated road).
    pub laps: &'a [f64],
}

impl Drive<'_> {
    /// The simulated time at `speed_kmh`: the scenario's own at one of its speeds.
    fn duration_at(&self, speed_kmh: f64) -> f64 {
        self.speeds_kmh
            .iter()
            .position(|&x| x == speed_kmh)
            .map_or(self.duration_s, |i| self.durations_s[i])
    }

    /// The speeds to give the RMS road velocity at: `speed_kmh`, or the scenario's.
    fn speeds(&self, speed_kmh: Option<f64>) -> Vec<f64> {
        speed_kmh.map_or_else(|| self.speeds_kmh.to_vec(), |v| vec![v])
    }
}

/// A profile file as read (`given`: its name as given), with the RMS road velocity at
/// `speed_kmh` if asked.
pub fn profile_file(profile: Profile, given: String, speed_kmh: Option<f64>) -> Described {
    let (summary, psd, fit) = Summary::of(
        Some(profile.source.clone()),
        &profile.z_m,
        profile.dx_m,
        profile.mean_m,
        profile.grade,
        0.0,
    );
    let mut described = Described::new(
        given,
        summary,
        profile.z_m.clone(),
        profile.z_m.clone(),
        profile.dx_m,
        psd,
        fit,
    );
    if let Some(v) = speed_kmh {
        let road = ProfileRoad::new(Arc::new(profile), 0.0);
        described.speeds.push(SpeedRms {
            speed_kmh: v,
            rms_road_velocity_m_s: profile_velocity_rms(&road, Speed::from_kmh(v).m_s()),
        });
    }
    described
}

/// A scenario's road as its runs drive it: its profile, or its generated road at `speed_kmh`
/// (default the scenario's first speed); the RMS road velocity at `speed_kmh` or at each of
/// the scenario's speeds.
pub fn driven(drive: &Drive, speed_kmh: Option<f64>) -> Described {
    match &drive.road.kind {
        RoadKind::Profile(road) => driven_profile(drive, road, speed_kmh),
        kind => generated(drive, kind, speed_kmh),
    }
}

fn driven_profile(drive: &Drive, road: &ProfileRoad, speed_kmh: Option<f64>) -> Described {
    let p = &road.profile;
    let summary = drive
        .summary
        .cloned()
        .expect("a profile road is described when loaded");
    let psd = roughness::psd(&p.z_m, p.dx_m);
    let fit = psd.as_ref().and_then(|q| roughness::fit(q, p.dx_m));
    let title = format!("{} (scenario {})", p.source.file, drive.scenario_name);
    let mut described = Described::new(
        title,
        summary,
        p.z_m.clone(),
        road.sampled(),
        p.dx_m,
        psd,
        fit,
    );
    described.speeds = drive
        .speeds(speed_kmh)
        .iter()
        .map(|&v| SpeedRms {
            speed_kmh: v,
            rms_road_velocity_m_s: profile_velocity_rms(road, Speed::from_kmh(v).m_s()),
        })
        .collect();
    for (v, laps) in drive.speeds_kmh.iter().zip(drive.laps) {
        if *laps > 1.0 + 1e-9 {
            described.notes.push(format!(
                "at {} km/h the run covers the profile {laps:.2} times: it is repeated",
                Num(*v)
            ));
        }
    }
    described
}

fn generated(drive: &Drive, kind: &RoadKind, speed_kmh: Option<f64>) -> Described {
    let v_kmh = speed_kmh.unwrap_or(drive.speeds_kmh[0]);
    let seed = drive.seed;
    let duration = drive.duration_at(v_kmh);
    let dt = drive.dt_s;
    // The road as generated (what is classified), and as the tire sees it (with a contact
    // length, its envelope).
    let raw: Road = kind.clone().into();
    let (mut z, _) = generated_road(&raw, Speed::from_kmh(v_kmh).m_s(), dt, seed, duration);
    let (mut under, _) =
        generated_road(drive.road, Speed::from_kmh(v_kmh).m_s(), dt, seed, duration);
    let dx = Speed::from_kmh(v_kmh).m_s() * dt;
    let (mean, grade) = profile::detrend(&mut z, dx);
    for (i, u) in under.iter_mut().enumerate() {
        *u -= mean + grade * (i as f64 * dx - 0.5 * (z.len() - 1) as f64 * dx);
    }
    let (summary, psd, fit) = Summary::of(None, &z, dx, mean, grade, drive.road.contact_length_m);
    let title = format!(
        "generated {} road of scenario {} at {} km/h, seed {seed}, {} s",
        kind.name(),
        drive.scenario_name,
        Num(v_kmh),
        Num(duration)
    );
    let mut described = Described::new(title, summary, z, under, dx, psd, fit);
    described.speeds = drive
        .speeds(speed_kmh)
        .iter()
        .map(|&v| {
            let (_, zd) = generated_road(
                drive.road,
                Speed::from_kmh(v).m_s(),
                dt,
                seed,
                drive.duration_at(v),
            );
            SpeedRms {
                speed_kmh: v,
                rms_road_velocity_m_s: (zd.iter().map(|x| x * x).sum::<f64>() / zd.len() as f64)
                    .sqrt(),
            }
        })
        .collect();
    if drive.road.contact_length_m == 0.0
        && matches!(
            kind,
            RoadKind::Random { .. } | RoadKind::Hybrid { .. } | RoadKind::RandomPulse { .. }
        )
    {
        described.notes.push(format!(
            "the generated road's velocity is white noise held over a step: its RMS grows as dt = {dt} s shrinks"
        ));
    }
    described
}

/// A generated road's displacement at every step end (from 0 at the start) and its velocity
/// at every step start, as the simulation sees them.
fn generated_road(road: &Road, v: f64, dt: f64, seed: u64, duration: f64) -> (Vec<f64>, Vec<f64>) {
    let steps = (duration / dt).round() as usize;
    let mut road_gen = RoadGen::new(road.clone(), v, dt, seed);
    let mut buf = vec![RoadStep::default(); steps];
    road_gen.fill(&mut buf);
    let mut z = Vec::with_capacity(steps + 1);
    z.push(0.0);
    z.extend(buf.iter().map(|step| step.z_end));
    (z, buf.iter().map(|step| step.zd[0]).collect())
}

/// RMS of `zr'` over one length of a profile at speed `v` (the slope is constant between
/// samples, so its value at each midpoint is exact).
fn profile_velocity_rms(road: &ProfileRoad, v: f64) -> f64 {
    let dx = road.profile.dx_m;
    let n = road.profile.z_m.len() - 1;
    let ms = (0..n)
        .map(|i| road.at((i as f64 + 0.5) * dx).1.powi(2))
        .sum::<f64>()
        / n as f64;
    v * ms.sqrt()
}
