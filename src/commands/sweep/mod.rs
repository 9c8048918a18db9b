//! `pa-graph sweep SWEEP.yaml`: many scenarios (a diagram, `--set` overrides, a duration),
//! run in parallel on every core (rayon), each recorded to `<out>/<scenario>.mcap`, measured
//! online by the paper's criteria ([`probe`]), tabulated to `<out>/<name>.csv` and `.jsonl`
//! ([`table`]); the diagram's own `metrics:`/`checks:` (the engine's, `Simulation::metrics`)
//! join the row as `diagram.<name>` columns (its `checks:` are the shipped experiment's, not
//! the scenarios' criteria). `--shard K/N` runs every N-th scenario from the K-th (the table is then
//! `<name>.shard-K-of-N`), and `pa-graph sweep merge` joins shards' tables into the whole one.

pub mod probe;
pub mod spec;
pub mod table;

use indicatif::{ProgressBar, ProgressStyle};
use pa_graph_engine::Simulation;
use probe::{PaperProbe, Probe};
use rayon::prelude::*;
use spec::Scenario;
use std::path::{Path, PathBuf};
use std::time::Instant;
use table::Row;

/// Options of a sweep run.
pub struct Options {
    /// Output folder (default `out/sweeps/<name>`).
    pub out: Option<PathBuf>,
    /// `K/N`.
    pub shard: Option<String>,
    /// Worker threads (default: every core).
    pub jobs: Option<usize>,
    /// Run only the scenarios whose name matches one of these comma-separated patterns
    /// (`*` matches any text: `turn_*`, `*_seed2`).
    pub filter: Option<String>,
    /// Print the table as JSON lines instead of the report.
    pub json: bool,
    /// Overrides added to every scenario's (after them), to try a change over the envelope.
    pub set: Vec<String>,
}

/// Runs the sweep `file`; fails (exit status 1) if a scenario fails.
pub fn sweep(file: &Path, o: &Options) -> Result<(), String> {
    let sw = spec::load(file)?;
    let total = sw.scenarios.len();
    let mut scenarios = sw.scenarios;
    let mut base_name = sw.name.clone();
    if let Some(s) = &o.shard {
        let (k, n) = spec::parse_shard(s)?;
        scenarios = spec::shard(scenarios, k, n);
        base_name = format!("{}.shard-{k}-of-{n}", sw.name);
    }
    if let Some(f) = &o.filter {
        let terms: Vec<&str> = f.split(',').map(str::trim).filter(|t| !t.is_empty()).collect();
        scenarios.retain(|s| terms.iter().any(|t| matches(t, &s.name)));
        if scenarios.is_empty() {
            return Err(format!("error: no scenario of {} matches --filter {f}", file.display()));
        }
    }
    let out = o.out.clone().unwrap_or_else(|| Path::new("out/sweeps").join(&sw.name));
    std::fs::create_dir_all(&out).map_err(|e| format!("error: cannot create {}: {e}", out.display()))?;
    // Load every diagram first: a bad scenario is reported before anything runs.
    let mut loaded = Vec::with_capacity(scenarios.len());
    for s in &mut scenarios {
        s.set.extend(o.set.iter().cloned());
    }
    for s in &scenarios {
        let d = super::load(&s.diagram, &s.set).map_err(|e| format!("scenario {}: {e}", s.name))?;
        loaded.push(d);
    }
    let threads = o.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("error: cannot start {threads} threads: {e}"))?;
    let ticks: u64 = scenarios.iter().map(|s| (s.duration * 1000.0) as u64).sum();
    let bar = ProgressBar::new(ticks.max(1));
    bar.set_style(
        ProgressStyle::with_template("{spinner} sweep {msg} [{bar:40}] {percent:>3}% eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message(format!("{} scenarios on {threads} threads", scenarios.len()));
    let start = Instant::now();
    let jobs: Vec<(Scenario, pa_graph_engine::Diagram)> = scenarios.into_iter().zip(loaded).collect();
    let rows: Vec<Result<Row, String>> =
        pool.install(|| jobs.into_par_iter().map(|(s, d)| run_one(&s, d, total, &out, &bar)).collect());
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let rows = rows.into_iter().collect::<Result<Vec<_>, _>>()?;
    let base = out.join(&base_name);
    table::write(&base, &rows)?;
    if o.json {
        out!("{}", table::jsonl(&rows));
    } else {
        out!("{}", table::report(&rows));
    }
    let failed = rows.iter().filter(|r| !r.pass).count();
    errln!("{} scenarios in {wall:.1} s wall on {threads} threads; table {}.csv / .jsonl", rows.len(), base.display());
    if failed > 0 {
        return Err(format!("{failed} of {} scenarios failed", rows.len()));
    }
    Ok(())
}

/// Whether `name` matches `pattern`, where `*` stands for any text.
fn matches(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !name.starts_with(first) || !name[first.len()..].ends_with(last) {
        return false;
    }
    let mut rest = &name[first.len()..name.len() - last.len()];
    for p in &parts[1..parts.len() - 1] {
        match rest.find(p) {
            Some(i) => rest = &rest[i + p.len()..],
            None => return false,
        }
    }
    true
}

/// Runs one scenario into its recording, measuring it online.
fn run_one(s: &Scenario, d: pa_graph_engine::Diagram, of: usize, out: &Path, bar: &ProgressBar) -> Result<Row, String> {
    // e.g. an `mcap_source` whose file does not hold the scenario's times
    pa_graph_engine::diagram::check_times(&d, s.duration).map_err(|e| format!("scenario {}: {e}", s.name))?;
    let mut sim = Simulation::new(d);
    sim.set_duration(s.duration);
    let path = out.join(format!("{}.mcap", s.name));
    sim.record_to(&path).map_err(|e| format!("scenario {}: {e}", s.name))?;
    let mut probe = PaperProbe::new(&sim, s.period, s.period2).map_err(|e| format!("scenario {}: {e}", s.name))?;
    let mut error = None;
    let mut since = 0u64;
    while !sim.done() {
        if let Err(e) = sim.step() {
            error = Some(e.to_string());
            break;
        }
        probe.observe(&sim);
        since += 1;
        if since == 1000 {
            bar.inc(since);
            since = 0;
        }
    }
    bar.inc(since);
    sim.finish().map_err(|e| format!("scenario {}: {e}", s.name))?;
    let mut row = Row::new(s, of, &probe.metrics(), error, sim.time());
    row.add_engine(&sim.metrics());
    Ok(row)
}

/// `pa-graph sweep merge`: joins shards' `.jsonl` tables into `<out>.csv` and `.jsonl`.
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<(), String> {
    let rows = table::merge(parts.iter().map(|p| table::read(p)).collect::<Result<Vec<_>, _>>()?)?;
    let base = match out.extension().and_then(|e| e.to_str()) {
        Some("jsonl" | "csv") => out.with_extension(""),
        _ => out.to_path_buf(),
    };
    table::write(&base, &rows)?;
    out!("{}", table::report(&rows));
    errln!("{} scenarios merged into {}.csv / .jsonl", rows.len(), base.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn filter_patterns() {
        use super::matches;
        assert!(matches("turn_x2", "turn_x2") && !matches("turn_x", "turn_x2"));
        assert!(matches("turn_*", "turn_x2") && matches("*_seed2", "noise_ft0.5_seed2"));
        assert!(matches("noise_*_seed*", "noise_ft0.5_seed2") && !matches("noise_*_seed3", "noise_ft0.5_seed2"));
        assert!(!matches("a*a", "a"));
    }
}
