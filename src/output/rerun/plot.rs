//! What the sweep plots are made of: a stage's x axis on the sweep timelines and its range,
//! the rows of a series, and the two marks every plot of a stage carries, the feasible band
//! under the curves and the chosen point.

use rerun::components::MarkerShape;
use rerun::{EntityPath, RecordingStream, Scalars, TimeColumn};

use super::SWEEP_TIMELINE;
use super::blueprint::PlotData;
use super::style::{CHOSEN_COLOR, FEASIBLE_COLOR, path, send_points_style, send_series_style};
use crate::method::outcome::StageResult;
use crate::method::plan::Stage;

/// How a stage's swept value maps to integers on the timelines.
#[derive(Debug, Clone)]
pub(super) struct Axis {
    timeline: &'static str,
    /// timeline value = round(value in the stage's unit × factor)
    factor: f64,
    /// What one timeline step is, for titles.
    pub(super) unit: &'static str,
    pub(super) quantity: &'static str,
}

impl Axis {
    pub(super) fn for_stage(stage: Stage, values: &[f64]) -> Axis {
        let candidates: &[(&'static str, f64, &'static str)] = match stage {
            Stage::Stiffness | Stage::Design | Stage::Map => &[
                ("stiffness_N_per_mm", 1.0, "N/mm"),
                ("stiffness_N_per_m", 1e3, "N/m"),
            ],
            Stage::Damping => &[
                ("damping_N_s_per_m", 1e3, "N·s/m"),
                ("damping_mN_s_per_m", 1e6, "mN·s/m"),
            ],
            Stage::Ratio => &[
                ("ratio_x100", 100.0, "r × 100"),
                ("ratio_x10000", 1e4, "r × 10000"),
            ],
        };
        let quantity = match stage {
            Stage::Stiffness | Stage::Design | Stage::Map => "stiffness",
            Stage::Damping => "damping",
            Stage::Ratio => "ratio",
        };
        let distinct = |f: f64| {
            let mut v: Vec<i64> = values.iter().map(|x| (x * f).round() as i64).collect();
            v.sort_unstable();
            v.windows(2).all(|w| w[0] != w[1])
        };
        let &(timeline, factor, unit) = candidates
            .iter()
            .find(|c| distinct(c.1))
            .unwrap_or(candidates.last().expect("candidates"));
        Axis {
            timeline,
            factor,
            unit,
            quantity,
        }
    }

    /// The transmissibility's axis: the frequency in mHz.
    pub(super) fn frequency() -> Axis {
        Axis {
            timeline: "frequency_mHz",
            factor: 1e3,
            unit: "mHz",
            quantity: "frequency",
        }
    }

    /// A load spectrum's axis: the range on a log scale, `10000·log10(ΔF / kN)` (0 is 1 kN,
    /// 10000 is 10 kN).
    pub(super) fn log_range() -> Axis {
        Axis {
            timeline: "range_log_kN_x10000",
            factor: 1.0,
            unit: "10000·log10(ΔF/kN)",
            quantity: "range",
        }
    }

    pub(super) fn x(&self, value: f64) -> i64 {
        (value * self.factor).round() as i64
    }
}

/// Scalars of `xs.len()` rows with `width` series each (row-major) on the sweep timelines.
pub(super) fn send_sweep_rows(
    rec: &RecordingStream,
    p: &EntityPath,
    axis: &Axis,
    xs: &[i64],
    values: Vec<f64>,
    width: usize,
) -> anyhow::Result<()> {
    send_rows_on(rec, SWEEP_TIMELINE, p, axis, xs, values, width)
}

/// [`send_sweep_rows`] on the recording's `shared` timeline (the one its layout plots
/// against) instead of the sweeps'.
pub(super) fn send_rows_on(
    rec: &RecordingStream,
    shared: &'static str,
    p: &EntityPath,
    axis: &Axis,
    xs: &[i64],
    values: Vec<f64>,
    width: usize,
) -> anyhow::Result<()> {
    debug_assert_eq!(values.len(), xs.len() * width);
    rec.send_columns(
        p.clone(),
        [
            TimeColumn::new_sequence(shared, xs.to_vec()),
            TimeColumn::new_sequence(axis.timeline, xs.to_vec()),
        ],
        Scalars::new(values).columns(std::iter::repeat_n(width, xs.len()))?,
    )?;
    Ok(())
}

