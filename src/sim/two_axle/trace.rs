//! Traced two-axle runs: each axle's time series under the quarter car's names, the pitch,
//! the seat and both wheels' roads, handed over block by block (docs/model.md §10.6).

use super::super::{BLOCK, LANES, RunTrace};
use super::kernel::{SIG_FLOOR, SIG_PITCH, SIG_SEAT, SIG_SEAT_TRAVEL};
use super::{VehicleSim, VehicleStats};

/// Samples of the traced runs of one batch over one block (already decimated).
#[derive(Debug, Default, Clone)]
pub struct VehicleTraceBlock {
    /// Time at each sample, s.
    pub t_s: Vec<f64>,
    /// The road under the front and the rear wheel, m (the rear's is the front's `L/v`
    /// earlier, flat before the rear wheel reaches the road's start).
    pub road_m: [Vec<f64>; 2],
    /// Per run of the batch, in order.
    pub runs: Vec<VehicleRunTrace>,
}

/// Signals of one traced run over one block.
#[derive(Debug, Default, Clone)]
pub struct VehicleRunTrace {
    /// Front and rear corner under the quarter car's names: `sprung_m` and
    /// `sprung_acceleration_m_s2` are the body above that axle; the force signals are there
    /// only where that axle has elements or counts its forces (`[damage]`).
    pub axles: [RunTrace; 2],
    /// Pitch angle from static equilibrium (nose up positive), rad, and its acceleration.
    pub pitch_rad: Vec<f64>,
    pub pitch_acceleration_rad_s2: Vec<f64>,
    /// Empty without a seat: the seat's displacement from static equilibrium, m, its
    /// acceleration, the floor's acceleration at the seat's mount, m/s², and seat travel
    /// (seat − floor), m.
    pub seat_m: Vec<f64>,
    pub seat_acceleration_m_s2: Vec<f64>,
    pub floor_acceleration_m_s2: Vec<f64>,
    pub seat_travel_m: Vec<f64>,
}

impl VehicleTraceBlock {
    /// Appends `other`'s samples: the next block of the same batch.
    pub fn append(&mut self, other: &VehicleTraceBlock) {
        self.t_s.extend_from_slice(&other.t_s);
        for (r, o) in self.road_m.iter_mut().zip(&other.road_m) {
            r.extend_from_slice(o);
        }
        self.runs
            .resize_with(other.runs.len().max(self.runs.len()), Default::default);
        for (run, o) in self.runs.iter_mut().zip(&other.runs) {
            for (a, b) in run.axles.iter_mut().zip(&o.axles) {
                a.append(b);
            }
            for (v, w) in run
                .vehicle_signals()
                .into_iter()
                .zip(o.vehicle_signals_of())
            {
                v.extend_from_slice(w);
            }
        }
    }
}

impl VehicleRunTrace {
    /// The vehicle's own signals, in one order (that of [`Self::vehicle_signals_of`]).
    fn vehicle_signals(&mut self) -> [&mut Vec<f64>; 6] {
        [
            &mut self.pitch_rad,
            &mut self.pitch_acceleration_rad_s2,
            &mut self.seat_m,
            &mut self.seat_acceleration_m_s2,
            &mut self.floor_acceleration_m_s2,
            &mut self.seat_travel_m,
        ]
    }

    fn vehicle_signals_of(&self) -> [&Vec<f64>; 6] {
        [
            &self.pitch_rad,
            &self.pitch_acceleration_rad_s2,
            &self.seat_m,
            &self.seat_acceleration_m_s2,
            &self.floor_acceleration_m_s2,
            &self.seat_travel_m,
        ]
    }

    fn clear(&mut self) {
        for a in &mut self.axles {
            a.clear();
        }
        self.vehicle_signals().into_iter().for_each(Vec::clear);
    }
}

