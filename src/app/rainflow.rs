//! `suspviz rainflow`: a recorded signal counted with the rainflow counter the simulation
//! uses ([`crate::damage::rainflow`]), from a column of a CSV or Parquet file, optionally the
//! rows where other columns have given values (one run of `timeseries.parquet`), in the
//! file's row order. It prints the cycles and their pseudo-damage.

use std::path::{Path, PathBuf};

use ::parquet::arrow::ProjectionMask;
use ::parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use arrow::array::{Array, AsArray};
use arrow::datatypes::{DataType, Float64Type};

use crate::damage::{Cycle, CycleList, PseudoDamage, Rainflow};
use crate::error::{Num, UsageError};
use anyhow::Context;

/// What `rainflow` prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RainflowFormat {
    /// A summary and the range histogram.
    Text,
    /// Every cycle: range, mean, count, start and end sample.
    Csv,
    /// The summary and every cycle.
    Json,
}

/// What `rainflow` is asked to count.
#[derive(Debug, Clone)]
pub struct RainflowArgs {
    pub file: PathBuf,
    pub column: String,
    /// `column=value` pairs a row must match to be counted.
    pub filters: Vec<String>,
    pub exponent: f64,
    pub reference: f64,
    pub format: RainflowFormat,
}

fn usage(message: String) -> anyhow::Error {
    UsageError(message).into()
}

/// A row filter: the column and the value it must hold (as a number where it reads as one).
struct Filter {
    column: String,
    text: String,
    number: Option<f64>,
}

impl Filter {
    fn parse(s: &str) -> Result<Self, anyhow::Error> {
        let Some((c, v)) = s.split_once('=') else {
            return Err(usage(format!(
                "--where {s:?}: give COLUMN=VALUE, e.g. --where speed_kmh=60"
            )));
        };
        let (c, v) = (c.trim(), v.trim());
        if c.is_empty() {
            return Err(usage(format!("--where {s:?}: no column before '='")));
        }
        Ok(Filter {
            column: c.to_string(),
            text: v.to_string(),
            number: v.parse::<f64>().ok(),
        })
    }

    fn matches(&self, cell: &str) -> bool {
        let cell = cell.trim();
        match (self.number, cell.parse::<f64>()) {
            (Some(a), Ok(b)) => a == b,
            _ => cell == self.text,
        }
    }
}

/// The counted series' cycles and how many samples it had.
struct Counted {
    samples: u64,
    cycles: Vec<Cycle>,
}

/// Counts the series as it is read.
struct Counter {
    rf: Rainflow,
    cycles: CycleList,
}

impl Counter {
    fn new() -> Self {
        Counter {
            rf: Rainflow::new(),
            cycles: CycleList::default(),
        }
    }
    fn push(&mut self, x: f64) {
        self.rf.push_indexed(x, &mut self.cycles);
    }
    fn finish(mut self) -> Counted {
        let samples = self.rf.samples();
        self.rf.finish_indexed(&mut self.cycles);
        Counted {
            samples,
            cycles: self.cycles.0,
        }
    }
}

fn is_ext(p: &Path, ext: &str) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// Reads and counts the column of a CSV file (a header line, comma-separated).
fn count_csv(path: &Path, column: &str, filters: &[Filter]) -> anyhow::Result<Counted> {
    let f = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| usage(format!("{f}: cannot read the file: {e}")))?;
    let Some(records) = crate::csv::records(&text) else {
        return Err(usage(format!("{f}: no header line (the file is empty)")));
    };
    let names = records.header.clone();
    let index = |c: &str| {
        if names.iter().filter(|n| **n == c).count() > 1 {
            return Err(usage(format!(
                "{f}: the header names column {c:?} more than once: which one is meant is not clear"
            )));
        }
        names.iter().position(|n| *n == c).ok_or_else(|| {
            usage(format!(
                "{f}: no column {c:?}; the header has {}",
                names.join(", ")
            ))
        })
    };
    let k = index(column)?;
    let fk: Vec<usize> = filters
        .iter()
        .map(|w| index(&w.column))
        .collect::<Result<_, _>>()?;
    let mut counter = Counter::new();
    for record in records {
        let (line, cells) = record.map_err(|c| {
            usage(format!(
                "{f}: line {}: {} fields, the header has {}",
                c.line, c.fields, c.header
            ))
        })?;
        if !filters.iter().zip(&fk).all(|(w, &i)| w.matches(cells[i])) {
            continue;
        }
        let cell = cells[k];
        match cell.parse::<f64>() {
            Ok(x) if x.is_finite() => counter.push(x),
            _ => {
                return Err(usage(format!(
                    "{f}: line {line}: {column} = {cell:?} is not a finite number"
                )));
            }
        }
    }
    Ok(counter.finish())
}

