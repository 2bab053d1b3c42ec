//! SVG figures of a run, like the thesis's Figures 6.5, 6.8, 6.11 and 7.36: per joint, the target
//! and the actual angle over time.

use crate::eval::{Episode, Metric, Outcome};
use crate::offline::Trace;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A target that changes by less than this (°) over the run is a joint held still.
const STILL: f64 = 0.01;

/// Which joints get a panel: those named (`chosen`, by id), or else every joint whose target moves
/// during the run (every commanded joint if none moves). The rest of the commanded (or moving)
/// joints are left out, and the figure says how many and which.
pub struct Panels {
    pub shown: Vec<usize>,
    pub left_out: Vec<usize>,
    /// Why `left_out` are not drawn, for the figure's note.
    pub why: &'static str,
}

impl Panels {
    pub fn choose(trace: &Trace, chosen: Option<&[usize]>) -> Panels {
        let commanded = trace.active_joints();
        let moving: Vec<usize> = commanded.iter().copied().filter(|&j| moves(trace, j)).collect();
        match chosen {
            Some(chosen) => {
                let mut shown = chosen.to_vec();
                shown.sort_unstable();
                shown.dedup();
                let left_out = moving.into_iter().filter(|j| !shown.contains(j)).collect();
                Panels { shown, left_out, why: "moving, not named by --joints" }
            }
            None if moving.is_empty() => Panels { shown: commanded, left_out: Vec::new(), why: "" },
            None => {
                let left_out = commanded.into_iter().filter(|j| !moving.contains(j)).collect();
                Panels { shown: moving, left_out, why: "commanded but held still" }
            }
        }
    }
}

/// Why a figure could not be drawn: the drawing library's message.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PlotError(pub String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> PlotError {
        PlotError(e.to_string())
    }
}

/// Whether joint `j`'s target changes over the cycles it is active.
pub fn moves(trace: &Trace, j: usize) -> bool {
    let (lo, hi) =
        trace.target.iter().zip(&trace.active).filter(|(_, a)| a[j]).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (t, _)| (lo.min(t[j]), hi.max(t[j])));
    hi - lo > STILL
}

/// One panel per joint of `panels`, in id order, in one column (two beyond six panels, three
/// beyond sixteen); target solid red, `actual` dashed blue, degrees over seconds. The units are
/// said once in the header, so that no text is rotated or squeezed under the tick labels. The legend and
/// the note on joints left out sit in the header above the panels, clear of every curve.
pub fn svg(trace: &Trace, names: &[String], title: &str, panels: &Panels, actual: &str) -> Result<String, PlotError> {
    let joints = &panels.shown;
    let n = joints.len().max(1);
    let cols = match n {
        0..=6 => 1,
        7..=16 => 2,
        _ => 3,
    };
    let rows = n.div_ceil(cols);
    let note = note_lines(panels, names);
    let (width, panel_height) = (1000u32, 200u32);
    let header = 62 + 18 * note.len() as u32;
    let height = header + panel_height * rows as u32;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let (head, body) = root.split_vertically(header);
        let text = header_text;
        legend_header(&head, title, "target", (actual, 130), ("angle (°) over time (s)", 360))?;
        for (k, line) in note.iter().enumerate() {
            head.draw(&text(line, 12, 68 + 18 * k as i32, 14.0, RGBColor(140, 0, 0)))?;
        }
        let areas = body.split_evenly((rows, cols));
        let t_end = trace.time.last().copied().unwrap_or(1.0).max(crate::vm::CYCLE);
        for (panel, &j) in areas.iter().zip(joints) {
            let target: Vec<(f64, f64)> = trace.time.iter().zip(&trace.target).zip(&trace.active).filter(|(_, a)| a[j]).map(|((&t, v), _)| (t, v[j])).collect();
            let measured: Vec<(f64, f64)> = trace.time.iter().zip(&trace.actual).map(|(&t, v)| (t, v[j])).collect();
            let (lo, hi) = target
                .iter()
                .chain(&measured)
                .filter(|(_, v)| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &(_, v)| (lo.min(v), hi.max(v)));
            let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (-1.0, 1.0) };
            let pad = ((hi - lo) * 0.1).max(1.0);
            let mut chart = ChartBuilder::on(panel)
                .caption(&names[j], ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(52)
                .build_cartesian_2d(0f64..t_end, (lo - pad)..(hi + pad))?;
            chart.configure_mesh().bold_line_style(RGBColor(215, 215, 215)).light_line_style(RGBColor(245, 245, 245)).draw()?;
            chart.draw_series(LineSeries::new(target, RED.stroke_width(2)))?;
            chart.draw_series(DashedLineSeries::new(measured, 6, 4, BLUE.stroke_width(2)))?;
        }
        root.present()?;
    }
    Ok(out)
}

