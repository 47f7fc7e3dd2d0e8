//! `vtol`: the command line (`../shared/spec/export.md`).

use anyhow::Context;
use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use vtol_transition::analysis::{self, AnalysisError};
use vtol_transition::export;
use vtol_transition::render::{self, ImageOptions};
use vtol_transition::scenario::{Scenario, ScenarioError};
use vtol_transition::summary;
use vtol_transition::views::{self, View, ViewOptions};

/// mimalloc instead of glibc's malloc: a recompute allocates ~3 MB of tables
/// (samples, integrals, the Solution) and frees them; glibc trims that memory back to
/// the kernel after each solve, so the next one took ~600 page faults — a third of
/// a 2-DOF recompute (perf stat). mimalloc keeps freed pages for reuse.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
    /// Explorer: close after N frames with a result on screen (end-to-end tests).
    #[arg(long, value_name = "N")]
    frames: Option<u64>,
    /// Explorer: write the last frame to this PNG (with --frames; alone: after 10 frames).
    #[arg(long, value_name = "FILE.png")]
    screenshot: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Compute everything and write the JSON of export.md.
    Export {
        /// The scenario file (TOML, scenario.md).
        #[arg(value_name = "SCENARIO.toml")]
        scenario: PathBuf,
        /// Where to write the JSON (standard output without it).
        #[arg(long, value_name = "FILE.json")]
        out: Option<PathBuf>,
    },
    /// Render one view headless to PNG.
    Render {
        /// The scenario file (TOML, scenario.md).
        #[arg(value_name = "SCENARIO.toml")]
        scenario: PathBuf,
        /// locus, response, surface, impulse or all
        #[arg(long)]
        view: String,
        /// The PNG to write.
        #[arg(long, value_name = "FILE.png")]
        out: PathBuf,
        /// Image size WxH in pixels (default: a size that suits the view).
        #[arg(long)]
        size: Option<String>,
        /// Pixels per point (text and line scale), e.g. 2 for a high-DPI image.
        #[arg(long, default_value_t = 1.0)]
        scale: f32,
        /// Time cursor to mark, in seconds.
        #[arg(long)]
        cursor: Option<f64>,
        /// The root branch the extended-space surface shows (0 … order − 1; default:
        /// the mode that carries most of the response).
        #[arg(long, value_name = "BRANCH")]
        mode: Option<usize>,
    },
    /// Print a text digest of each scenario: order, roots at both ends, events,
    /// each approximation's error, warnings.
    Summary {
        /// One or more scenario files (TOML, scenario.md).
        #[arg(value_name = "SCENARIO.toml", required = true)]
        scenarios: Vec<PathBuf>,
    },
    /// Time the full recompute.
    Bench {
        /// The scenario file (TOML, scenario.md).
        #[arg(value_name = "SCENARIO.toml")]
        scenario: PathBuf,
        /// Timed recomputes (1 … 1000000).
        #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
        repeat: u32,
    },
}

/// Exit 2: bad scenario or arguments; 1: anything else.
enum Failure {
    BadInput(String),
    Other(anyhow::Error),
    /// An exit status whose messages are on stderr already (`summary`, file by file).
    Reported(u8),
}

impl Failure {
    /// Prints the message (`error: …`) and gives the exit status: 2 for bad input,
    /// 1 for anything else.
    fn report(&self) -> u8 {
        match self {
            Failure::BadInput(m) => {
                eprintln!("error: {m}");
                2
            }
            Failure::Other(e) => {
                eprintln!("error: {e:#}");
                1
            }
            Failure::Reported(code) => *code,
        }
    }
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
    let key = match e {
        AnalysisError::SingularAtStart { .. } | AnalysisError::OverflowAtStart { .. } => {
            "time.start"
        }
        AnalysisError::InitialOverflow { .. } | AnalysisError::NoEquation { .. } => {
            "initial.output"
        }
        AnalysisError::Invalid(m) => {
            return Failure::BadInput(format!("{}: {m}", path.display()));
        }
        other => return Failure::Other(anyhow::anyhow!("{}: {other}", path.display())),
    };
    // the file parsed a moment ago: read again for the key's line
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let label = path.display().to_string();
    Failure::BadInput(Scenario::error_at_key(&text, &label, key, e.to_string()).to_string())
}

