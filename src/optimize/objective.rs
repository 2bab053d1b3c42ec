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
            _ => self.missing,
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
        let runs = [RunValue { value: Some(0.5), fell: false }, RunValue { value: Some(0.3), fell: false }];
        assert_eq!(o.score(&runs), -0.3);
        assert_eq!(o.score(&[RunValue { value: Some(0.5), fell: true }]), 0.5);
        assert_eq!(o.score(&[RunValue { value: None, fell: false }, runs[0]]), 100.0);
        let mean = Objective { aggregate: Aggregate::Mean, goal: Goal::Min, ..o };
        assert_eq!(mean.score(&runs), 0.4);
        assert_eq!(mean.score(&[]), 100.0);
        assert_eq!(o.value_of(-0.3), 0.3);
    }
}