/// The figure's note on the panels left out: how many, why, and their names, in lines that fit
/// the figure's width.
fn note_lines(panels: &Panels, names: &[String]) -> Vec<String> {
    if panels.left_out.is_empty() {
        return Vec::new();
    }
    let n = panels.left_out.len();
    let mut lines = vec![format!("{n} panel{} left out ({}):", if n == 1 { "" } else { "s" }, panels.why)];
    for (k, &j) in panels.left_out.iter().enumerate() {
        let name = format!("{}{}", names[j], if k + 1 < n { "," } else { "" });
        let last = lines.last_mut().expect("a first line");
        if last.chars().count() + 1 + name.len() > 120 {
            lines.push(name);
        } else {
            last.push(' ');
            last.push_str(&name);
        }
    }
    lines
}

/// The figure of `mdlc eval`, one panel per measure the thesis draws, every run a line: the
/// path in the ground plane (Figure 7.21: the centre of mass where known, else the torso), and
/// over time the forward velocity for walks (7.22, over a 1 s window), the lateral velocity for
/// side walks, the heading for turns, the ball's distance from its start for kicks (7.61), the
/// torso height for catches and get-ups.
pub fn eval_svg(metric: Metric, runs: &[(&Episode, &Outcome)], title: &str) -> Result<String, PlotError> {
    let (width, height) = (1000u32, 860u32);
    let colors = [RGBColor(200, 30, 30), RGBColor(30, 80, 200), RGBColor(20, 140, 60), RGBColor(180, 110, 0), RGBColor(120, 40, 160)];
    let paths: Vec<Vec<(f64, f64)>> =
        runs.iter().map(|(e, _)| e.samples.iter().filter_map(|s| s.com.or(s.torso.map(|p| p.pos))).map(|p| (p[0], p[1])).collect()).collect();
    let uses_com = runs.iter().any(|(e, _)| e.samples.iter().any(|s| s.com.is_some()));
    let (over_time, y_label): (Vec<Vec<(f64, f64)>>, &str) = match metric {
        Metric::Walk | Metric::Side => (
            runs.iter().map(|(e, _)| windowed_velocity(e, metric == Metric::Side)).collect(),
            if metric == Metric::Walk { "forward velocity (m/s, 1 s window)" } else { "lateral velocity (m/s, 1 s window)" },
        ),
        Metric::Turn => (
            runs.iter()
                .map(|(e, _)| {
                    let mut turned = 0.0;
                    let mut last: Option<f64> = None;
                    e.samples
                        .iter()
                        .filter_map(|s| s.torso.map(|p| (s.pose_time(), crate::metrics::heading(p.quat, e.forward))))
                        .map(|(t, h)| {
                            if let Some(l) = last {
                                turned += crate::metrics::wrapped(h - l);
                            }
                            last = Some(h);
                            (t, turned.to_degrees())
                        })
                        .collect()
                })
                .collect(),
            "heading turned (°)",
        ),
        Metric::Fitness => (
            runs.iter()
                .map(|(e, _)| {
                    e.samples
                        .iter()
                        .filter(|s| s.t >= e.main_start)
                        .filter_map(|s| Some((s.t, s.ball?, s.torso?)))
                        .map(|(t, b, p)| (t, (b[0] - p.pos[0]).hypot(b[1] - p.pos[1])))
                        .collect()
                })
                .collect(),
            "distance from the torso to the ball (m)",
        ),
        Metric::Kick => (
            runs.iter()
                .map(|(e, _)| {
                    let first = e.samples.iter().filter(|s| s.t >= e.main_start).find_map(|s| s.ball);
                    e.samples.iter().filter_map(|s| Some((s.t, s.ball?, first?))).map(|(t, b, b0)| (t, (b[0] - b0[0]).hypot(b[1] - b0[1]))).collect()
                })
                .collect(),
            "ball distance from its start (m)",
        ),
        Metric::Catch | Metric::Getup => {
            (runs.iter().map(|(e, _)| e.samples.iter().filter_map(|s| s.torso.map(|p| (s.pose_time(), p.pos[2]))).collect()).collect(), "torso height (m)")
        }
    };
    let bounds = |series: &[Vec<(f64, f64)>]| {
        let pts = series.iter().flatten().filter(|(a, b)| a.is_finite() && b.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for &(x, y) in pts {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        if !x0.is_finite() {
            return (0.0, 1.0, 0.0, 1.0);
        }
        let pad = |lo: f64, hi: f64| ((hi - lo) * 0.05).max(0.05);
        (x0 - pad(x0, x1), x1 + pad(x0, x1), y0 - pad(y0, y1), y1 + pad(y0, y1))
    };
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let (head, body) = root.split_vertically(44);
        let left = Pos::new(HPos::Left, VPos::Center);
        head.draw(&Text::new(title.to_string(), (12, 22), ("sans-serif", 20.0).into_font().color(&BLACK).pos(left)))?;
        let (top, bottom) = body.split_vertically(430);
        let xy = if uses_com { "centre of mass in the ground plane (m)" } else { "torso in the ground plane (m)" };
        for (area, series, caption, square) in [(&top, &paths, xy, true), (&bottom, &over_time, y_label, false)] {
            let (x0, x1, y0, y1) = bounds(series);
            let (x0, x1, y0, y1) = if square {
                // Equal scales on both axes, as a map.
                let (cx, cy, r) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0, ((x1 - x0).max(y1 - y0) / 2.0).max(0.1));
                (cx - r * 2.2, cx + r * 2.2, cy - r, cy + r)
            } else {
                (x0, x1, y0, y1)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 16))
                .margin(10)
                .margin_top(16)
                .x_label_area_size(44)
                .y_label_area_size(56)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .x_desc(if square { "x (m)" } else { "time (s)" })
                .bold_line_style(RGBColor(215, 215, 215))
                .light_line_style(RGBColor(245, 245, 245))
                .draw()?;
            for (k, s) in series.iter().enumerate() {
                let c = colors[k % colors.len()];
                chart.draw_series(LineSeries::new(s.iter().copied(), c.stroke_width(2)))?;
            }
        }
        root.present()?;
    }
    Ok(out)
}

