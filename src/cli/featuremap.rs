//! `rotorfault featuremap`: seed 000 Tables 6-9 style feature maps from a dataset.

use std::path::PathBuf;

use super::CliError;
use crate::classify::Thresholds;
use crate::dataset::read;
use crate::diagnose::featuremap::{self, Filter};
use crate::diagnose::signatures::signatures;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A Markdown table (also `table`, the other subcommands' name for their text output).
    #[value(alias = "table")]
    Md,
    Csv,
    Json,
    Html,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Compare {
    /// Seed 000 Table 6 (hover rows) and Tables 7-9 (mu = 0.3 rows), as read back in
    /// docs/seed_results.md.
    Seed000,
}

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Rows: every converged faulted case (fault, severity, blade, condition) against the baseline of
its condition; columns: the faulty blade's tip lag, flap and torsion, the hub Fx Fy Fz Mx My Mz,
and seat vibration at 1/rev; each cell lists the harmonics whose vector change (or phase change)
is not negligible under the thresholds: `1-o` moderate, `4-●` significant, `4φ-●` significant
phase change only, `-` none.

Examples:
  rotorfault run campaigns/ganguli1995_hover.toml
  rotorfault featuremap out/ganguli1995_hover --compare seed000
  rotorfault featuremap out/ganguli1995_forward --compare seed000
  rotorfault featuremap out/yang_sh60_speed_sweep --speed-kt 80 --format csv
  rotorfault featuremap out/ganguli1995_hover --format html > table6.html")]
pub struct FeaturemapArgs {
    /// A run directory OUT/NAME (or its data/ directory), local or in an object store
    /// (s3://, gs://, az://: read through a local copy, see `rotorfault run --help`).
    #[arg(value_parser = super::place)]
    pub dataset: super::Place,
    /// Keep cases at this flight speed, kt.
    #[arg(long, conflicts_with = "mu")]
    pub speed_kt: Option<f64>,
    /// Keep cases at this advance ratio.
    #[arg(long)]
    pub mu: Option<f64>,
    /// Keep this fault entry (the campaign's fault name).
    #[arg(long)]
    pub fault: Option<String>,
    /// Keep this severity (in the fault's unit).
    #[arg(long, allow_negative_numbers = true)]
    pub severity: Option<f64>,
    /// Thresholds file (default: the shipped seed 000 Table 4, src/classify/table4.toml).
    #[arg(long)]
    pub thresholds: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Md)]
    pub format: Format,
    /// Print ours beside a seed's table, with the share of cells whose class agrees.
    #[arg(long, value_enum)]
    pub compare: Option<Compare>,
}

pub(super) fn run(args: &FeaturemapArgs) -> Result<String, CliError> {
    let t = match &args.thresholds {
        Some(p) => Thresholds::load(p).map_err(CliError::config)?,
        None => *Thresholds::table4(),
    };
    let not_dataset = |e: crate::dataset::io::DatasetError| match e {
        crate::dataset::io::DatasetError::Io { .. } => CliError::io(e),
        other => CliError::config(other),
    };
    let dataset = args.dataset.fetch()?;
    super::warn_if_incomplete(&dataset, &args.dataset);
    let cases = read::cases(&dataset).map_err(not_dataset)?;
    let harmonics = read::harmonics(&dataset).map_err(not_dataset)?;
    let sigs = signatures(&cases, &harmonics, &t);
    let filter = Filter {
        speed_kt: args.speed_kt,
        mu: args.mu,
        fault_name: args.fault.clone(),
        severity: args.severity,
    };
    let rows = featuremap::build(&sigs, &filter);
    if rows.is_empty() {
        return Err(CliError::config(anyhow::anyhow!(
            "{}: no converged faulted case with a baseline matches the selection",
            args.dataset
        )));
    }
    if let Some(Compare::Seed000) = args.compare {
        let cells = featuremap::compare_seed000(&rows);
        if cells.is_empty() {
            return Err(CliError::config(anyhow::anyhow!(
                "none of the seed 000 cases (the ganguli1995_hover or ganguli1995_forward fault names at the seed severities, in hover or at mu = 0.3) is in {}",
                args.dataset
            )));
        }
        let a = featuremap::Agreement::of(&cells);
        return Ok(match args.format {
            Format::Json => format!(
                "{}\n",
                serde_json::to_string_pretty(&featuremap::CompareJson {
                    schema_version: featuremap::SCHEMA_VERSION,
                    agreement_percent: if a.cells == 0 {
                        0.0
                    } else {
                        100.0 * a.class as f64 / a.cells as f64
                    },
                    agreement: a,
                    cells: &cells,
                })
                .map_err(CliError::io)?
            ),
            Format::Md => featuremap::comparison_to_markdown(&cells),
            Format::Csv => featuremap::comparison_to_csv(&cells),
            Format::Html => featuremap::comparison_to_html(&cells, &args.dataset.to_string()),
        });
    }
    Ok(match args.format {
        Format::Md => featuremap::to_markdown(&rows),
        Format::Csv => featuremap::to_csv(&rows),
        Format::Html => featuremap::to_html(&rows),
        Format::Json => format!(
            "{}\n",
            serde_json::to_string_pretty(&featuremap::to_json(&rows)).map_err(CliError::io)?
        ),
    })
}
