//! The scenario file as written: a serde mirror of the TOML, engineering units, no checks
//! beyond types. `deny_unknown_fields` everywhere: a misspelt key is an error, not a default.
//! The doc comments are the JSON Schema's descriptions (`suspviz schema`).

use serde::Deserialize;

use crate::road::{Grade, PulseShape};

/// A suspviz scenario: a vehicle corner, a road, speeds, and a three-stage matching
/// (`[matching]`), one design to evaluate (`[design]`), a design-space map (`[map]`), or
/// the matching followed by a map.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(
    deny_unknown_fields,
    expecting = "a scenario: name, [vehicle], [limits], [road], [run] and [matching] or [design]"
)]
pub struct RawScenario {
    /// Short identifier; names the output folder `recordings/<name>/`. Letters, digits, `_`, `-`.
    pub name: String,
    /// Free text shown in reports and recordings.
    #[serde(default)]
    pub description: String,
    pub vehicle: RawVehicle,
    pub limits: RawLimits,
    /// Frequency-domain preliminary selection; defaults to the paper's 1.8 Hz and 0.4136.
    #[serde(default)]
    pub initial: RawInitial,
    pub road: RawRoad,
    pub run: RawRun,
    /// The three-stage sweep. Give this or `[design]`, not both.
    pub matching: Option<RawMatching>,
    /// One design to evaluate (stage `design`). Give this or `[matching]`, not both.
    pub design: Option<RawDesign>,
    /// A design-space map over two of stiffness, damping and ratio (docs/model.md §9); alone,
    /// or after the stages of `[matching]`, whose path and choice it then shows.
    pub map: Option<RawMap>,
    /// The tire (docs/model.md §8.3); absent: the paper's linear tire.
    pub tire: Option<RawTire>,
    /// An elastomer bump stop acting in compression (docs/model.md §8.1); absent: none.
    pub bump_stop: Option<RawStop>,
    /// A rebound stop acting in extension (docs/model.md §8.1); absent: none.
    pub rebound_stop: Option<RawStop>,
    /// A blow-off (two-stage) damper (docs/model.md §8.4); absent: linear in each direction.
    pub damper: Option<RawDamper>,
    /// The spring (docs/model.md §8.5); absent: linear, one stiffness at both loads.
    pub spring: Option<RawSpring>,
    /// Load cycles counted as the runs step (docs/model.md §11): the rainflow cycles of the
    /// suspension and the tire force, weighed as pseudo-damage per km; absent: not counted.
    pub damage: Option<RawDamage>,
}

/// What `[damage]` counts and how it weighs it.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [damage] table")]
pub struct RawDamage {
    /// The S–N (Wöhler) slope m of the pseudo-damage Σ n·(ΔF/1 kN)^m (e.g. 3–5 for welded
    /// steel, 5–8 for rubber mounts and forgings).
    pub exponent: f64,
    /// The forces counted: "suspension_force" (what the spring, damper and stops put into
    /// the body's mount) and "tire_force" (the wheel's vertical load); default both.
    pub signals: Option<Vec<String>>,
    /// Optional: the share of the vehicle's distance driven at each of `run.speeds_kmh`, in
    /// its order, summing to 1; a point's damage is then the share-weighted sum over the
    /// speeds (what `limits.relative_damage` compares).
    pub speed_shares: Option<Vec<f64>>,
}

/// The tire beyond the paper's linear spring and damper.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [tire] table")]
pub struct RawTire {
    /// The tire can only push: its force is `max(0, static + dynamic)`, and the wheel flies
    /// under gravity while it is off the ground (default false: the paper's linear tire).
    #[serde(default)]
    pub lift_off: bool,
}

/// A stop: where it touches and its force against penetration.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(
    deny_unknown_fields,
    expecting = "a stop table with clearance_mm and force_n"
)]
pub struct RawStop {
    /// Deformation beyond the spring's free length at which the stop touches, mm: compression
    /// for the bump stop (more than the static deflection at full load), extension for the
    /// rebound stop (>= 0).
    pub clearance_mm: f64,
    /// `[penetration mm, force N]` points, the first `[0.0, 0.0]`, both increasing; piecewise
    /// linear, the last slope continued. At most 16 points.
    #[serde(deserialize_with = "points")]
    pub force_n: Vec<[f64; 2]>,
}

