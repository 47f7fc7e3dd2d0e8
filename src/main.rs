//! `vtol`: the command line (`../shared/spec/export.md`).

use anyhow::Context;
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use vtol_transition::analysis::{self, AnalysisError};
use vtol_transition::export;
use vtol_transition::scenario::{Scenario, ScenarioError};

#[derive(Parser)]
#[command(
    name = "vtol",
    version,
    about = "Multiple time scales for VTOL transition dynamics (Ramnath)"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Scenario to open in the explorer.
    scenario: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Compute everything and write the JSON of export.md.
    Export {
        scenario: PathBuf,
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Time the full recompute.
    Bench {
        scenario: PathBuf,
        #[arg(long, default_value_t = 50)]
        repeat: usize,
    },
}

/// Exit 2: bad scenario or arguments; 1: anything else.
enum Failure {
    BadInput(String),
    Other(anyhow::Error),
}

impl From<ScenarioError> for Failure {
    fn from(e: ScenarioError) -> Self {
        Failure::BadInput(e.to_string())
    }
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Other(e)
    }
}

fn analysis_failure(path: &Path, e: AnalysisError) -> Failure {
    match e {
        AnalysisError::SingularAtStart { .. } => {
            Failure::BadInput(format!("{}: key `time.start`: {e}", path.display()))
        }
        AnalysisError::Invalid(m) => Failure::BadInput(format!("{}: {m}", path.display())),
        other => Failure::Other(anyhow::anyhow!("{}: {other}", path.display())),
    }
}

fn load(path: &Path) -> Result<Scenario, Failure> {
    let s = Scenario::from_file(path)?;
    for w in s.warnings() {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(s)
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Some(Command::Export { scenario, out }) => {
            let s = load(&scenario)?;
            let sol = analysis::solve(&s).map_err(|e| analysis_failure(&scenario, e))?;
            let text = serde_json::to_string(&export::to_json(&sol)).context("serialising")?;
            match out {
                Some(p) => {
                    std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?
                }
                None => println!("{text}"),
            }
            Ok(())
        }
        Some(Command::Bench { scenario, repeat }) => {
            let s = load(&scenario)?;
            let repeat = repeat.max(1);
            let mut ms = Vec::with_capacity(repeat);
            // one warm-up run
            analysis::solve(&s).map_err(|e| analysis_failure(&scenario, e))?;
            for _ in 0..repeat {
                let t0 = std::time::Instant::now();
                let sol = analysis::solve(&s).map_err(|e| analysis_failure(&scenario, e))?;
                ms.push(t0.elapsed().as_secs_f64() * 1e3);
                std::hint::black_box(sol);
            }
            ms.sort_by(f64::total_cmp);
            let median = ms[ms.len() / 2];
            println!(
                "recompute_ms median={median:.4} min={:.4} max={:.4} samples={}",
                ms[0],
                ms[ms.len() - 1],
                s.time.samples
            );
            Ok(())
        }
        None => Err(Failure::Other(anyhow::anyhow!(
            "the interactive explorer is not built yet; use `vtol export` or `vtol bench`"
        ))),
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::BadInput(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Other(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
