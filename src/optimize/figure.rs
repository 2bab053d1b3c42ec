//! `fitness.svg`: the lowest and the mean score of each generation, as the thesis draws the
//! evolution of the fitness (Figures 7.12, 7.16, 7.35), in the style of `crate::plot`.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The figure of `history` (per generation: lowest score, mean score); `title` on top, `unit`
/// says what a score is.
pub fn fitness_svg(history: &[(f64, f64)], title: &str, unit: &str) -> Result<String, String> {
    let (width, height) = (1000u32, 560u32);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (head, body) = root.split_vertically(62);
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        let left = Pos::new(HPos::Left, VPos::Center);
        let text =
            |s: &str, x: i32, y: i32, size: f64, color: RGBColor| Text::new(s.to_string(), (x, y), ("sans-serif", size).into_font().color(&color).pos(left));
        head.draw(&text(title, 12, 18, 22.0, BLACK)).map_err(e)?;
        let y = 46;
        head.draw(&PathElement::new(vec![(14, y), (44, y)], RED.stroke_width(2))).map_err(e)?;
        head.draw(&text("best of the generation", 50, y, 15.0, BLACK)).map_err(e)?;
        for k in 0..3 {
            let x = 250 + k * 11;
            head.draw(&PathElement::new(vec![(x, y), (x + 6, y)], BLUE.stroke_width(2))).map_err(e)?;
        }
        head.draw(&text("mean of the generation", 288, y, 15.0, BLACK)).map_err(e)?;
        head.draw(&text(&format!("score ({unit}; lower is better) per generation"), 500, y, 15.0, RGBColor(90, 90, 90))).map_err(e)?;
        let best: Vec<(f64, f64)> = history.iter().enumerate().map(|(g, h)| ((g + 1) as f64, h.0)).collect();
        let mean: Vec<(f64, f64)> = history.iter().enumerate().map(|(g, h)| ((g + 1) as f64, h.1)).collect();
        let (lo, hi) = best.iter().chain(&mean).filter(|p| p.1.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = ((hi - lo) * 0.1).max(1e-3);
        let x_end = (history.len() as f64).max(2.0);
        let mut chart = ChartBuilder::on(&body)
            .margin(12)
            .x_label_area_size(32)
            .y_label_area_size(64)
            .build_cartesian_2d(1f64..x_end, (lo - pad)..(hi + pad))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(RGBColor(245, 245, 245))
            .x_desc("generation")
            .draw()
            .map_err(|e| e.to_string())?;
        chart.draw_series(LineSeries::new(best.clone(), RED.stroke_width(2))).map_err(|e| e.to_string())?;
        chart.draw_series(best.iter().map(|&p| Circle::new(p, 3, RED.filled()))).map_err(|e| e.to_string())?;
        chart.draw_series(DashedLineSeries::new(mean, 6, 4, BLUE.stroke_width(2))).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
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
