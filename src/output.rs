//! Results: `timeseries.csv` (t, then every state, output and discrete state), `summary.json`,
//! and SVG plots.

use crate::error::{Error, Result};
use crate::solver::Run;
use crate::system::System;
use plotters::prelude::*;
use std::io::Write;
use std::path::Path;

pub fn write_timeseries(dir: &Path, sys: &System, run: &Run) -> Result<()> {
    let path = dir.join("timeseries.csv");
    let f = std::fs::File::create(&path).map_err(|e| Error::io(&path, e))?;
    let mut w = std::io::BufWriter::new(f);
    let mut header = vec!["t".to_string()];
    let with_states = !run.states.is_empty();
    if with_states {
        header.extend(sys.states().names().iter().cloned());
    }
    header.extend(run.output_columns.iter().map(|&k| sys.outputs().name(k).to_string()));
    if with_states {
        header.extend(sys.discrete().names().iter().cloned());
    }
    let io = |e: std::io::Error| Error::io(&path, e);
    writeln!(w, "{}", header.join(",")).map_err(io)?;
    for (k, t) in run.times.iter().enumerate() {
        let mut line = format!("{t}");
        let states: &[f64] = if with_states { &run.states[k] } else { &[] };
        for v in states.iter().chain(&run.outputs[k]) {
            line.push(',');
            line.push_str(&format!("{v:.9e}"));
        }
        if with_states {
            for v in &run.discrete[k] {
                line.push(',');
                line.push_str(&format!("{v}"));
            }
        }
        writeln!(w, "{line}").map_err(io)?;
    }
    Ok(())
}

pub fn summary_json(sys: &System, run: &Run, scenario: &str) -> serde_json::Value {
    let last = run.outputs.last().cloned().unwrap_or_default();
    let finals: serde_json::Map<String, serde_json::Value> = run
        .output_columns
        .iter()
        .zip(&last)
        .map(|(&k, v)| (sys.outputs().name(k).to_string(), serde_json::json!(v)))
        .collect();
    serde_json::json!({
        "model": sys.name(),
        "scenario": scenario,
        "t_end_s": run.t_end,
        "stop_reason": run.stop_reason,
        "steps": run.stats.steps,
        "wall_time_s": run.wall_time_s,
        "real_time_factor": if run.wall_time_s > 0.0 { run.t_end / run.wall_time_s } else { f64::INFINITY },
        "n_states": sys.n_states(),
        "n_algebraic": sys.n_algebraic(),
        "jacobian_nonzeros": sys.jacobian_nonzeros(),
        "dae_unknowns": sys.n_unknowns(),
        "dae_jacobian_nonzeros": sys.patterns().dae_nonzeros(),
        "solver_settings": run.settings,
        "solver": run.stats,
        "final_outputs": finals,
    })
}

pub fn write_summary(dir: &Path, sys: &System, run: &Run, scenario: &str) -> Result<()> {
    let path = dir.join("summary.json");
    let s = serde_json::to_string_pretty(&summary_json(sys, run, scenario)).expect("json");
    std::fs::write(&path, s).map_err(|e| Error::io(&path, e))
}

/// A line plot of several series against time, as SVG.
pub fn plot(path: &Path, title: &str, y_label: &str, t: &[f64], series: &[(String, Vec<f64>)]) -> Result<()> {
    plot_with_references(path, title, y_label, t, series, &[])
}

/// As [`plot`], with dashed reference curves (a command's target, a tolerance band).
pub fn plot_with_references(
    path: &Path,
    title: &str,
    y_label: &str,
    t: &[f64],
    series: &[(String, Vec<f64>)],
    references: &[(String, Vec<f64>)],
) -> Result<()> {
    plot_xy(path, title, "t [s]", y_label, t, series, references)
}

/// Line plot of several series against `x` (time, or a position along the train).
pub fn plot_xy(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    t: &[f64],
    series: &[(String, Vec<f64>)],
    references: &[(String, Vec<f64>)],
) -> Result<()> {
    let root = SVGBackend::new(path, (900, 540)).into_drawing_area();
    let err = |e: String| Error::io(path, e);
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let t_min = t.first().copied().unwrap_or(0.0).min(0.0);
    let t_max = t.last().copied().unwrap_or(1.0).max(t_min + 1e-9);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, s) in series {
        for v in s {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    if !lo.is_finite() {
        lo = 0.0;
        hi = 1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(t_min..t_max, (lo - pad)..(hi + pad))
        .map_err(|e| err(e.to_string()))?;
    chart.configure_mesh().x_desc(x_label).y_desc(y_label).draw().map_err(|e| err(e.to_string()))?;
    for (i, (name, s)) in series.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(t.iter().copied().zip(s.iter().copied()), colour.stroke_width(2)))
            .map_err(|e| err(e.to_string()))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
    }
    for (i, (name, s)) in references.iter().enumerate() {
        let colour = if i == 0 { BLACK.mix(0.7) } else { BLACK.mix(0.35) };
        let points: Vec<(f64, f64)> = t.iter().copied().zip(s.iter().copied()).collect();
        let drawn = chart
            .draw_series(DashedLineSeries::new(points, 6, 4, colour.stroke_width(1)))
            .map_err(|e| err(e.to_string()))?;
        if !name.is_empty() {
            drawn
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(1)));
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// Default plots of a run: up to 12 pressure outputs in psig (`pressures.svg`); for a model with
/// car bodies, their velocities (`velocities.svg`) and the coupler forces (`coupler_forces.svg`).
/// With many vehicles the series are spread evenly along the train.
pub fn plot_pressures(dir: &Path, sys: &System, run: &Run) -> Result<()> {
    let pick = |keep: &dyn Fn(usize) -> bool| -> Vec<usize> {
        let all: Vec<usize> = (0..run.output_columns.len()).filter(|&c| keep(run.output_columns[c])).collect();
        let step = all.len().div_ceil(12).max(1);
        all.into_iter().step_by(step).collect()
    };
    let series_of = |cols: &[usize], scale: &dyn Fn(f64) -> f64| -> Vec<(String, Vec<f64>)> {
        cols.iter()
            .map(|&c| {
                (
                    sys.outputs().name(run.output_columns[c]).to_string(),
                    run.outputs.iter().map(|o| scale(o[c])).collect(),
                )
            })
            .collect()
    };
    let pressures = {
        // The first 12, as before: a car's own pressures stay together.
        let all: Vec<usize> = (0..run.output_columns.len())
            .filter(|&c| sys.outputs().unit(run.output_columns[c]) == "Pa")
            .take(12)
            .collect();
        series_of(&all, &crate::units::pa_to_psig)
    };
    if !pressures.is_empty() {
        plot(
            &dir.join("pressures.svg"),
            &format!("{}: pressures", sys.name()),
            "pressure [psig]",
            &run.times,
            &pressures,
        )?;
    }
    let velocities =
        series_of(&pick(&|k| sys.outputs().name(k).ends_with(".v") && sys.outputs().unit(k) == "m/s"), &|v| v);
    if !velocities.is_empty() {
        plot(
            &dir.join("velocities.svg"),
            &format!("{}: velocities", sys.name()),
            "velocity [m/s]",
            &run.times,
            &velocities,
        )?;
    }
    let forces = series_of(&pick(&|k| sys.outputs().name(k).ends_with("front_gear.force")), &|f| f / 1000.0);
    if !forces.is_empty() {
        plot(
            &dir.join("coupler_forces.svg"),
            &format!("{}: coupler forces (tension > 0)", sys.name()),
            "force [kN]",
            &run.times,
            &forces,
        )?;
    }
    Ok(())
}