/// A two-stage damper, or a measured one (its force–velocity curve): the stages still sweep
/// the coefficients `c_t` and `c_c`, which scale the curve.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [damper] table")]
pub struct RawDamper {
    /// A measured damper: `[extension velocity m/s, force N]` points for one corner, positive
    /// in rebound (extension), negative in compression, through `[0.0, 0.0]`, both columns
    /// strictly increasing; piecewise linear, the end slopes continued. At most 64 points.
    /// Excludes the knee keys and `file`.
    #[serde(default, deserialize_with = "some_points")]
    pub force_velocity_n: Option<Vec<[f64; 2]>>,
    /// The measured curve from a CSV file (columns `velocity_m_s`, `force_n`: a dyno's
    /// export), relative to the scenario file. Excludes `force_velocity_n`.
    pub file: Option<String>,
    /// Where a measured curve's equivalent coefficients `c_t = F(v_r)/v_r` and
    /// `c_c = |F(−v_r)|/v_r` are read, m/s (default 0.52, the industry's rating point).
    pub rating_velocity_m_s: Option<f64>,
    /// Knee velocity of both directions, m/s: beyond `|v| = knee` the force grows with
    /// `slope_after_knee` times the coefficient.
    pub knee_velocity_m_s: Option<f64>,
    /// Knee in tension (rebound), m/s; overrides `knee_velocity_m_s`.
    pub tension_knee_velocity_m_s: Option<f64>,
    /// Knee in compression (bump), m/s; overrides `knee_velocity_m_s`.
    pub compression_knee_velocity_m_s: Option<f64>,
    /// Slope after the knee as a fraction of the coefficient, 0..1 (0: the force stays at its
    /// knee value); required with a knee.
    pub slope_after_knee: Option<f64>,
}

/// The spring's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawSpringKind {
    /// One stiffness at both loads (the paper).
    Linear,
    /// An air spring with load levelling: stiffness proportional to the carried sprung mass,
    /// `k_empty = k_full·msE/msF`; the swept and reported stiffness is the full-load one.
    Levelled,
}

/// The suspension spring.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [spring] table")]
pub struct RawSpring {
    /// `linear` (the default) or `levelled`; a measured curve excludes `levelled`.
    pub kind: Option<RawSpringKind>,
    /// A measured spring: `[compression from free length mm, force N]` points, the first
    /// `[0.0, 0.0]`, both columns strictly increasing; piecewise linear, the end slopes
    /// continued. At most 64 points. Excludes `file`.
    #[serde(default, deserialize_with = "some_points")]
    pub force_deflection_n: Option<Vec<[f64; 2]>>,
    /// The measured curve from a CSV file (columns `deflection_mm`, `force_n`), relative to
    /// the scenario file. Excludes `force_deflection_n`.
    pub file: Option<String>,
}

/// One corner of the vehicle.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [vehicle] table")]
pub struct RawVehicle {
    /// `quarter` (the default): the paper's corner. A two-axle vehicle (`two_axle`) is a
    /// scenario of its own keys (docs/model.md §10).
    pub layout: Option<crate::scenario::two_axle::raw::RawLayout>,
    /// Sprung mass per corner, empty vehicle, kg.
    pub sprung_mass_empty_kg: f64,
    /// Sprung mass per corner, full load, kg.
    pub sprung_mass_full_kg: f64,
    /// Unsprung mass per corner (wheel, hub, axle share), kg.
    pub unsprung_mass_kg: f64,
    /// Tire vertical stiffness, N/mm.
    pub tire_stiffness_n_per_mm: f64,
    /// Tire vertical damping, N·s/mm (default 0).
    #[serde(default)]
    pub tire_damping_ns_per_mm: f64,
}