/// An x range around `xs` that starts and ends on round numbers (half a power of ten of the
/// span), with some room at either end.
fn nice_range(xs: &[i64]) -> (i64, i64) {
    let (mut lo, mut hi) = (
        *xs.iter().min().unwrap_or(&0) as f64,
        *xs.iter().max().unwrap_or(&0) as f64,
    );
    let positive = lo >= 0.0;
    if hi <= lo {
        // One point (a single design): ±10 % around it.
        let half = (lo.abs() * 0.1).max(1.0);
        (lo, hi) = (lo - half, hi + half);
    }
    let span = hi - lo;
    let step = (10f64.powf(span.log10().floor()) / 2.0).max(1.0);
    let pad = span * 0.03;
    let low = ((lo - pad) / step).floor() as i64 * step as i64;
    let high = ((hi + pad) / step).ceil() as i64 * step as i64;
    (if positive { low.max(0) } else { low }, high)
}

/// The legend name of the chosen point's markers.
const CHOSEN_NAME: &str = "chosen";

/// What every plot of a stage's tab shares: the stage, its x axis, the grid points on it and
/// the view's range, and how the choice is marked.
pub(super) struct StagePlots<'a> {
    /// The quarter car's stage (`None`: a two-axle vehicle's sweep).
    pub(super) st: Option<&'a StageResult>,
    stage: Stage,
    /// The chosen point's number.
    pub(super) chosen: usize,
    /// The feasible ranges, low and high, in the stage's unit.
    ranges: Vec<(f64, f64)>,
    pub(super) axis: Axis,
    /// The grid points on the axis.
    pub(super) xs: Vec<i64>,
    /// The views' x range.
    pub(super) xr: (i64, i64),
    x_chosen: i64,
    /// One design: every point is the choice, so no bar and no marker, and larger points.
    single: bool,
    /// The feasible band's legend name; none without a feasible range or with one design.
    feasible_name: Option<String>,
    /// Size of the curves' points.
    pub(super) marker: f32,
}

impl<'a> StagePlots<'a> {
    pub(super) fn of(st: &'a StageResult) -> Self {
        let values: Vec<f64> = st.points.iter().map(|p| p.value).collect();
        let ranges = st.ranges.iter().map(|r| (r.low, r.high)).collect();
        StagePlots {
            st: Some(st),
            ..Self::from_parts(st.stage, &values, st.chosen, ranges)
        }
    }

    /// The plots of a sweep of `stage` over `values`, choosing point `chosen`, feasible over
    /// `ranges`.
    pub(super) fn from_parts(
        stage: Stage,
        values: &[f64],
        chosen: usize,
        ranges: Vec<(f64, f64)>,
    ) -> Self {
        let axis = Axis::for_stage(stage, values);
        let xs: Vec<i64> = values.iter().map(|&v| axis.x(v)).collect();
        let xr = nice_range(&xs);
        let x_chosen = axis.x(values[chosen]);
        let single = stage == Stage::Design;
        let feasible_name = if ranges.is_empty() || single {
            None
        } else {
            Some("feasible".to_string())
        };
        let marker = if single { 6.0 } else { 2.5 };
        Self {
            st: None,
            stage,
            chosen,
            ranges,
            axis,
            xs,
            xr,
            x_chosen,
            single,
            feasible_name,
            marker,
        }
    }

    pub(super) fn stage(&self) -> Stage {
        self.stage
    }

