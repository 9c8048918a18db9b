//! `pa-graph run FILE`: simulate, record, report the metrics and checks.

use indicatif::{ProgressBar, ProgressStyle};
use pa_graph::provenance::Config;
use pa_graph::report::Report;
use pa_graph_engine::diagram::{self, Section};
use pa_graph_engine::record::{Extras, RecordError, RecordStats};
use pa_graph_engine::Simulation;
use std::io::IsTerminal;
use std::path::Path;
use std::time::Instant;

/// The configuration to run: diagram `file` with `set` and `duration`, or the one recorded
/// in `from` (with `set` on top).
pub fn config(
    file: Option<&Path>,
    from: Option<&Path>,
    set: &[String],
    duration: Option<f64>,
) -> Result<Config, String> {
    match (file, from) {
        (_, Some(rec)) => Config::from_recording(rec, set),
        (Some(file), None) => Config::from_file(file, set, duration),
        (None, None) => Err("error: give a diagram file or --from RUN.mcap".into()),
    }
}

/// How `run` paces and serves the simulation.
#[derive(Clone, Debug, Default)]
pub struct Serve {
    /// Pace ticks to the wall clock (`--realtime`).
    pub realtime: bool,
    /// Serve the channels over the Foxglove WebSocket protocol on this address (`--live`).
    pub live: Option<String>,
}

/// Runs the configuration with the `--metric` and `--check` options `added`, records it to
/// `out/<name>.mcap` with its provenance, prints its metrics and checks; returns whether
/// every check passed.
pub fn run(
    config: &Config,
    out: &Path,
    added: (&[String], &[String]),
    json: bool,
    serve: &Serve,
) -> Result<bool, String> {
    let mut d = config.load(crate::registry()).map_err(|e| super::show(&e, json))?;
    super::check_plots(&config.text, &config.file, &d)?;
    for (texts, origin, section) in [(added.0, "--metric", Section::Metrics), (added.1, "--check", Section::Checks)] {
        for text in texts {
            diagram::add_section(&mut d, &format!("{origin} {text}"), text, section)
                .map_err(|e| super::show(&e, json))?;
        }
    }
    let duration = config.duration;
    let mut extras =
        Extras { metadata: vec![config.metadata(&d)], attachments: Config::attachments(&d), ..Extras::default() };
    pa_graph::foxglove::add(&config.text, &mut d, &config.folder, &mut extras)?;
    std::fs::create_dir_all(out)
        .map_err(|e| format!("error: cannot create the output folder {}: {e}", out.display()))?;
    let path = out.join(format!("{}.mcap", d.name));
    let mut sim = Simulation::new(d);
    if let Some(s) = duration {
        if !(s.is_finite() && s > 0.0) {
            return Err(format!("error: --duration must be a finite number of seconds > 0, got {s:?}"));
        }
        pa_graph_engine::limits::ticks(s, sim.diagram().rate_hz).map_err(|e| format!("error: --duration: {e}"))?;
        // e.g. an `mcap_source` whose file does not hold the longer run's times
        diagram::check_times(sim.diagram(), s)
            .map_err(|e| super::show(&e.help(format!("the run's length is `--duration {s}`")), json))?;
        sim.set_duration(s);
    }
    let _server = match &serve.live {
        Some(addr) => Some(super::live::serve(addr, &mut extras)?),
        None => None,
    };
    // Installed before the file is created: once it exists, a SIGINT finalises it.
    let interrupt = crate::interrupt::Interrupt::install()
        .map_err(|e| format!("error: cannot install the SIGINT/SIGTERM handlers: {e}"))?;
    sim.record_to_with(&path, extras).map_err(|e| format!("error: {e}"))?;
    let bar = progress(&sim);
    let mut pacer = serve.realtime.then(|| super::realtime::Pacer::new(1.0 / sim.diagram().rate_hz, sim.ticks_total()));
    let chunk = if pacer.is_some() { 1 } else { (sim.diagram().rate_hz / 10.0).ceil().max(1.0) as u64 };
    let start = Instant::now();
    let mut stopped_by = None;
    let result = loop {
        if sim.done() || sim.recording_failed() {
            break Ok(());
        }
        if let Some(sig) = interrupt.received() {
            stopped_by = Some(sig);
            break Ok(());
        }
        if let Some(p) = &mut pacer {
            p.wait(sim.tick_index());
        }
        if let Err(e) = sim.run_ticks(chunk) {
            break Err(e);
        }
        if let Some(b) = &bar {
            b.set_position(sim.tick_index());
        }
    };
    let wall = start.elapsed().as_secs_f64();
    if let Some(p) = &pacer {
        eprintln!("{}", p.report());
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    // tick / rate, not tick * dt: 26400 ticks at 1 kHz read 26.4 s, not 26.400000000000002 s
    let t_stop = sim.tick_index() as f64 / sim.diagram().rate_hz;
    let stopped_at = format!("t = {t_stop} s (tick {} of {})", sim.tick_index(), sim.ticks_total());
    let stats = sim.finish().map_err(|e| {
        let help = if matches!(e, RecordError::WriteSealed { .. }) {
            String::new()
        } else {
            format!(
                "\n  help: if the file is incomplete, `pa-graph recover {} FIXED.mcap` rebuilds it from its \
                 complete chunks (all but the last simulated second)",
                path.display()
            )
        };
        format!("error: {e}\n  the run stopped at {stopped_at}{help}")
    })?;
    let stats = stats.unwrap_or(RecordStats { messages: 0, bytes: 0, stalls: 0 });
    if let Some(sig) = stopped_by {
        errln!(
            "interrupted by {} at {stopped_at}: the recording up to then is complete in {} ({} messages)",
            crate::interrupt::name(sig),
            path.display(),
            stats.messages
        );
        std::process::exit(128 + sig);
    }
    if let Err(e) = result {
        return Err(format!(
            "error: run stopped at t = {} s: {e}\n  the recording up to then is in {}",
            e.t,
            path.display()
        ));
    }
    let report = Report::new(&sim, &path, wall, stats.messages, stats.stalls);
    if json {
        outln!("{}", report.to_json());
    } else {
        out!("{}", report.to_text());
    }
    Ok(report.passed())
}

fn progress(sim: &Simulation) -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(sim.ticks_total());
    let style =
        ProgressStyle::with_template("{spinner} {msg} [{bar:40}] {percent:>3}% sim {pos}/{len} ticks, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
    bar.set_style(style);
    bar.set_message(sim.diagram().name.clone());
    Some(bar)
}
