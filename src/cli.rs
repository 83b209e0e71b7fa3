//! The command line (part of the binary only: the library knows no clap types). Doc comments
//! are the help text; each command has an example line. Each argument struct maps onto the
//! library's own.

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

/// Graphical matching of suspension stiffness, damping and tension/compression ratio for
/// vehicles whose load changes a lot between empty and full.
///
/// Example: suspviz run scenarios/c_grade.toml
#[derive(Debug, Parser)]
#[command(name = "suspviz", version, about, long_about = None, after_help = "Example: suspviz run scenarios/c_grade.toml && suspviz report recordings/c_grade")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario: empty and full load over the road at every speed, through the stages.
    #[command(
        after_help = "Example: suspviz run scenarios/hybrid_ad.toml --out recordings --jobs 2"
    )]
    Run(RunArgs),
    /// Merge the shards of a map (`run --shard I/N`) into the folder one machine writes.
    #[command(
        after_help = "Example: suspviz run scenarios/map_study.toml --shard 0/2 && suspviz run scenarios/map_study.toml --shard 1/2 && suspviz merge recordings/map_study"
    )]
    Merge(MergeArgs),
    /// Summarise a recording folder from its Parquet tables: feasible ranges and the design.
    #[command(after_help = "Example: suspviz report recordings/c_grade --format markdown")]
    Report(ReportArgs),
    /// Open a recording in the Rerun viewer, or re-simulate it to verify its indexes.
    #[command(
        after_help = "Example: suspviz replay recordings/c_grade    |    suspviz replay --verify recordings/c_grade"
    )]
    Replay(ReplayArgs),
    /// Validate scenario files without running them and print their plans.
    #[command(after_help = "Example: suspviz check scenarios/*.toml")]
    Check(CheckArgs),
    /// Describe a road: length, spacing, RMS, ISO 8608 class, IRI; a profile file (.csv,
    /// .parquet, OpenCRG .crg) or the road a scenario drives.
    #[command(
        after_help = "Example: suspviz road scenarios/roads/pave.crg    |    suspviz road scenarios/c_grade.toml --format json --out recordings/c_grade_road"
    )]
    Road(RoadArgs),
    /// Count the load cycles of a recorded signal (ASTM E1049 rainflow, the counter the
    /// simulation uses) and their pseudo-damage Σ n·(range/reference)^m: a column of a .csv or
    /// .parquet file, in row order, optionally only the rows where other columns match.
    #[command(
        after_help = "Example: suspviz rainflow recordings/c_grade/timeseries.parquet --column suspension_deformation_mm --where stage=ratio --where speed_kmh=40 --where load=full"
    )]
    Rainflow(RainflowArgs),
    /// Print the JSON Schema of the scenario format (for taplo / Even Better TOML).
    #[command(after_help = "Example: suspviz schema > suspviz.schema.json")]
    Schema,
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scenario file (TOML).
    pub file: PathBuf,
    /// Folder the recording folder `<name>/` is written into.
    #[arg(long, default_value = "recordings")]
    pub out: PathBuf,
    /// Worker threads, 1 to 1024 (default: all cores).
    #[arg(long, short, value_parser = jobs_parser())]
    pub jobs: Option<usize>,
    /// Which runs get time series (Rerun and timeseries.parquet). With more than three
    /// seeds, `selected` keeps the first seed's only; `all` gives every seed's runs.
    #[arg(long, value_enum, default_value_t = TimeSeries::Selected)]
    pub timeseries: TimeSeries,
    /// Keep every N-th time-series sample (default 10: 100 Hz at dt = 1 ms, which resolves
    /// the body and wheel-hop modes; 1 keeps every step; at most the shortest run's steps).
    /// Indexes always use every step.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..))]
    pub decimate: u32,
    /// Also stream the recordings to a Rerun viewer as they are made (starts `rerun` from
    /// PATH; without one the run still writes its files and says how to get it).
    #[arg(long)]
    pub spawn: bool,
    /// No progress bar and no summary.
    #[arg(long, short)]
    pub quiet: bool,
    /// Replace an existing recording folder of the same name (with --shard: that shard's, and
    /// a shard is then also written beside a run of another scenario in OUT/NAME/).
    #[arg(long)]
    pub force: bool,
    /// Run shard I of N of a map ([map] alone): a deterministic slice of its runs, written to
    /// OUT/NAME/shards/I-of-N/ for `suspviz merge`. Without it, a job array's environment
    /// gives the shard (SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX with --shard-count,
    /// AWS_BATCH_JOB_ARRAY_INDEX); `off` runs the whole scenario whatever the environment.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    pub shard: Option<suspviz::app::ShardArg>,
    /// The shard count of a Kubernetes Indexed Job (its completions): the shard number is
    /// JOB_COMPLETION_INDEX.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub shard_count: Option<u64>,
}