    /// The swept quantity's own timeline.
    pub(super) fn axis_timeline(&self) -> &'static str {
        self.axis.timeline
    }

    /// The views' x range in plot coordinates.
    pub(super) fn xr_f64(&self) -> (f64, f64) {
        (self.xr.0 as f64, self.xr.1 as f64)
    }

    /// Scalars of one row per grid point with `width` series each (row-major).
    pub(super) fn send_rows(
        &self,
        rec: &RecordingStream,
        p: &EntityPath,
        values: Vec<f64>,
        width: usize,
    ) -> anyhow::Result<()> {
        send_sweep_rows(rec, p, &self.axis, &self.xs, values, width)
    }

    /// The marks every plot of the stage under `base` carries, after its curves: the feasible
    /// band under them and the chosen point's markers (`chosen`: one value per series).
    pub(super) fn send_marks(
        &self,
        rec: &RecordingStream,
        base: &[&str],
        chosen: Vec<f64>,
        plot: &mut PlotData,
    ) -> anyhow::Result<()> {
        self.send_feasible(rec, base, plot)?;
        if !self.single {
            self.send_chosen(rec, &path(&[base, &["chosen"]].concat()), chosen)?;
            plot.name(CHOSEN_NAME);
        }
        Ok(())
    }

    /// The chosen point as markers (one per series), with NaN rows at the ends of the view's x
    /// range: the viewer numbers the x axis from the first row it plots, so the ticks fall on
    /// round numbers.
    fn send_chosen(
        &self,
        rec: &RecordingStream,
        p: &EntityPath,
        values: Vec<f64>,
    ) -> anyhow::Result<()> {
        let n = values.len();
        let mut rows = vec![f64::NAN; n];
        rows.extend(values);
        rows.extend(vec![f64::NAN; n]);
        let xs = [self.xr.0, self.x_chosen, self.xr.1];
        send_sweep_rows(rec, p, &self.axis, &xs, rows, n)?;
        send_points_style(
            rec,
            p,
            &vec![CHOSEN_NAME.to_string(); n],
            &vec![CHOSEN_COLOR; n],
            MarkerShape::Diamond,
            6.0,
        )
    }

    /// The feasible ranges of the stage as a thick bar just below the curves plotted so far.
    fn send_feasible(
        &self,
        rec: &RecordingStream,
        base: &[&str],
        plot: &mut PlotData,
    ) -> anyhow::Result<()> {
        let Some(name) = self.feasible_name.as_deref() else {
            return Ok(());
        };
        let Some(y) = band_height(plot) else {
            return Ok(());
        };
        let mut xs = Vec::new();
        let mut vs = Vec::new();
        for (i, r) in self.ranges.iter().enumerate() {
            let (a, b) = (self.axis.x(r.0), self.axis.x(r.1));
            if i > 0 {
                // A gap between ranges.
                xs.push((xs.last().copied().unwrap_or(a) + a) / 2);
                vs.push(f64::NAN);
            }
            xs.push(a);
            vs.push(y);
            xs.push(b.max(a));
            vs.push(y);
        }
        let p = path(&[base, &["feasible"]].concat());
        send_sweep_rows(rec, &p, &self.axis, &xs, vs, 1)?;
        send_series_style(
            rec,
            &p,
            &[name.to_string()],
            &[FEASIBLE_COLOR],
            7.0,
            Some((MarkerShape::Square, 4.0)),
        )?;
        let bar = xs
            .iter()
            .zip(self.ranges.iter().flat_map(|_| [y, y]))
            .map(|(x, v)| (*x as f64, v))
            .collect();
        plot.series.push(bar);
        plot.name(name);
        Ok(())
    }
}

/// Where the feasible band goes: just below the lowest point plotted (none if nothing finite
/// is).
fn band_height(plot: &PlotData) -> Option<f64> {
    let (lo, hi) = plot
        .series
        .iter()
        .flatten()
        .map(|p| p.1)
        .filter(|y| y.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    if !lo.is_finite() {
        return None;
    }
    let span = if hi > lo {
        hi - lo
    } else {
        lo.abs().max(1.0) * 0.2
    };
    Some(lo - 0.06 * span)
}