/// The forward (or lateral) velocity over the last second, in the heading at its start.
fn windowed_velocity(e: &Episode, lateral: bool) -> Vec<(f64, f64)> {
    let posed: Vec<(f64, crate::eval::Pose)> = e.samples.iter().filter_map(|s| s.torso.map(|p| (s.pose_time(), p))).collect();
    let mut out = Vec::new();
    let mut j = 0;
    for &(t, p) in &posed {
        while posed[j].0 < t - 1.0 {
            j += 1;
        }
        let (t0, p0) = posed[j];
        if t - t0 < 0.5 {
            continue;
        }
        let (s, c) = crate::metrics::heading(p0.quat, e.forward).sin_cos();
        let (dx, dy) = (p.pos[0] - p0.pos[0], p.pos[1] - p0.pos[1]);
        let v = if lateral { -s * dx + c * dy } else { c * dx + s * dy };
        out.push((t, v / (t - t0)));
    }
    out
}

/// Header texts are anchored at their vertical centre, which every SVG renderer places alike.
pub(crate) fn header_text(s: &str, x: i32, y: i32, size: f64, color: RGBColor) -> Text<'static, (i32, i32), String> {
    Text::new(s.to_string(), (x, y), ("sans-serif", size).into_font().color(&color).pos(Pos::new(HPos::Left, VPos::Center)))
}