/// At least one thread, and no more than a machine could run: 100000 once hung the run while
/// it made them.
fn jobs_parser() -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024)
}

fn parse_shard(s: &str) -> Result<suspviz::app::ShardArg, suspviz::app::ShardError> {
    suspviz::app::ShardArg::parse(s)
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The recording folder OUT/NAME holding shards/ (written by `run --shard`).
    pub dir: PathBuf,
    /// Worker threads, 1 to 1024 (default: all cores).
    #[arg(long, short, value_parser = jobs_parser())]
    pub jobs: Option<usize>,
    /// No summary.
    #[arg(long, short)]
    pub quiet: bool,
}

impl From<&MergeArgs> for suspviz::app::MergeArgs {
    fn from(a: &MergeArgs) -> Self {
        Self {
            dir: a.dir.clone(),
            jobs: a.jobs,
            quiet: a.quiet,
        }
    }
}

/// Which runs get time series. The two layouts differ: a quarter car's stages trace as they
/// sweep, while a two-axle vehicle traces the design it ends with (its sweeps' points would
/// add hundreds of megabytes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TimeSeries {
    /// Quarter car: each stage's starting and chosen point (a map's reference and best
    /// point). Two-axle vehicle: the final design only. Every speed and load, every seed
    /// (with more than three seeds, the first seed's).
    Selected,
    /// Quarter car: every run of every stage, every seed (a map's as with `selected`).
    /// Two-axle vehicle: the final design at every seed, and in timeseries.parquet each
    /// sweep's start and chosen point too.
    All,
    /// None.
    None,
}