/// Design requirements a feasible point must meet at every speed and seed.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [limits] table")]
pub struct RawLimits {
    /// Suspension travel to the bump stop from static, mm: Index5 must stay above `-travel_mm`
    /// (and Index4 below 0, always).
    pub travel_mm: f64,
    /// Optional cap on Index3 (RMS tire dynamic load coefficient, empty), –.
    pub tire_load_coefficient: Option<f64>,
    /// Optional cap on the peak bump-stop force, either load, N (needs `[bump_stop]`).
    pub bump_stop_force_n: Option<f64>,
    /// Optional cap on the time with the tire off the ground, either load, s.
    pub time_off_ground_s: Option<f64>,
    /// Optional cap on the pseudo-damage per km (needs `[damage]`), relative to the initial
    /// selection's at the same speed and seed: a point is infeasible where either load's, for
    /// either counted force, is more than this many times the initial selection's (the same
    /// reference in every stage, and on the map).
    pub relative_damage: Option<f64>,
}

/// Initial selection `k0 = msF·(2πf)²`, `c0 = 2ζ·sqrt(k0·msF)` (docs/model.md §2).
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "an [initial] table")]
pub struct RawInitial {
    /// Target full-load partial frequency, Hz (truck front 1.5–2.1, rear 1.7–2.17; default 1.8).
    #[serde(default = "default_frequency")]
    pub full_load_frequency_hz: f64,
    /// Target partial damping ratio at full load, – (0.1748–0.4136; default 0.4136).
    #[serde(default = "default_damping_ratio")]
    pub damping_ratio: f64,
}

impl Default for RawInitial {
    fn default() -> Self {
        Self {
            full_load_frequency_hz: default_frequency(),
            damping_ratio: default_damping_ratio(),
        }
    }
}

fn default_frequency() -> f64 {
    1.8
}
fn default_damping_ratio() -> f64 {
    0.4136
}

/// The six road kinds of docs/model.md §3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawRoadKind {
    /// Filtered white noise of one ISO 8608 grade: `grade`, `duration_s`.
    Random,
    /// Consecutive segments of grades: `segments`.
    Hybrid,
    /// One bump on a smooth road: `shape`, `height_mm`, `length_m`, `start_m`, `duration_s`.
    SinglePulse,
    /// A sine road: `amplitude_mm`, `wavelength_m`, `duration_s`.
    Sine,
    /// Bumps at a spacing: pulse keys plus `spacing_m` (and optional `count`), `duration_s`.
    PulseTrain,
    /// A random road of `grade` with a pulse train on top: grade, pulse and train keys.
    RandomPulse,
    /// A measured road from a file: `file` (.csv, .parquet or OpenCRG .crg), optional
    /// `lateral_m`, `contact_length_m`, `duration_s`, `distance_column`, `elevation_column`.
    Profile,
}

/// The road. Which keys apply depends on `kind`; a key that does not apply is an error.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [road] table")]
pub struct RawRoad {
    pub kind: RawRoadKind,
    /// ISO 8608 grade, A (smoothest) to H (random, random_pulse).
    pub grade: Option<Grade>,
    /// Simulated time at every speed, s (all kinds but hybrid, where the segments set it;
    /// profile: optional, default the profile's length at each speed, longer repeats it).
    pub duration_s: Option<f64>,
    /// Hybrid road: segments in order, e.g. `[{ grade = "A", duration_s = 30.0 }, ...]`.
    pub segments: Option<Vec<RawSegment>>,
    /// Pulse shape: `cosine` (default), `triangle` or `half_sine`.
    pub shape: Option<PulseShape>,
    /// Pulse height, mm (negative for a pothole).
    pub height_mm: Option<f64>,
    /// Pulse length along the road, m.
    pub length_m: Option<f64>,
    /// Distance from the road's start to the (first) pulse, m (default 10).
    pub start_m: Option<f64>,
    /// Distance between pulse starts in a train, m.
    pub spacing_m: Option<f64>,
    /// Number of pulses in a train (default: to the end of the road).
    pub count: Option<u32>,
    /// Sine road amplitude, mm.
    pub amplitude_mm: Option<f64>,
    /// Sine road wavelength, m (temporal frequency V/λ).
    pub wavelength_m: Option<f64>,
    /// Profile road: the file, relative to the scenario file. `.csv` or `.parquet` with
    /// columns `distance_m` and `elevation_mm` (or `elevation_m`); `.crg`: ASAM OpenCRG
    /// (LRFI, LDFI, KRBI or KDBI).
    pub file: Option<String>,
    /// Profile road, .crg only: the long section at this lateral offset from the reference
    /// line, m, left positive (default 0; interpolated between long sections).
    pub lateral_m: Option<f64>,
    /// Tire contact-patch length along the road, m (any kind; default 0, the paper's point
    /// follower): the tire follows the road enveloped over this length, on a generated road a
    /// first-order low-pass of time constant L/(2V) (docs/model.md §3.5), on a profile its
    /// exact moving average over L (§3.6).
    pub contact_length_m: Option<f64>,
    /// Profile road, .csv/.parquet: the distance column (m), default `distance_m`.
    pub distance_column: Option<String>,
    /// Profile road, .csv/.parquet: the elevation column, its unit from its name's ending
    /// `_mm` or `_m`; default `elevation_mm` or `elevation_m`.
    pub elevation_column: Option<String>,
}