/// A figure's header: its title, then the legend of a solid red line labelled `solid` and a
/// dashed blue one labelled `dashed.0` whose sample starts at x = `dashed.1`, then a grey `note`
/// at x = `note.1`.
pub(crate) fn legend_header<DB: DrawingBackend>(
    head: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    solid: &str,
    dashed: (&str, i32),
    note: (&str, i32),
) -> Result<(), PlotError> {
    head.draw(&header_text(title, 12, 18, 22.0, BLACK))?;
    let y = 46;
    head.draw(&PathElement::new(vec![(14, y), (44, y)], RED.stroke_width(2)))?;
    head.draw(&header_text(solid, 50, y, 15.0, BLACK))?;
    for k in 0..3 {
        let x = dashed.1 + k * 11;
        head.draw(&PathElement::new(vec![(x, y), (x + 6, y)], BLUE.stroke_width(2)))?;
    }
    head.draw(&header_text(dashed.0, dashed.1 + 38, y, 15.0, BLACK))?;
    head.draw(&header_text(note.0, note.1, y, 15.0, RGBColor(90, 90, 90)))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Joint 0 moves, joint 1 is commanded but held at 5°, joint 2 is never commanded.
    fn trace() -> Trace {
        let mut t = Trace::default();
        for i in 0..10 {
            t.time.push(f64::from(i) * 0.02);
            t.active.push(vec![true, true, false]);
            t.target.push(vec![f64::from(i), 5.0, 0.0]);
            t.actual.push(vec![f64::from(i) * 0.9, 5.0, 0.0]);
            t.command.push(vec![0.0; 3]);
        }
        t
    }

    #[test]
    fn the_panels_are_the_moving_joints_or_the_chosen_ones_and_the_rest_is_named() {
        let names: Vec<String> = ["A", "B", "C"].iter().map(|s| s.to_string()).collect();
        let p = Panels::choose(&trace(), None);
        assert_eq!((p.shown.as_slice(), p.left_out.as_slice()), (&[0][..], &[1][..]));
        assert_eq!(note_lines(&p, &names), ["1 panel left out (commanded but held still): B"]);
        let p = Panels::choose(&trace(), Some(&[2, 1, 2]));
        assert_eq!((p.shown.as_slice(), p.left_out.as_slice()), (&[1, 2][..], &[0][..]));
        assert_eq!(note_lines(&p, &names), ["1 panel left out (moving, not named by --joints): A"]);
        let svg = svg(&trace(), &names, "t", &Panels::choose(&trace(), None), "measured").unwrap();
        assert!(svg.contains("\nA\n") && !svg.contains("\nB\n") && svg.contains("held still): B"), "{svg}");
    }

    #[test]
    fn a_long_note_wraps_within_the_figure() {
        let names: Vec<String> = (0..40).map(|i| format!("Joint{i:02}")).collect();
        let p = Panels { shown: vec![], left_out: (0..40).collect(), why: "commanded but held still" };
        let lines = note_lines(&p, &names);
        assert!(lines.len() > 2 && lines.iter().all(|l| l.chars().count() <= 120), "{lines:?}");
        assert_eq!(lines.join(" ").matches("Joint").count(), 40);
    }
}