impl From<TimeSeries> for suspviz::TimeSeries {
    fn from(t: TimeSeries) -> Self {
        match t {
            TimeSeries::Selected => suspviz::TimeSeries::Selected,
            TimeSeries::All => suspviz::TimeSeries::All,
            TimeSeries::None => suspviz::TimeSeries::None,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Table,
    Markdown,
    Json,
    /// One self-contained page (inline SVG figures, no network) for a design review.
    Html,
}

impl From<Format> for suspviz::reports::Format {
    fn from(f: Format) -> Self {
        match f {
            Format::Table => suspviz::reports::Format::Table,
            Format::Markdown => suspviz::reports::Format::Markdown,
            Format::Json => suspviz::reports::Format::Json,
            Format::Html => suspviz::reports::Format::Html,
        }
    }
}

impl From<&RunArgs> for suspviz::app::RunArgs {
    fn from(a: &RunArgs) -> Self {
        Self {
            file: a.file.clone(),
            out: a.out.clone(),
            jobs: a.jobs,
            timeseries: a.timeseries.into(),
            decimate: a.decimate,
            spawn: a.spawn,
            quiet: a.quiet,
            force: a.force,
            shard: a.shard.unwrap_or_default(),
            shard_count: a.shard_count.map(|n| n as usize),
        }
    }
}

impl From<&ReplayArgs> for suspviz::app::ReplayArgs {
    fn from(a: &ReplayArgs) -> Self {
        Self {
            path: a.path.clone(),
            verify: a.verify,
        }
    }
}

impl From<&CheckArgs> for suspviz::app::CheckArgs {
    fn from(a: &CheckArgs) -> Self {
        Self {
            files: a.files.clone(),
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// A recording folder written by `suspviz run`.
    pub dir: PathBuf,
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Write the report to FILE (replaced whole, never left half-written) instead of stdout.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// A recording folder or one .rrd file.
    pub path: PathBuf,
    /// Re-simulate from the scenario stored in the recording and confirm identical indexes.
    #[arg(long)]
    pub verify: bool,
}

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Scenario files.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

/// Output formats of `road`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RoadFormat {
    Text,
    Json,
}

#[derive(Debug, clap::Args)]
pub struct RoadArgs {
    /// A profile file (.csv or .parquet with distance_m and elevation_mm or elevation_m; .crg:
    /// ASAM OpenCRG), or a scenario (.toml) whose road it samples.
    pub file: PathBuf,
    /// .crg: the long section at this lateral offset from the reference line, m (left positive).
    #[arg(long, allow_hyphen_values = true)]
    pub lateral_m: Option<f64>,
    /// A generated road is sampled at this speed (default: the scenario's first); the RMS road
    /// velocity is given at it (default: at each of the scenario's speeds).
    #[arg(long)]
    pub speed_kmh: Option<f64>,
    #[arg(long, value_enum, default_value_t = RoadFormat::Text)]
    pub format: RoadFormat,
    /// Also write road.parquet (the profile), road_psd.parquet (the PSD and the ISO 8608
    /// class boundaries) and road.rrd into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl From<&RoadArgs> for suspviz::app::RoadArgs {
    fn from(a: &RoadArgs) -> Self {
        Self {
            file: a.file.clone(),
            lateral_m: a.lateral_m,
            speed_kmh: a.speed_kmh,
            json: a.format == RoadFormat::Json,
            out: a.out.clone(),
        }
    }
}

/// Output formats of `rainflow`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RainflowFormat {
    /// A summary and the range histogram with each bin's share of the damage.
    Text,
    /// Every cycle: range, mean, count, start and end sample (0-based among the rows counted).
    Csv,
    /// The summary and every cycle.
    Json,
}

#[derive(Debug, clap::Args)]
pub struct RainflowArgs {
    /// A .csv (with a header line) or .parquet file.
    pub file: PathBuf,
    /// The column to count.
    #[arg(long)]
    pub column: String,
    /// Count only the rows where COLUMN has VALUE (numbers compare as numbers); repeat to
    /// narrow further, e.g. to one run of timeseries.parquet.
    #[arg(long = "where", value_name = "COLUMN=VALUE")]
    pub filters: Vec<String>,
    /// The S–N (Wöhler) slope m of the pseudo-damage.
    #[arg(long, default_value_t = 5.0, allow_hyphen_values = true)]
    pub exponent: f64,
    /// The reference range, in the column's units (1000: 1 kN for a force in N).
    #[arg(long, default_value_t = suspviz::durability::REFERENCE_RANGE_N, allow_hyphen_values = true)]
    pub reference: f64,
    #[arg(long, value_enum, default_value_t = RainflowFormat::Text)]
    pub format: RainflowFormat,
}

impl From<&RainflowArgs> for suspviz::app::RainflowArgs {
    fn from(a: &RainflowArgs) -> Self {
        Self {
            file: a.file.clone(),
            column: a.column.clone(),
            filters: a.filters.clone(),
            exponent: a.exponent,
            reference: a.reference,
            format: match a.format {
                RainflowFormat::Text => suspviz::app::RainflowFormat::Text,
                RainflowFormat::Csv => suspviz::app::RainflowFormat::Csv,
                RainflowFormat::Json => suspviz::app::RainflowFormat::Json,
            },
        }
    }
}
