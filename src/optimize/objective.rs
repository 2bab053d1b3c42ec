//! From what a candidate's runs measured to one score, lower is better: each run's value turned
//! so that less is better, a fall penalised, a run that measured nothing scored as the worst
//! thing, and the runs aggregated by their worst (the thesis's choice, §7.1.3: "assign it the
//! worst score obtained") or their mean.

/// Whether the measure is better high or low.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Goal {
    /// more is better
    Max,
    /// less is better
    Min,
}

/// How a candidate's runs make its score.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Aggregate {
    /// the worst run's score (the thesis's choice)
    Worst,
    /// the mean of the runs' scores
    Mean,
}

impl Aggregate {
    pub fn name(self) -> &'static str {
        match self {
            Aggregate::Worst => "worst",
            Aggregate::Mean => "mean",
        }
    }
}

/// What one run measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunValue {
    pub value: Option<f64>,
    pub fell: bool,
    /// Without a value, how near the run came to one, 0 to 1 (a get-up's `progress`).
    pub progress: Option<f64>,
}

/// How runs become a score.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Objective {
    pub goal: Goal,
    pub aggregate: Aggregate,
    /// Added to the score of a run in which the robot fell (in the measure's unit).
    pub fall_penalty: f64,
    /// The score of a run that measured nothing (no value: it never stood up, the ball never
    /// moved…), before the fall penalty.
    pub missing: f64,
}

impl Objective {
    /// One run's score.
    pub fn run_score(&self, r: &RunValue) -> f64 {
        let base = match (r.value, self.goal) {
            (Some(v), Goal::Max) if v.is_finite() => -v,
            (Some(v), Goal::Min) if v.is_finite() => v,
            // Nearer is better, down to half the missing score: a search can climb towards a
            // first value instead of wandering a flat plain.
            _ => self.missing * (1.0 - 0.5 * r.progress.filter(|p| p.is_finite()).unwrap_or(0.0).clamp(0.0, 1.0)),
        };
        base + if r.fell { self.fall_penalty } else { 0.0 }
    }

    /// A candidate's score from its runs (the missing score if it has none).
    pub fn score(&self, runs: &[RunValue]) -> f64 {
        let scores: Vec<f64> = runs.iter().map(|r| self.run_score(r)).collect();
        if scores.is_empty() {
            return self.missing;
        }
        match self.aggregate {
            Aggregate::Worst => scores.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Aggregate::Mean => scores.iter().sum::<f64>() / scores.len() as f64,
        }
    }

    /// The measure a score stands for (the score turned back), when it is a plain value.
    pub fn value_of(&self, score: f64) -> f64 {
        match self.goal {
            Goal::Max => -score,
            Goal::Min => score,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_worst_run_decides_and_a_fall_costs() {
        let o = Objective { goal: Goal::Max, aggregate: Aggregate::Worst, fall_penalty: 1.0, missing: 100.0 };
        let run = |value, fell| RunValue { value, fell, progress: None };
        let runs = [run(Some(0.5), false), run(Some(0.3), false)];
        assert_eq!(o.score(&runs), -0.3);
        assert_eq!(o.score(&[run(Some(0.5), true)]), 0.5);
        assert_eq!(o.score(&[run(None, false), runs[0]]), 100.0);
        let mean = Objective { aggregate: Aggregate::Mean, goal: Goal::Min, ..o };
        assert_eq!(mean.score(&runs), 0.4);
        assert_eq!(mean.score(&[]), 100.0);
        assert_eq!(o.value_of(-0.3), 0.3);
    }

    #[test]
    fn a_run_without_a_value_scores_better_the_nearer_it_came_and_never_as_well_as_one_with() {
        let o = Objective { goal: Goal::Min, aggregate: Aggregate::Worst, fall_penalty: 1.0, missing: 100.0 };
        let near = |progress| o.run_score(&RunValue { value: None, fell: false, progress });
        assert_eq!(near(None), 100.0);
        assert_eq!(near(Some(0.0)), 100.0);
        assert_eq!(near(Some(0.4)), 80.0);
        assert_eq!(near(Some(1.0)), 50.0);
        // Out of range or not a number: as far as it can be, or as near.
        assert_eq!((near(Some(7.0)), near(Some(f64::NAN))), (50.0, 100.0));
        // A get-up that stood in 15 s is better than any that did not stand.
        assert!(o.run_score(&RunValue { value: Some(15.0), fell: true, progress: None }) < near(Some(1.0)));
    }
}
