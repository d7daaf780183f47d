//! report.html of a `marths run`: one self-contained page (html.rs) with the J1..J10 table of
//! every trial and the mean, the seed study's reported values beside them where it reported
//! one (seed_study.rs), the frequency-domain tracking indicator of every trial and actuator
//! with J1 beside its delay at the dominant frequency, the tracker's accuracy (beside the
//! compared tracker's with --compare-tracker), the event stream's counts and rates with
//! plant.tracker = events, the real-time pacing, the plots (embedded PNG), the command line,
//! the FMUs (GUID, version, generation tool, file) and the machine (machine.rs).

use std::path::Path;

pub use crate::components::{sha256, Component};
use crate::html::{self, escape, number};
use crate::plots::{Figure, Kind};
use crate::run_report::Report;
use crate::seed_study;
use crate::table::ROWS;

/// Everything the page shows.
pub struct Context<'a> {
    pub report: &'a Report,
    /// The plots, or why there are none.
    pub figures: Result<Vec<Figure>, String>,
    pub command: Vec<String>,
    pub system_file: String,
    pub components: Vec<Component>,
    /// Why a run with plant.tracker = events has no event figures (crate::event_stream).
    pub events_note: Option<String>,
    /// Sampling rate of the indices [Hz].
    pub fs: f64,
}

