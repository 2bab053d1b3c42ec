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
    use super::fitness_svg;

    /// The colours plotters writes for `RED` (the best) and `BLUE` (the mean).
    const RED: &str = "#FF0000";
    const BLUE: &str = "#0000FF";

    type Point = (f64, f64);

    /// The value of attribute `name` in `tag`, the text of an SVG tag after its kind.
    fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
        let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
        tag[start..].split('"').next()
    }

    /// The tags `<kind …/>` of `svg` drawn in `colour` (as `attribute`) below the figure's head,
    /// whose top 62 pixels hold the legend with its own samples of both lines.
    fn tags<'a>(svg: &'a str, kind: &str, attribute: &str, colour: &str) -> Vec<&'a str> {
        svg.split(&format!("<{kind}")).skip(1).map(|t| t.split("/>").next().unwrap()).filter(|t| attr(t, attribute) == Some(colour)).collect()
    }

    /// The points of each polyline of `svg` drawn in `colour` below the head.
    fn lines(svg: &str, colour: &str) -> Vec<Vec<Point>> {
        let points = |t: &str| -> Vec<Point> {
            let xy = |p: &str| p.split_once(',').map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap())).unwrap();
            attr(t, "points").unwrap().split_whitespace().map(xy).collect()
        };
        tags(svg, "polyline", "stroke", colour).into_iter().map(points).filter(|l| l.iter().all(|p| p.1 > 62.0)).collect()
    }

    /// The centres of the filled dots of `svg` in `colour`.
    fn dots(svg: &str, colour: &str) -> Vec<Point> {
        tags(svg, "circle", "fill", colour).iter().map(|t| (attr(t, "cx").unwrap().parse().unwrap(), attr(t, "cy").unwrap().parse().unwrap())).collect()
    }

    /// How far `p` is from the line through `points`.
    fn distance_to_line(p: Point, points: &[Point]) -> f64 {
        let to_segment = |a: Point, b: Point| {
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let t = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
        };
        points.windows(2).map(|w| to_segment(w[0], w[1])).fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn the_figure_draws_each_generation() {
        let history = [(3.0, 5.0), (2.0, 4.0), (1.5, 3.0)];
        let svg = fitness_svg(&history, "a title", "m").unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("a title") && svg.contains("generation"), "{svg}");

        // The best: one solid red line with a point, and a dot, per generation, left to right.
        let best = lines(&svg, RED);
        assert_eq!(best.len(), 1, "one red line below the legend: {best:?}");
        let best = &best[0];
        assert_eq!(best.len(), history.len(), "a point of the best per generation: {best:?}");
        assert!(best.windows(2).all(|w| w[0].0 < w[1].0), "the generations run left to right: {best:?}");
        assert_eq!(dots(&svg, RED), *best, "a dot on each point of the best");

        // The mean: a dashed blue line, one polyline per dash, which keeps only the points of
        // the generations that fall in a dash. Where each generation's mean is drawn is the
        // best's line of the same history with best and mean swapped (the scale, from both,
        // is the same): every dash lies on that line, and each generation's point is within
        // a gap (4 pixels) of a dash.
        let swapped: Vec<(f64, f64)> = history.iter().map(|&(best, mean)| (mean, best)).collect();
        let mean = &lines(&fitness_svg(&swapped, "a title", "m").unwrap(), RED)[0];
        assert_eq!(mean.len(), history.len(), "a point of the mean per generation: {mean:?}");
        let dashes = lines(&svg, BLUE);
        assert!(dashes.len() > history.len(), "the mean is dashed: {dashes:?}");
        for &p in dashes.iter().flatten() {
            assert!(distance_to_line(p, mean) <= 1.0, "a dash at {p:?} is off the mean's line {mean:?}");
        }
        for &g in mean {
            assert!(dashes.iter().flatten().any(|p| (p.0 - g.0).hypot(p.1 - g.1) <= 5.0), "no dash reaches the mean's point {g:?}");
        }

        // Another score in the second generation (the same scale) moves that point alone.
        let other = fitness_svg(&[(3.0, 5.0), (2.5, 3.5), (1.5, 3.0)], "a title", "m").unwrap();
        let other_best = &lines(&other, RED)[0];
        assert!(other_best[0] == best[0] && other_best[1] != best[1] && other_best[2] == best[2], "{other_best:?} against {best:?}");
        assert_ne!(lines(&other, BLUE), dashes, "the mean's dashes follow the mean");

        assert!(fitness_svg(&[], "empty", "m").is_ok());
    }
}
