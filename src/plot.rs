//! SVG figures of a run, like the thesis's Figures 6.5, 6.8, 6.11 and 7.36: per joint, the target
//! and the actual angle over time.

use crate::offline::Trace;
use plotters::prelude::*;

/// One panel per active joint (at most `max_panels`, in id order), stacked, target solid and
/// actual dashed, degrees over seconds.
pub fn svg(trace: &Trace, names: &[String], title: &str, max_panels: usize) -> Result<String, String> {
    let joints: Vec<usize> = trace.active_joints().into_iter().take(max_panels.max(1)).collect();
    let panel_height = 180u32;
    let height = 40 + panel_height * joints.len().max(1) as u32;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (900, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root.titled(title, ("sans-serif", 22)).map_err(|e| e.to_string())?;
        let panels = root.split_evenly((joints.len().max(1), 1));
        let t_end = trace.time.last().copied().unwrap_or(1.0).max(crate::vm::CYCLE);
        for (panel, &j) in panels.iter().zip(&joints) {
            let series = |v: &Vec<Vec<f64>>| -> Vec<(f64, f64)> {
                trace.time.iter().zip(v).zip(&trace.active).filter(|(_, a)| a[j]).map(|((&t, v), _)| (t, v[j])).collect()
            };
            let target = series(&trace.target);
            let actual: Vec<(f64, f64)> = trace.time.iter().zip(&trace.actual).map(|(&t, v)| (t, v[j])).collect();
            let (lo, hi) = target.iter().chain(&actual).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &(_, v)| (lo.min(v), hi.max(v)));
            let pad = ((hi - lo) * 0.1).max(1.0);
            let mut chart = ChartBuilder::on(panel)
                .caption(&names[j], ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(48)
                .build_cartesian_2d(0f64..t_end, (lo - pad)..(hi + pad))
                .map_err(|e| e.to_string())?;
            chart.configure_mesh().x_desc("t (s)").y_desc("angle (°)").draw().map_err(|e| e.to_string())?;
            chart
                .draw_series(LineSeries::new(target, RED.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label("target")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(2)));
            chart
                .draw_series(DashedLineSeries::new(actual, 6, 4, BLUE.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label("actual")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.stroke_width(2)));
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(out)
}