/// Reads and counts the column of a Parquet file, batch by batch.
fn count_parquet(path: &Path, column: &str, filters: &[Filter]) -> anyhow::Result<Counted> {
    let f = path.display();
    let file =
        std::fs::File::open(path).map_err(|e| usage(format!("{f}: cannot read the file: {e}")))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| usage(format!("{f}: not a readable Parquet file: {e}")))?;
    let fields = builder.schema().fields().clone();
    let index = |c: &str| {
        fields.iter().position(|x| x.name() == c).ok_or_else(|| {
            usage(format!(
                "{f}: no column {c:?}; the file has {}",
                fields
                    .iter()
                    .map(|x| x.name().as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })
    };
    let k = index(column)?;
    // A pandas categorical of numbers is a dictionary of them, read as its values.
    let numbers = match fields[k].data_type() {
        DataType::Dictionary(_, values) => values.is_numeric(),
        t => t.is_numeric(),
    };
    if !numbers {
        return Err(usage(format!(
            "{f}: column {column:?} is {}, not numbers",
            fields[k].data_type()
        )));
    }
    let fk: Vec<usize> = filters
        .iter()
        .map(|w| index(&w.column))
        .collect::<Result<_, _>>()?;
    let mut leaves: Vec<usize> = std::iter::once(k).chain(fk.iter().copied()).collect();
    leaves.sort_unstable();
    leaves.dedup();
    if let Some(x) = crate::output::table::untyped_dictionary(leaves.iter().map(|&i| &fields[i])) {
        return Err(usage(format!(
            "{f}: column {:?} is {} ({}), which cannot be read",
            x.name(),
            x.data_type(),
            crate::output::table::UNTYPED_DICTIONARY
        )));
    }
    let mask = ProjectionMask::roots(builder.parquet_schema(), leaves.iter().copied());
    let reader = builder
        .with_projection(mask)
        .build()
        .map_err(|e| usage(format!("{f}: {e}")))?;
    // Columns of the projected batches are in the file's order.
    let at = |i: usize| leaves.iter().position(|&x| x == i).expect("projected");
    let mut counter = Counter::new();
    let mut row = 0usize;
    for batch in reader {
        let batch = batch.map_err(|e| {
            usage(format!(
                "{f}: cannot read the records from {}: {e}",
                row + 1
            ))
        })?;
        let values = arrow::compute::cast(batch.column(at(k)), &DataType::Float64)
            .map_err(|e| usage(format!("{f}: column {column:?}: {e}")))?;
        let values = values.as_primitive::<Float64Type>();
        let keys: Vec<_> = fk
            .iter()
            .map(|&i| {
                arrow::compute::cast(batch.column(at(i)), &DataType::Utf8)
                    .map_err(|e| usage(format!("{f}: column {:?}: {e}", fields[i].name())))
            })
            .collect::<Result<_, _>>()?;
        for r in 0..batch.num_rows() {
            let keep = filters.iter().zip(&keys).all(|(w, a)| {
                let a = a.as_string::<i32>();
                !a.is_null(r) && w.matches(a.value(r))
            });
            if keep {
                let x = values.value(r);
                if values.is_null(r) || !x.is_finite() {
                    let shown = if values.is_null(r) {
                        "null".to_string()
                    } else {
                        x.to_string()
                    };
                    return Err(usage(format!(
                        "{f}: record {}: {column} = {shown} is not a finite number",
                        row + r + 1
                    )));
                }
                counter.push(x);
            }
        }
        row += batch.num_rows();
    }
    Ok(counter.finish())
}

/// The summary of a count, as the text and JSON formats give it.
fn summary_json(a: &RainflowArgs, c: &Counted, damage: &PseudoDamage) -> serde_json::Value {
    let full = c.cycles.iter().filter(|x| x.count == 1.0).count();
    let max_range = c.cycles.iter().map(|x| x.range).fold(0.0, f64::max);
    serde_json::json!({
        "file": a.file.display().to_string(),
        "column": a.column,
        "where": a.filters,
        "samples": c.samples,
        "full_cycles": full,
        "half_cycles": c.cycles.len() - full,
        "cycles": damage.cycles,
        "max_range": max_range,
        "exponent": a.exponent,
        "reference_range": a.reference,
        "pseudo_damage": damage.sum,
    })
}

/// The cycles, counted and summed, as `format` asks.
pub fn rainflow_text(a: &RainflowArgs) -> anyhow::Result<String> {
    if !(a.exponent.is_finite() && a.exponent > 0.0) {
        return Err(usage(format!(
            "--exponent {} is not allowed: the S–N slope must be > 0",
            Num(a.exponent)
        )));
    }
    if !(a.reference.is_finite() && a.reference > 0.0) {
        return Err(usage(format!(
            "--reference {} is not allowed: must be > 0",
            Num(a.reference)
        )));
    }
    let filters: Vec<Filter> = a
        .filters
        .iter()
        .map(|s| Filter::parse(s))
        .collect::<Result<_, _>>()?;
    let counted = if is_ext(&a.file, "parquet") {
        count_parquet(&a.file, &a.column, &filters)?
    } else if is_ext(&a.file, "csv") {
        count_csv(&a.file, &a.column, &filters)?
    } else {
        return Err(usage(format!(
            "{}: give a .csv or a .parquet file",
            a.file.display()
        )));
    };
    if counted.samples == 0 {
        return Err(usage(format!(
            "{}: no rows{} to count",
            a.file.display(),
            if a.filters.is_empty() {
                String::new()
            } else {
                format!(" where {}", a.filters.join(" and "))
            }
        )));
    }
    let mut damage = PseudoDamage::new(a.exponent, a.reference);
    for c in &counted.cycles {
        crate::damage::Cycles::cycle(&mut damage, c.range, c.mean, c.count);
    }
    // Finite samples can still overflow: a range of 2e308, or (range / reference)^m. Refused
    // as input too large to count, not printed as inf or as a null.
    let too_large = |what: String| {
        usage(format!(
            "{}: column {:?}: {what}",
            a.file.display(),
            a.column
        ))
    };
    if let Some(c) = counted
        .cycles
        .iter()
        .find(|c| !(c.range.is_finite() && c.mean.is_finite()))
    {
        return Err(too_large(format!(
            "the cycle between samples {} and {} has a range beyond the largest number: the values are too large to count (rescale them)",
            c.start, c.end
        )));
    }
    if !damage.sum.is_finite() {
        let largest = counted.cycles.iter().map(|c| c.range).fold(0.0, f64::max);
        return Err(too_large(format!(
            "the pseudo-damage overflows: the largest range {largest:e} over --reference {} to the power --exponent {} is beyond the largest number (rescale the values or give a larger --reference)",
            Num(a.reference),
            Num(a.exponent)
        )));
    }
    Ok(match a.format {
        RainflowFormat::Csv => {
            let mut s = String::from("range,mean,count,start,end\n");
            for c in &counted.cycles {
                s.push_str(&format!(
                    "{:?},{:?},{},{},{}\n",
                    c.range, c.mean, c.count, c.start, c.end
                ));
            }
            s
        }
        RainflowFormat::Json => {
            let mut j = summary_json(a, &counted, &damage);
            j["cycle_list"] = counted
                .cycles
                .iter()
                .map(|c| serde_json::json!([c.range, c.mean, c.count, c.start, c.end]))
                .collect();
            format!("{}\n", serde_json::to_string_pretty(&j)?)
        }
        RainflowFormat::Text => text(a, &counted, &damage),
    })
}

/// A summary and a ten-bin range histogram with each bin's share of the damage.
fn text(a: &RainflowArgs, c: &Counted, d: &PseudoDamage) -> String {
    let j = summary_json(a, c, d);
    let mut s = format!(
        "{} {}{}: {} samples, {} full and {} half cycles, largest range {}\n\
         pseudo-damage Σ n·(range/{})^{} = {:.6e}\n",
        a.file.display(),
        a.column,
        if a.filters.is_empty() {
            String::new()
        } else {
            format!(" where {}", a.filters.join(" and "))
        },
        c.samples,
        j["full_cycles"],
        j["half_cycles"],
        sig(j["max_range"].as_f64().unwrap_or(0.0)),
        Num(a.reference),
        Num(a.exponent),
        d.sum
    );
    let max = j["max_range"].as_f64().unwrap_or(0.0);
    if max > 0.0 {
        let bins = 10;
        let mut n = vec![0.0; bins];
        let mut dd = vec![0.0; bins];
        for x in &c.cycles {
            let b = (((x.range / max) * bins as f64).ceil() as usize).clamp(1, bins) - 1;
            n[b] += x.count;
            dd[b] += d.of(x.range, x.count);
        }
        s.push_str("      range from … to      cycles  share of damage\n");
        for b in 0..bins {
            s.push_str(&format!(
                "{:>10} … {:>10} {:>10} {:>12.2} %\n",
                sig(max * b as f64 / bins as f64),
                sig(max * (b + 1) as f64 / bins as f64),
                n[b],
                if d.sum > 0.0 {
                    // The share first: 100 × a bin's damage may overflow where the share does not.
                    100.0 * (dd[b] / d.sum)
                } else {
                    0.0
                }
            ));
        }
    }
    s
}

/// `v` with four significant digits.
fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// `suspviz rainflow`: prints the count.
pub fn rainflow(a: &RainflowArgs) -> anyhow::Result<()> {
    use std::io::Write;
    let s = rainflow_text(a)?;
    std::io::stdout()
        .write_all(s.as_bytes())
        .context("cannot write to standard output")?;
    Ok(())
}
