//! `rotorfault report`: one self-contained HTML page of a dataset's figures and tables.

use std::path::{Path, PathBuf};

use anyhow::anyhow;

use super::CliError;
use super::featuremap::Compare;
use crate::classify::Thresholds;
use crate::dataset::read;
use crate::report::{self, Evaluation, Options};

#[derive(Debug, clap::Args)]
#[command(after_help = "\
The page (inline SVG and CSS, no script, nothing fetched) has: the dataset's provenance
(campaign, code version, date, counts, the cases that did not converge and why); feature maps
(seed 000 Tables 6-9 style) per flight condition; per fault its harmonic bar charts of the
faulty blade's tip response and the hub loads, baseline beside damaged, magnitude and phase
(seed 000 Figs. 5-27); seat vibration and track against speed (seed 001); 1/rev clock charts
per blade position; signatures against severity with the thresholds; carpet maps of flap
inputs (seed 002); and, given --evaluation, the classifier's confusion matrix and robustness
curves. Every figure lists under it the values it shows with the dataset rows they come from.

Examples:
  rotorfault run campaigns/ganguli1995_forward.toml
  rotorfault report out/ganguli1995_forward --compare seed000 -o forward.html
  rotorfault report out/yang_sh60_speed_sweep --speed-kt 120 -o sweep.html --svg-dir figs
  rotorfault evaluate campaigns/sh60_holdout.toml --format json > eval.json
  rotorfault report out/sh60_signatures --evaluation eval.json -o signatures.html")]
pub struct ReportArgs {
    /// A run directory OUT/NAME (or its data/ directory), local or in an object store
    /// (s3://, gs://, az://: read through a local copy, see `rotorfault run --help`).
    #[arg(value_parser = super::place)]
    pub dataset: super::Place,
    /// The page, written atomically; `-` (the default) is the standard output.
    #[arg(short, long, default_value = "-")]
    pub out: PathBuf,
    /// Also write every figure as a standalone SVG file into this directory (created when
    /// missing; its parent must exist).
    #[arg(long)]
    pub svg_dir: Option<PathBuf>,
    /// Flight speed of the per-fault figures, kt (the nearest the dataset has); default: the
    /// speed with the most faulted cases.
    #[arg(long, allow_negative_numbers = true)]
    pub speed_kt: Option<f64>,
    /// Put the feature maps beside a seed's tables.
    #[arg(long, value_enum)]
    pub compare: Option<Compare>,
    /// An evaluation to show: the JSON of `evaluate --format json` (confusion matrix) or of
    /// `evaluate --sweep ... --format json` (robustness curves); repeat for several.
    #[arg(long = "evaluation", value_name = "FILE")]
    pub evaluations: Vec<PathBuf>,
    /// Thresholds file (default: the shipped seed 000 Table 4, src/classify/table4.toml).
    #[arg(long)]
    pub thresholds: Option<PathBuf>,
    /// Highest harmonic of the bar charts.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub max_harmonic: u32,
}

pub(super) fn run(args: &ReportArgs) -> Result<String, CliError> {
    if let Some(v) = args.speed_kt
        && !(v.is_finite() && (0.0..=1000.0).contains(&v))
    {
        return Err(CliError::config(anyhow!(
            "--speed-kt {v}: a flight speed is a number of knots from 0 to 1000"
        )));
    }
    let inputs: Vec<(&str, Option<&Path>)> = args
        .evaluations
        .iter()
        .map(|p| ("--evaluation", Some(p.as_path())))
        .collect();
    super::one_stdin(&inputs)?;
    if !super::is_stdout(&args.out) {
        super::existing_parent("--out", &args.out)?;
    }
    if let Some(d) = &args.svg_dir {
        if super::is_stdout(d) {
            return Err(CliError::config(anyhow!(
                "--svg-dir -: the figures are files in a directory; the page itself goes to the standard output with --out -"
            )));
        }
        if !d.is_dir() {
            super::existing_parent("--svg-dir", d)?;
        }
    }
    let thresholds = match &args.thresholds {
        Some(p) => Thresholds::load(p).map_err(CliError::config)?,
        None => *Thresholds::table4(),
    };
    let mut evaluations = Vec::new();
    for p in &args.evaluations {
        let text = crate::input::read_text(p, crate::input::FileKind::Evaluation)
            .map_err(|e| CliError::config(anyhow!("--evaluation {}: {e}", p.display())))?;
        evaluations
            .push(Evaluation::parse(&p.display().to_string(), &text).map_err(CliError::config)?);
    }
    let not_dataset = |e: crate::dataset::io::DatasetError| match e {
        crate::dataset::io::DatasetError::Io { .. } => CliError::dataset(e),
        other => CliError::config(other),
    };
    let dataset = args.dataset.fetch()?;
    super::warn_if_incomplete(&dataset, &args.dataset);
    let provenance = read::provenance(&dataset).map_err(not_dataset)?;
    let cases = read::cases(&dataset).map_err(not_dataset)?;
    // Every source the page draws (the pitch-link loads are not: a tenth of the rows).
    let harmonics = read::harmonics_where(&dataset, |source, _, _| source != "pitch_link")
        .map_err(not_dataset)?;
    let name = provenance.campaign_name.clone().unwrap_or_else(|| {
        dataset
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| args.dataset.to_string())
    });
    let options = Options {
        thresholds,
        speed_kt: args.speed_kt,
        compare_seed000: matches!(args.compare, Some(Compare::Seed000)),
        max_harmonic: args.max_harmonic,
    };
    let r = report::build(
        &name,
        &provenance,
        &cases,
        &harmonics,
        &evaluations,
        &options,
    );
    let page = r.to_html();
    let figures = r.figures().count();
    if let Some(dir) = &args.svg_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::io(anyhow!("--svg-dir {}: {e}", dir.display())))?;
        for f in r.figures() {
            let p = dir.join(format!("{}.svg", f.id));
            crate::atomic::write_atomic(&p, f.svg.as_bytes())
                .map_err(|e| CliError::io(anyhow!("{}: {e}", p.display())))?;
        }
    }
    if super::is_stdout(&args.out) {
        return Ok(page);
    }
    crate::atomic::write_atomic(&args.out, page.as_bytes())
        .map_err(|e| CliError::io(anyhow!("{}: {e}", args.out.display())))?;
    let mut out = format!(
        "wrote {} ({} figures, {:.1} MB)\n",
        args.out.display(),
        figures,
        page.len() as f64 / 1e6
    );
    if let Some(d) = &args.svg_dir {
        out.push_str(&format!("wrote {figures} SVG files into {}\n", d.display()));
    }
    Ok(out)
}