/// One segment of a hybrid road.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(
    deny_unknown_fields,
    expecting = "a segment like { grade = \"A\", duration_s = 30.0 }"
)]
pub struct RawSegment {
    pub grade: Grade,
    /// Segment duration at every speed, s.
    pub duration_s: f64,
}

/// Speeds, step and seeds.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [run] table")]
pub struct RawRun {
    /// Vehicle speeds, km/h, each > 0, no duplicates.
    pub speeds_kmh: Vec<f64>,
    /// Fixed integration step, s (default 0.001).
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Road realisations: one seed each (default [1]).
    #[serde(default = "default_seeds")]
    pub seeds: Vec<u64>,
    /// Initial time left out of RMS values and extremes, s (default 0).
    #[serde(default)]
    pub warmup_s: f64,
    /// Largest plan accepted, in runs (one run = one design, load, speed and seed; default 100000).
    #[serde(default = "default_max_runs")]
    pub max_runs: u64,
}

fn default_dt() -> f64 {
    0.001
}
fn default_seeds() -> Vec<u64> {
    vec![1]
}
fn default_max_runs() -> u64 {
    100_000
}

// Deserialised by hand rather than derived `untagged`, so that an error inside a range (an
// unknown key, a string for a number) is reported as itself with its key, not as "data did not
// match any variant of untagged enum RawGrid". `untagged` stays for the JSON Schema.
/// A set of coefficients: a list `[0.5, 1.0, 1.5]` or a range `{ from, to, step }`.
#[derive(Debug, Clone, schemars::JsonSchema)]
#[serde(untagged)]
pub enum RawGrid {
    List(Vec<f64>),
    Range(RawRange),
}

impl<'de> Deserialize<'de> for RawGrid {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
        struct Grid;
        impl<'de> serde::de::Visitor<'de> for Grid {
            type Value = RawGrid;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a list of numbers like [0.5, 1.0, 1.5] or a range like { from = 0.5, to = 1.5, step = 0.1 }")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<RawGrid, A::Error> {
                Vec::<f64>::deserialize(SeqAccessDeserializer::new(seq)).map(RawGrid::List)
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<RawGrid, A::Error> {
                RawRange::deserialize(MapAccessDeserializer::new(map)).map(RawGrid::Range)
            }
        }
        d.deserialize_any(Grid)
    }
}

/// An inclusive range; `from + i·step` is rounded to 9 decimals so grids never drift.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(
    deny_unknown_fields,
    expecting = "a range like { from = 0.5, to = 1.5, step = 0.1 }"
)]
pub struct RawRange {
    pub from: f64,
    pub to: f64,
    pub step: f64,
}

/// The three stages of docs/model.md §5.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [matching] table")]
pub struct RawMatching {
    /// Stage 1: `ks = k0·a` for each coefficient `a`, at `c0`.
    pub stiffness_coefficients: RawGrid,
    /// Stage 2: `cs = c0·b` for each coefficient `b`, at the chosen stiffness.
    pub damping_coefficients: RawGrid,
    /// Stage 3: tension/compression ratios `r = c_t/c_c`, geometric-mean split.
    pub ratios: RawGrid,
    /// Weights of Index1, Index2, Index3 in the choice (default 1, 1, 1).
    #[serde(default)]
    pub weights: RawWeights,
    /// Share of the seeds that must meet every limit at each speed for a point to count as
    /// feasible, 0 < share <= 1 (default 1: every road realisation).
    pub feasible_share: Option<f64>,
}