fn load(path: &Path) -> Result<Scenario, Failure> {
    let s = Scenario::from_file(path)?;
    for w in s.warnings() {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(s)
}

/// Solves, printing the analysis's own warnings (an overflow, repeated roots at the
/// start; the scenario's were printed by [`load`]) to stderr as `load` does.
fn solve(path: &Path, s: &Scenario) -> Result<analysis::Solution, Failure> {
    let sol = analysis::solve(s).map_err(|e| analysis_failure(path, e))?;
    let from_scenario = s.warnings().len();
    for w in sol.warnings.iter().skip(from_scenario) {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(sol)
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Some(Command::Export { scenario, out }) => {
            let s = load(&scenario)?;
            let sol = solve(&scenario, &s)?;
            // streamed from the solution (no JSON tree in memory), buffered
            match out {
                Some(p) => {
                    let writing = || format!("writing {}", p.display());
                    let file = std::fs::File::create(&p).with_context(writing)?;
                    let mut w = std::io::BufWriter::new(file);
                    export::write(&sol, &mut w).with_context(writing)?;
                    w.flush().with_context(writing)?;
                }
                None => {
                    let mut w = std::io::BufWriter::new(std::io::stdout().lock());
                    export::write(&sol, &mut w).context("writing to standard output")?;
                    writeln!(w)
                        .and_then(|_| w.flush())
                        .context("writing to standard output")?;
                }
            }
            Ok(())
        }
        Some(Command::Render {
            scenario,
            view,
            out,
            size,
            scale,
            cursor,
            mode,
        }) => {
            let v = View::from_name(&view).ok_or_else(|| {
                Failure::BadInput(format!(
                    "--view {view}: must be one of locus, response, surface, impulse, all"
                ))
            })?;
            let (w, h) = match size {
                Some(s) => parse_size(&s)?,
                None => v.default_size(),
            };
            if !(scale.is_finite() && (0.25..=8.0).contains(&scale)) {
                return Err(Failure::BadInput(format!(
                    "--scale {scale}: must be in 0.25 … 8"
                )));
            }
            let s = load(&scenario)?;
            if let Some(c) = cursor
                && !(c >= s.time.start && c <= s.time.end)
            {
                return Err(Failure::BadInput(format!(
                    "--cursor {c:?}: must be a time in the window, {} … {} s",
                    s.time.start, s.time.end
                )));
            }
            let sol = solve(&scenario, &s)?;
            if let Some(m) = mode
                && m >= sol.order
            {
                return Err(Failure::BadInput(format!(
                    "--mode {m}: {} has an equation of order {}, so its branches are 0 … {}",
                    scenario.display(),
                    sol.order,
                    sol.order.saturating_sub(1)
                )));
            }
            let opts = ViewOptions {
                cursor_t: cursor,
                surface_mode: mode,
                ..Default::default()
            };
            let fig = views::figure(&sol, v, &opts);
            let image = ImageOptions {
                width: w,
                height: h,
                pixels_per_point: scale,
                sample_count: 4,
            };
            render::render_to_png(&fig, &image, &out)
                .map_err(|e| Failure::Other(anyhow::anyhow!("{e}")))?;
            Ok(())
        }
        Some(Command::Summary { scenarios }) => {
            // every file is summarised; a bad one is reported and the next one read,
            // and the exit status is 1 if any failed for other reasons than bad input,
            // else 2 if any was bad
            let mut status = 0u8;
            let mut stdout = std::io::stdout().lock();
            for (i, path) in scenarios.iter().enumerate() {
                let solved = Scenario::from_file(path)
                    .map_err(Failure::from)
                    .and_then(|s| analysis::solve(&s).map_err(|e| analysis_failure(path, e)));
                match solved {
                    Ok(sol) => {
                        let gap = if i == 0 { "" } else { "\n" };
                        write!(
                            stdout,
                            "{gap}{}",
                            summary::text(&sol, &path.display().to_string())
                        )
                        .context("writing to standard output")?;
                    }
                    Err(e) => {
                        stdout.flush().context("writing to standard output")?;
                        let code = e.report();
                        status = if status == 1 { 1 } else { code };
                    }
                }
            }
            match status {
                0 => Ok(()),
                code => Err(Failure::Reported(code)),
            }
        }
        Some(Command::Bench { scenario, repeat }) => {
            let s = load(&scenario)?;
            let repeat = repeat as usize;
            let mut ms = Vec::with_capacity(repeat);
            let mut stages: Vec<Vec<f64>> =
                vec![Vec::with_capacity(repeat); analysis::STAGES.len()];
            // one warm-up run
            solve(&scenario, &s)?;
            for _ in 0..repeat {
                let t0 = std::time::Instant::now();
                let (sol, times) =
                    analysis::solve_timed(&s).map_err(|e| analysis_failure(&scenario, e))?;
                ms.push(t0.elapsed().as_secs_f64() * 1e3);
                std::hint::black_box(sol);
                for (v, x) in stages.iter_mut().zip(times) {
                    v.push(x * 1e3);
                }
            }
            let median_of = |v: &mut Vec<f64>| {
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            };
            // what dominates: the median of each stage (they need not sum to the
            // median of the whole)
            for (name, v) in analysis::STAGES.iter().zip(&mut stages) {
                println!("stage {name:<18} median={:.4} ms", median_of(v));
            }
            let median = median_of(&mut ms);
            println!(
                "recompute_ms median={median:.4} min={:.4} max={:.4} samples={}",
                ms[0],
                ms[ms.len() - 1],
                s.time.samples
            );
            Ok(())
        }
        None => {
            let opts = vtol_transition::app::Options {
                frames: cli.frames.or(cli.screenshot.as_ref().map(|_| 10)),
                screenshot: cli.screenshot,
            };
            vtol_transition::app::run(cli.scenario.as_deref(), opts).map_err(|e| match e {
                vtol_transition::app::AppError::BadScenario(m) => Failure::BadInput(m),
                other => Failure::Other(other.into()),
            })
        }
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), Failure> {
    let bad = || {
        Failure::BadInput(format!(
            "--size {s}: expected WxH, e.g. 1600x1000 (each 16 … 8192)"
        ))
    };
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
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
        Err(f) => ExitCode::from(f.report()),
    }
}