/// A command line as one string, arguments with spaces or quotes in single quotes.
fn command_text(args: &[String]) -> String {
    args.iter()
        .map(|a| {
            if a.is_empty() || a.contains([' ', '\'', '"', '$', '\\']) {
                format!("'{}'", a.replace('\'', "'\\''"))
            } else {
                a.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The run's resolved settings, first on the page.
fn settings_section(r: &Report) -> String {
    let rows: Vec<Vec<String>> = r
        .settings
        .rows()
        .into_iter()
        .map(|(k, v)| vec![k.to_string(), v])
        .collect();
    let controller = r
        .components
        .iter()
        .find(|c| c.name == crate::vmarths::instance::CONTROLLER);
    let fmu = controller.map_or(String::new(), |c| {
        format!(
            "<p id=\"controller\">Controller: {} ({}, FMI {}, GUID {}).</p>\n",
            escape(&c.source),
            escape(&c.model),
            escape(&c.fmi_version),
            escape(&c.guid)
        )
    });
    format!(
        "<h2>Settings</h2>\n{}{fmu}",
        html::table(&["setting".into(), "value".into()], &rows, false)
    )
}

fn indices_section(r: &Report) -> String {
    let mut header = vec!["index".to_string()];
    header.extend(r.trials.iter().map(|t| format!("trial {}", t.trial)));
    header.extend(["mean".to_string(), "seed study".to_string()]);
    let mut rows = Vec::new();
    for (k, (name, unit, entries)) in ROWS.iter().enumerate() {
        for (j, e) in entries.iter().enumerate() {
            let mut row = vec![format!("{name} {e} [{unit}]")];
            let cell = |l: &Vec<f64>| number(l.get(j).copied().unwrap_or(f64::NAN), 3);
            row.extend(r.trials.iter().map(|t| cell(t.indices.lists()[k])));
            row.push(cell(r.mean.lists()[k]));
            row.push(seed_study::index(k + 1, j).unwrap_or("").to_string());
            rows.push(row);
        }
    }
    format!(
        "<h2>Evaluation indices</h2>\n<p class=\"note\">mean: over the uncertain trials (trial &gt; 0), or the nominal one when it is the only trial. Seed study: the values the seed study reported (with its virtual-realistic plant and camera), where it reported one.</p>\n{}",
        html::table(&header, &rows, false)
    )
}

fn frequency_section(r: &Report) -> String {
    let header: Vec<String> = [
        "trial",
        "actuator",
        "dominant [Hz]",
        "amplitude ratio",
        "phase [deg]",
        "delay at dominant [ms]",
        "J1 [ms]",
        "FEI amplitude",
        "FEI delay [ms]",
        "f_eq [Hz]",
        "band [Hz]",
        "delay across band [ms]",
        "segments",
    ]
    .map(String::from)
    .to_vec();
    let mut rows = Vec::new();
    for t in &r.trials {
        for (a, i) in t.frequency.iter().enumerate() {
            rows.push(vec![
                t.trial.to_string(),
                (a + 1).to_string(),
                number(i.dominant_hz, 2),
                number(i.amplitude, 4),
                number(i.phase_deg, 2),
                number(i.delay_ms, 2),
                number(t.indices.J1.get(a).copied().unwrap_or(f64::NAN), 2),
                number(i.fei_amplitude, 4),
                number(i.fei_delay_ms, 2),
                number(i.equivalent_hz, 2),
                format!("{} - {}", number(i.band_hz[0], 2), number(i.band_hz[1], 2)),
                format!(
                    "{} - {}",
                    number(i.band_delay_ms[0], 2),
                    number(i.band_delay_ms[1], 2)
                ),
                format!("{} x {}", i.segments, i.segment_samples),
            ]);
        }
    }
    let mut s = String::from("<h2>Frequency-domain tracking</h2>\n<p class=\"note\">H1 = Pxy / Pxx of measured over target stroke (Welch: Hann, half overlap); delay = -phase / (2 pi f), positive when the measurement lags. FEI: the frequency evaluation index, H1 weighted by the target's power over the band, at the power-weighted frequency f_eq. J1 is the time-domain delay (cross-correlation peak) of the same signals.</p>\n");
    if let Some(t) = r.trials.first() {
        let beside: Vec<String> = t
            .frequency
            .iter()
            .enumerate()
            .map(|(a, i)| {
                format!(
                    "actuator {}: J1 = {} ms, frequency-domain delay at {} Hz = {} ms",
                    a + 1,
                    number(t.indices.J1.get(a).copied().unwrap_or(f64::NAN), 2),
                    number(i.dominant_hz, 2),
                    number(i.delay_ms, 2)
                )
            })
            .collect();
        if !beside.is_empty() {
            s += &format!(
                "<p id=\"delay-beside-j1\">Trial {}: {}.</p>\n",
                t.trial,
                escape(&beside.join("; "))
            );
        }
    }
    s + &html::table(&header, &rows, false)
}

fn tracker_section(r: &Report) -> String {
    let Some(t) = &r.tracker else {
        return "<h2>Camera tracker</h2>\n<p>No camera in this run (the tracker is evaluated with the virtual plant and its camera on).</p>\n".into();
    };
    let compared = r.compared_tracker.as_ref();
    let mut header = vec![
        "tracker (nominal trial)".to_string(),
        "this run".to_string(),
    ];
    header.extend(compared.map(|c| format!("--compare-tracker {} (trial 0 again)", c.tracker)));
    header.push("seed study".into());
    let figures = |t: &crate::indices::Tracker| {
        [
            number(t.disp_rmse_mm, 4),
            number(t.disp_nrmse_pct, 3),
            number(t.rot_nrmse_pct, 3),
            t.delay_samples.map_or("-".into(), |d| d.to_string()),
        ]
    };
    let seed = [
        "",
        seed_study::TRACKER_DISP_NRMSE,
        seed_study::TRACKER_ROT_NRMSE,
        seed_study::TRACKER_DELAY,
    ];
    let (own, other) = (figures(t), compared.map(|c| figures(&c.indices)));
    let rows: Vec<Vec<String>> = [
        "displacement RMSE [mm]",
        "displacement NRMSE [%]",
        "rotation NRMSE [%]",
        "delay [samples]",
    ]
    .iter()
    .enumerate()
    .map(|(k, name)| {
        let mut row = vec![name.to_string(), own[k].clone()];
        row.extend(other.as_ref().map(|o| o[k].clone()));
        row.push(seed[k].to_string());
        row
    })
    .collect();
    let source = t.source.as_ref().map_or(String::new(), |s| {
        format!(
            "<p>Tracked by the FMU {}; its intrinsics: {}.</p>\n",
            html::escape(s),
            html::escape(t.calibration.as_deref().unwrap_or("not given"))
        )
    });
    format!(
        "<h2>Camera tracker</h2>\n{source}{}",
        html::table(&header, &rows, false)
    )
}

/// The nominal trial's event stream (plant.tracker = events), or why the page has no event
/// figures; nothing for a run with another tracker.
fn events_section(r: &Report, note: Option<&str>) -> String {
    if let Some(why) = note {
        return format!(
            "<h2>Event stream</h2>\n<p id=\"event-stream\">No event figures: {}</p>\n",
            escape(why)
        );
    }
    let Some(e) = &r.events else {
        return String::new();
    };
    let rows = vec![
        vec!["file (Prophesee EVT 3.0)".into(), e.file.clone()],
        vec!["sensor [px]".into(), format!("{} x {}", e.width, e.height)],
        vec!["ON / OFF events".into(), format!("{} / {}", e.on, e.off)],
        vec![
            "events per second: ON / OFF / both".into(),
            format!(
                "{} / {} / {}",
                number(e.on_per_s, 0),
                number(e.off_per_s, 0),
                number(e.per_s, 0)
            ),
        ],
    ];
    let compare = if r.compared_tracker.is_none() {
        "<p class=\"note\">The frame tracker's error beside the event tracker's: run again with --compare-tracker improved.</p>\n"
    } else {
        ""
    };
    format!(
        "<h2>Event stream</h2>\n<p class=\"note\">The nominal trial's events; their rate, their image at the peak of motion and the tracker's error are under Event camera below.</p>\n{}{compare}",
        html::table(&["what".into(), "value".into()], &rows, false).replacen(
            "<table>",
            "<table id=\"event-stream\">",
            1
        )
    )
}

fn timing_section(r: &Report) -> String {
    let mut rows = vec![
        vec!["wall time of the run [s]".into(), number(r.wall_s, 2)],
        vec![
            "real-time factor (simulated / stepping wall time)".into(),
            number(r.realtime_factor, 1),
        ],
    ];
    if r.deadlines.is_empty() {
        rows.push(vec![
            "deadlines".into(),
            "not paced (run without --realtime)".into(),
        ]);
    }
    let us = |p: &marths_host::deadline_report::Percentiles| {
        format!(
            "{} / {} / {} / {}",
            number(p.p50, 1),
            number(p.p99, 1),
            number(p.p99_9, 1),
            number(p.max, 1)
        )
    };
    for d in &r.deadlines {
        let k = d.trial;
        rows.push(vec![
            format!("trial {k}: period [us] / real-time factor target / achieved"),
            format!(
                "{} / {} / {}",
                number(d.period_us, 4),
                d.realtime_factor_target,
                number(d.realtime_factor, 4)
            ),
        ]);
        rows.push(vec![
            format!("trial {k}: missed deadlines / steps (longest run in a row)"),
            format!(
                "{} / {} ({:.4} %, longest run {})",
                d.missed,
                d.steps,
                100.0 * d.miss_fraction,
                d.longest_miss_run
            ),
        ]);
        rows.push(vec![
            format!("trial {k}: compute time per step p50 / p99 / p99.9 / max [us]"),
            us(&d.compute_us),
        ]);
        rows.push(vec![
            format!("trial {k}: release lateness p50 / p99 / p99.9 / max [us]"),
            us(&d.lateness_us),
        ]);
        if !d.first_misses.is_empty() {
            rows.push(vec![
                format!("trial {k}: first misses (step at t [s], late [us])"),
                d.first_misses
                    .iter()
                    .map(|m| format!("{} at {}, {}", m.step, m.time_s, number(m.late_us, 1)))
                    .collect::<Vec<_>>()
                    .join("; "),
            ]);
        }
        let g = &d.rights;
        rows.push(vec![
            format!("trial {k}: memory locked / SCHED_FIFO priority / CPU"),
            format!(
                "{} / {} / {}",
                if g.memory_locked { "yes" } else { "no" },
                g.fifo_priority.map_or("-".into(), |p| p.to_string()),
                g.cpu.map_or("-".into(), |c| c.to_string())
            ),
        ]);
        for n in &g.notes {
            rows.push(vec![format!("trial {k}: note"), n.clone()]);
        }
    }
    format!(
        "<h2>Timing and deadlines</h2>\n{}",
        html::table(&["what".into(), "value".into()], &rows, false)
    )
}

fn plots_section(figures: &Result<Vec<Figure>, String>) -> Result<String, String> {
    let figures = match figures {
        Ok(f) => f,
        Err(why) => {
            return Ok(format!(
                "<h2>Plots</h2>\n<p>No plots: {}</p>\n",
                escape(why)
            ))
        }
    };
    let mut s = String::new();
    for kind in Kind::ALL {
        let of: Vec<&Figure> = figures.iter().filter(|f| f.kind == kind).collect();
        if of.is_empty() {
            continue;
        }
        s += &format!("<h2>{}</h2>\n", escape(kind.heading()));
        for f in of {
            s += &html::png_figure(&f.path, &f.title)?;
        }
    }
    Ok(s)
}

fn provenance_section(c: &Context) -> String {
    let header = [
        "instance",
        "model",
        "FMI",
        "GUID / token",
        "version",
        "generation tool",
        "file",
        "SHA-256",
    ]
    .map(String::from);
    let rows: Vec<Vec<String>> = c
        .components
        .iter()
        .map(|x| {
            vec![
                x.name.clone(),
                x.model.clone(),
                x.fmi_version.clone(),
                x.guid.clone(),
                x.version.clone().unwrap_or_else(|| "-".into()),
                x.generation_tool.clone().unwrap_or_else(|| "-".into()),
                x.source.clone(),
                x.sha256.clone().unwrap_or_else(|| "-".into()),
            ]
        })
        .collect();
    let machine: Vec<Vec<String>> = crate::machine::describe()
        .into_iter()
        .map(|(k, v)| vec![k.to_string(), v])
        .collect();
    let sources: String = c
        .report
        .index_sources
        .iter()
        .map(|l| format!("<li>{}</li>", escape(l)))
        .collect();
    format!(
        "<h2>Run</h2>\n<pre id=\"command\">{}</pre>\n<p>System {}, sampled at {} Hz.</p>\n<h3>FMUs</h3>\n{}<h3>What the indices read</h3>\n<ul id=\"index-sources\">{sources}</ul>\n<h3>Machine</h3>\n{}",
        escape(&command_text(&c.command)),
        escape(&c.system_file),
        c.fs,
        html::table(&header, &rows, false),
        html::table(&["what".into(), "value".into()], &machine, false)
    )
}

/// The page.
pub fn html(c: &Context) -> Result<String, String> {
    let r = c.report;
    let mut body = settings_section(r);
    if r.trials.is_empty() {
        body += "<p>No J1..J10: the system lacks the benchmark's instances/columns (structure, controller, plant, reference).</p>\n";
    } else {
        if !r.flags.is_empty() {
            let items: String = r
                .flags
                .iter()
                .map(|(what, why)| format!("<li><b>{}</b>: {}</li>", escape(what), escape(why)))
                .collect();
            body += &format!(
                "<div id=\"flags\" class=\"warning\"><p>These indices mean little for this run:</p><ul>{items}</ul></div>\n"
            );
        }
        body += &indices_section(r);
        body += &frequency_section(r);
        body += &tracker_section(r);
    }
    body += &events_section(r, c.events_note.as_deref());
    body += &timing_section(r);
    body += &plots_section(&c.figures)?;
    body += &provenance_section(c);
    Ok(html::page("marths run report", &body))
}

/// Write the page to `path`.
pub fn write(path: &Path, c: &Context) -> Result<(), String> {
    std::fs::write(path, html(c)?).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frequency_response::Indicator;
    use crate::indices::Indices;
    use crate::run_report::TrialIndices;

    fn report() -> Report {
        let ind = Indices {
            J1: vec![14.6, 4.9],
            J2: vec![1.0, 2.0],
            ..Default::default()
        };
        let freq = Indicator {
            dominant_hz: 1.5,
            delay_ms: 12.25,
            band_hz: vec![0.25, 9.0],
            band_delay_ms: vec![3.0, 15.0],
            ..Indicator::none()
        };
        Report {
            settings: Default::default(),
            trials: vec![TrialIndices {
                trial: 0,
                indices: ind.clone(),
                frequency: vec![freq.clone(), Indicator::none()],
            }],
            mean: ind,
            tracker: None,
            wall_s: 1.0,
            realtime_factor: 10.0,
            deadlines: vec![],
            components: vec![],
            index_sources: vec![],
            flags: Default::default(),
            events: None,
            compared_tracker: None,
        }
    }

    #[test]
    fn the_page_has_the_table_the_seed_values_and_the_delay_beside_j1() {
        let rep = report();
        let c = Context {
            report: &rep,
            figures: Err("--no-plots".into()),
            command: vec!["marths".into(), "run".into(), "--set".into(), "a b".into()],
            system_file: "s.ssd".into(),
            components: vec![],
            events_note: None,
            fs: 1024.0,
        };
        let p = html(&c).unwrap();
        assert!(p.starts_with("<!DOCTYPE html>") && p.contains("<title>marths run report</title>"));
        assert!(
            p.contains("<td>J2 act1 [%]</td><td>1.000</td><td>1.000</td><td>42.6</td>"),
            "{p}"
        );
        assert!(
            p.contains("actuator 1: J1 = 14.60 ms, frequency-domain delay at 1.50 Hz = 12.25 ms")
        );
        assert!(p.contains("actuator 2: J1 = 4.90 ms, frequency-domain delay at - Hz = - ms"));
        assert!(p.contains("marths run --set &#39;a b&#39;"));
        assert!(p.contains("No plots: --no-plots"));
        assert!(!p.contains("http://") && !p.contains("https://"));
    }

    #[test]
    fn the_event_stream_and_a_compared_tracker_show_only_when_the_run_has_them() {
        let page = |rep: &Report, note: Option<&str>| {
            html(&Context {
                report: rep,
                figures: Ok(vec![]),
                command: vec![],
                system_file: "s.ssd".into(),
                components: vec![],
                events_note: note.map(String::from),
                fs: 1024.0,
            })
            .unwrap()
        };
        let tracker = |nrmse| crate::indices::Tracker {
            disp_rmse_mm: 0.5,
            disp_nrmse_pct: nrmse,
            rot_nrmse_pct: 2.0,
            delay_samples: Some(1),
            source: None,
            calibration: None,
        };
        let mut rep = report();
        rep.tracker = Some(tracker(9.0));
        let plain = page(&rep, None);
        assert!(!plain.contains("Event stream") && !plain.contains("--compare-tracker"));
        assert!(plain.contains("<td>displacement NRMSE [%]</td><td>9.000</td><td>1.24</td>"));
        rep.compared_tracker = Some(crate::tracker_comparison::ComparedTracker {
            tracker: "improved".into(),
            indices: tracker(0.01),
        });
        rep.events = Some(crate::event_stream::Summary {
            file: "out/events.raw".into(),
            width: 320,
            height: 240,
            on: 300,
            off: 100,
            on_per_s: 150.0,
            off_per_s: 50.0,
            per_s: 200.0,
        });
        let p = page(&rep, None);
        assert!(
            p.contains("<th>--compare-tracker improved (trial 0 again)</th>"),
            "{p}"
        );
        assert!(
            p.contains("<td>displacement NRMSE [%]</td><td>9.000</td><td>0.010</td><td>1.24</td>")
        );
        assert!(p.contains("<table id=\"event-stream\">"));
        assert!(p.contains("<td>events per second: ON / OFF / both</td><td>150 / 50 / 200</td>"));
        assert!(!p.contains("run again with --compare-tracker improved"));
        rep.compared_tracker = None;
        assert!(page(&rep, None).contains("run again with --compare-tracker improved"));
        let why = page(
            &rep,
            Some("plant.events_file = e.aedat4 is not an EVT 3.0 file"),
        );
        assert!(why.contains("No event figures: plant.events_file = e.aedat4"));
    }
}