/// A parameter a map can span.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum RawParam {
    Stiffness,
    Damping,
    Ratio,
}

/// A design-space map (docs/model.md §9).
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [map] table")]
pub struct RawMap {
    /// The parameter along x: `stiffness`, `damping` or `ratio`.
    pub x: RawParam,
    /// The parameter along y (not the one along x).
    pub y: RawParam,
    /// Along x: coefficients `a` of `ks = k0·a`, `b` of `cs = c0·b`, or ratio values.
    pub x_coefficients: RawGrid,
    /// Along y, as `x_coefficients`.
    pub y_coefficients: RawGrid,
    /// The stiffness coefficient `a` (`ks = k0·a`) when stiffness is not mapped; default 1,
    /// or the stages' choice with `[matching]`.
    pub stiffness: Option<f64>,
    /// The damping coefficient `b` (`cs = c0·b`) when damping is not mapped; default 1, or
    /// the stages' choice with `[matching]`.
    pub damping: Option<f64>,
    /// The tension/compression ratio when the ratio is not mapped; default 1, or the
    /// stages' choice with `[matching]`.
    pub ratio: Option<f64>,
    /// As `[matching] feasible_share`, for a map without `[matching]`.
    pub feasible_share: Option<f64>,
    /// As `[matching] weights`, for a map without `[matching]`.
    pub weights: Option<RawWeights>,
}

/// Weights of the normalised Index1–3 in the objective.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(
    deny_unknown_fields,
    expecting = "a table like { index1 = 1.0, index2 = 1.0, index3 = 1.0 }"
)]
pub struct RawWeights {
    #[serde(default = "one")]
    pub index1: f64,
    #[serde(default = "one")]
    pub index2: f64,
    #[serde(default = "one")]
    pub index3: f64,
}

impl Default for RawWeights {
    fn default() -> Self {
        Self {
            index1: 1.0,
            index2: 1.0,
            index3: 1.0,
        }
    }
}

fn one() -> f64 {
    1.0
}

/// One design to evaluate instead of a matching.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [design] table")]
pub struct RawDesign {
    /// Spring stiffness, N/mm (not with a measured spring: give `spring_scale`).
    pub stiffness_n_per_mm: Option<f64>,
    /// Damping in tension (rebound), N·s/mm (not with a measured damper: give
    /// `damper_scale`).
    pub tension_damping_ns_per_mm: Option<f64>,
    /// Damping in compression (bump), N·s/mm (not with a measured damper).
    pub compression_damping_ns_per_mm: Option<f64>,
    /// A measured damper's curve times this, > 0 (default 1: as measured), both sides alike.
    pub damper_scale: Option<f64>,
    /// A measured damper's rebound side times this, > 0, with `damper_compression_scale`
    /// and instead of `damper_scale`: a design as `indexes.parquet` and the report order it.
    pub damper_rebound_scale: Option<f64>,
    /// A measured damper's compression side times this, > 0, with `damper_rebound_scale`.
    pub damper_compression_scale: Option<f64>,
    /// A measured spring's force times this, > 0 (default 1: as measured).
    pub spring_scale: Option<f64>,
}

/// A table's `[x, y]` points, each exactly two numbers: an array into `[f64; 2]` would keep
/// the first two of a longer point and drop the rest without a word (a missing bracket in
/// `[[0.0, 0.0], [0.1, 900.0, 0.52], …]` would lose a point).
fn points<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
    use serde::de::Error;
    Vec::<Vec<f64>>::deserialize(d)?
        .into_iter()
        .enumerate()
        .map(|(i, p)| match p.as_slice() {
            &[x, y] => Ok([x, y]),
            _ => Err(D::Error::custom(format!(
                "point {} is [{}]: {} numbers, a point is two: [x, y]",
                i + 1,
                p.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                p.len()
            ))),
        })
        .collect()
}

/// [`points`] of an optional key.
fn some_points<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<Vec<[f64; 2]>>, D::Error> {
    points(d).map(Some)
}
