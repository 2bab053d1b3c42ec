//! `fitness.svg`: the lowest and the mean score of each generation, as the thesis draws the
//! evolution of the fitness (Figures 7.12, 7.16, 7.35), in the style of `crate::plot`.

use plotters::prelude::*;

/// The figure of `history` (per generation: lowest score, mean score); `title` on top, `unit`
/// says what a score is.
pub fn fitness_svg(history: &[(f64, f64)], title: &str, unit: &str) -> Result<String, crate::plot::PlotError> {
    let (width, height) = (1000u32, 560u32);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let (head, body) = root.split_vertically(62);
        let note = format!("score ({unit}; lower is better) per generation");
        crate::plot::legend_header(&head, title, "best of the generation", ("mean of the generation", 250), (&note, 500))?;
        let best: Vec<(f64, f64)> = history.iter().enumerate().map(|(g, h)| ((g + 1) as f64, h.0)).collect();
        let mean: Vec<(f64, f64)> = history.iter().enumerate().map(|(g, h)| ((g + 1) as f64, h.1)).collect();
        let (lo, hi) = best.iter().chain(&mean).filter(|p| p.1.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = ((hi - lo) * 0.1).max(1e-3);
        let x_end = (history.len() as f64).max(2.0);
        let mut chart =
            ChartBuilder::on(&body).margin(12).x_label_area_size(32).y_label_area_size(64).build_cartesian_2d(1f64..x_end, (lo - pad)..(hi + pad))?;
        chart.configure_mesh().bold_line_style(RGBColor(215, 215, 215)).light_line_style(RGBColor(245, 245, 245)).x_desc("generation").draw()?;
        chart.draw_series(LineSeries::new(best.clone(), RED.stroke_width(2)))?;
        chart.draw_series(best.iter().map(|&p| Circle::new(p, 3, RED.filled())))?;
        chart.draw_series(DashedLineSeries::new(mean, 6, 4, BLUE.stroke_width(2)))?;
        root.present()?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_figure_draws_each_generation() {
        let svg = super::fitness_svg(&[(3.0, 5.0), (2.0, 4.0), (1.5, 3.0)], "a title", "m").unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("a title") && svg.contains("generation"), "{svg}");
        assert!(super::fitness_svg(&[], "empty", "m").is_ok());
    }
}