impl VehicleSim<'_> {
    /// Steps every run (at most [`LANES`]) and hands their time series to `sink`, block by
    /// block, every `decimate`-th sample; returns their statistics, the same bits as
    /// [`VehicleSim::stats`].
    pub fn traced(
        &self,
        decimate: usize,
        mut sink: impl FnMut(&VehicleTraceBlock) -> anyhow::Result<()>,
    ) -> anyhow::Result<Vec<VehicleStats>> {
        assert!(
            !self.runs.is_empty() && self.runs.len() <= LANES,
            "a traced batch holds 1..={LANES} runs"
        );
        let decimate = decimate.max(1) as u64;
        let (mut b, steps) = self.batch(self.runs);
        let lanes: Vec<usize> = (0..self.runs.len()).collect();
        for d in b.damage.iter_mut().flatten() {
            d.keep_spectra(&lanes);
        }
        let (wheelbase, seat_x) = (
            self.vehicle.wheelbase_m,
            self.vehicle.seat.map(|s| s.x_from_front_axle_m),
        );
        let static_defl = b.static_defl;
        let corner_forces = b.corner_forces;
        let dt = b.dt;
        let chunk = 64 * BLOCK as u64;
        let mut out = VehicleTraceBlock {
            runs: vec![VehicleRunTrace::default(); self.runs.len()],
            ..Default::default()
        };
        while b.k < steps {
            out.t_s.clear();
            out.road_m.iter_mut().for_each(Vec::clear);
            out.runs.iter_mut().for_each(VehicleRunTrace::clear);
            let end = (b.k + chunk).min(steps);
            while let Some((start, n)) = b.next_block(end) {
                let (buf, road) = (b.buffers(), b.road());
                for j in 0..n {
                    let step = start + j as u64 + 1;
                    if !step.is_multiple_of(decimate) {
                        continue;
                    }
                    out.t_s.push(step as f64 * dt);
                    out.road_m[0].push(road.front[j].z_end);
                    out.road_m[1].push(road.rear[j].z_end);
                    for (i, run) in out.runs.iter_mut().enumerate() {
                        let mut body = [0.0; 2];
                        for (a, tr) in run.axles.iter_mut().enumerate() {
                            let forces = corner_forces[a].then_some(&buf.sig2[a][j]);
                            body[a] = tr.push_step(&buf.sig[a][j], forces, i, static_defl[a][i]);
                        }
                        let atv = |signal: usize| buf.sigv[j][signal * LANES + i];
                        // A body point at `x` behind the front axle moves by
                        // `z_f + (x/L)·(z_r − z_f)`: the pitch is `(z_f − z_r)/L`, nose up.
                        run.pitch_rad.push((body[0] - body[1]) / wheelbase);
                        run.pitch_acceleration_rad_s2.push(atv(SIG_PITCH));
                        if let Some(x) = seat_x {
                            let floor = body[0] + x / wheelbase * (body[1] - body[0]);
                            let travel = atv(SIG_SEAT_TRAVEL);
                            run.seat_m.push(floor + travel);
                            run.seat_acceleration_m_s2.push(atv(SIG_SEAT));
                            run.floor_acceleration_m_s2.push(atv(SIG_FLOOR));
                            run.seat_travel_m.push(travel);
                        }
                    }
                }
            }
            if b.k >= steps {
                let km = |d: &super::super::batch::LaneDamage| d.km(steps - b.warm, dt);
                for (i, run) in out.runs.iter_mut().enumerate() {
                    for (tr, d) in run.axles.iter_mut().zip(&b.damage) {
                        if let Some(d) = d {
                            tr.spectra = d.spectra_of(i, km(d));
                        }
                    }
                }
            }
            // The last block carries the spectra even when decimation leaves it no sample.
            let spectra = out
                .runs
                .iter()
                .any(|r| r.axles.iter().any(|a| !a.spectra.is_empty()));
            if !out.t_s.is_empty() || spectra {
                sink(&out)?;
            }
        }
        Ok(b.finish())
    }
}
