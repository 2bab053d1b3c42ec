//! The search algorithms, as ask/tell state machines over the unit cube (each searched
//! parameter mapped from its range to [0, 1]): `ask` gives the next generation's candidates,
//! `tell` their scores (lower is better). A search is a pure function of its seed and the scores
//! it is told, which is what makes a resumed search equal an uninterrupted one
//! (`optimize::run` replays the recorded scores). docs/optimize.md states every setting and the
//! choices made where the thesis (Tables 7.3, 7.5, 7.10) is not explicit.

use crate::rng::SplitMix64 as Rng;
use nalgebra::{DMatrix, DVector};

/// Which algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// hill climbing (Table 7.3)
    Hc,
    /// genetic algorithm (Tables 7.5, 7.10)
    Ga,
    /// CMA-ES
    Cmaes,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Hc => "hc",
            Kind::Ga => "ga",
            Kind::Cmaes => "cmaes",
        }
    }

    pub fn what(self) -> &'static str {
        match self {
            Kind::Hc => "hill climbing",
            Kind::Ga => "genetic algorithm",
            Kind::Cmaes => "CMA-ES",
        }
    }

    /// The generation budget when none is given: Table 7.10 ends the GA after 300 generations;
    /// Table 7.3 ends hill climbing by hand, and so CMA-ES (Ctrl-C, then `--resume`).
    pub fn default_generations(self) -> Option<u64> {
        match self {
            Kind::Ga => Some(300),
            Kind::Hc | Kind::Cmaes => None,
        }
    }
}

/// Where the GA's first population is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Init {
    /// Uniformly in the ranges (Table 7.5).
    #[default]
    #[value(help = "uniformly in the ranges (Table 7.5)")]
    Random,
    /// The file's values and neighbours of them (each parameter moved by up to ± `step` of its
    /// range, as hill climbing's neighbours): a search from a behavior that already works.
    #[value(help = "the file's values and neighbours of them")]
    Start,
}

/// The settings of each algorithm (defaults: the thesis's tables; CMA-ES: its usual defaults).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// Hill climbing: neighbours per step (Table 7.3: 20).
    pub neighbours: usize,
    /// Hill climbing: each parameter moves by a uniform draw in ± this share of its range
    /// (the thesis: "between -0.10 and 0.10").
    pub step: f64,
    /// GA: population size (Tables 7.5, 7.10: 100).
    pub population: usize,
    /// GA: individuals kept unchanged into the next generation, and tested again (10).
    pub elite: usize,
    /// GA: share of the other children made by crossover (0.8); the rest by mutation.
    pub crossover: f64,
    /// GA: uniform mutation rate per gene (0.5).
    pub mutation: f64,
    /// GA: where the first population is drawn (Table 7.5: random).
    #[serde(default)]
    pub init: Init,
    /// CMA-ES: the initial step size, in the unit cube (0.3: a third of every range).
    pub sigma: f64,
    /// CMA-ES: candidates per generation; 0: 4 + ⌊3 ln n⌋.
    pub lambda: usize,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings { neighbours: 20, step: 0.10, population: 100, elite: 10, crossover: 0.8, mutation: 0.5, init: Init::Random, sigma: 0.3, lambda: 0 }
    }
}

/// Why an algorithm's settings cannot run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SettingsError {
    #[error("hill climbing needs at least 1 neighbour")]
    NoNeighbours,
    #[error("the hill-climbing step must be in (0, 1]")]
    Step(f64),
    #[error("the population must have at least 2 individuals")]
    Population(usize),
    #[error("the elite ({elite}) must be smaller than the population ({population})")]
    Elite { elite: usize, population: usize },
    #[error("the crossover fraction and the mutation rate are in [0, 1]")]
    Rates,
    #[error("the CMA-ES step size must be in (0, 1]")]
    Sigma(f64),
    #[error("CMA-ES needs at least 2 candidates per generation")]
    Lambda,
}

impl Settings {
    /// Why these settings cannot run, if they cannot.
    pub fn check(&self, kind: Kind) -> Result<(), SettingsError> {
        match kind {
            Kind::Hc if self.neighbours == 0 => Err(SettingsError::NoNeighbours),
            Kind::Hc if !(self.step > 0.0 && self.step <= 1.0) => Err(SettingsError::Step(self.step)),
            Kind::Ga if self.population < 2 => Err(SettingsError::Population(self.population)),
            Kind::Ga if self.elite >= self.population => Err(SettingsError::Elite { elite: self.elite, population: self.population }),
            Kind::Ga if !(0.0..=1.0).contains(&self.crossover) || !(0.0..=1.0).contains(&self.mutation) => Err(SettingsError::Rates),
            Kind::Cmaes if !(self.sigma > 0.0 && self.sigma <= 1.0) => Err(SettingsError::Sigma(self.sigma)),
            Kind::Cmaes if self.lambda == 1 => Err(SettingsError::Lambda),
            _ => Ok(()),
        }
    }
}

/// An algorithm's state.
pub trait Search {
    /// The next generation's candidates, each a point of the unit cube.
    fn ask(&mut self) -> Vec<Vec<f64>>;
    /// The scores of the candidates `ask` gave, in its order (lower is better, finite).
    fn tell(&mut self, scores: &[f64]);
}

/// A new search of `kind` over `dims` dimensions, from `start` (the file's defaults, in the unit
/// cube).
pub fn new(kind: Kind, settings: &Settings, start: Vec<f64>, seed: u64) -> Box<dyn Search + Send> {
    let rng = Rng::new(seed);
    match kind {
        Kind::Hc => Box::new(HillClimb { rng, current: start, neighbours: settings.neighbours, step: settings.step, asked: Vec::new() }),
        Kind::Ga => Box::new(Genetic::new(rng, start, settings)),
        Kind::Cmaes => Box::new(Cmaes::new(rng, start, settings)),
    }
}

fn clamp_unit(x: &mut [f64]) {
    for v in x {
        *v = if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.5 };
    }
}

/// A neighbour of `x`: each coordinate moved by a uniform draw in ± `step`, put back in the cube.
fn neighbour(rng: &mut Rng, x: &[f64], step: f64) -> Vec<f64> {
    let mut y: Vec<f64> = x.iter().map(|&v| v + rng.uniform(-step, step)).collect();
    clamp_unit(&mut y);
    y
}

/// Hill climbing (Table 7.3): each step tests the current individual again and its neighbours,
/// and the one with the lowest score becomes the current one (the current one on a tie).
struct HillClimb {
    rng: Rng,
    current: Vec<f64>,
    neighbours: usize,
    step: f64,
    asked: Vec<Vec<f64>>,
}

impl Search for HillClimb {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        let mut batch = vec![self.current.clone()];
        for _ in 0..self.neighbours {
            batch.push(neighbour(&mut self.rng, &self.current, self.step));
        }
        self.asked = batch.clone();
        batch
    }

    fn tell(&mut self, scores: &[f64]) {
        if let Some(best) = argmin(scores) {
            self.current = self.asked[best].clone();
        }
    }
}

/// The index of the lowest score (the first of equal ones).
fn argmin(scores: &[f64]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, &s) in scores.iter().enumerate() {
        if best.is_none_or(|b| s < scores[b]) {
            best = Some(i);
        }
    }
    best
}

/// The genetic algorithm of Tables 7.5 and 7.10, in the manner of the toolbox whose setting
/// names the tables print: real-valued genes, a random uniform first population (or, with
/// [`Init::Start`], the start and its neighbours), the elite kept
/// (and tested again), then of the remaining children the crossover fraction by scattered
/// crossover of two parents and the rest by uniform mutation of one; parents by roulette over
/// rank-scaled fitness (1/√rank). One population: migration (interval 5, fraction 0.1) moves
/// individuals between subpopulations and has nothing to do with one.
struct Genetic {
    rng: Rng,
    dims: usize,
    start: Option<(Vec<f64>, f64)>,
    population: usize,
    elite: usize,
    crossover: f64,
    mutation: f64,
    asked: Vec<Vec<f64>>,
    first: bool,
}

impl Genetic {
    fn new(rng: Rng, start: Vec<f64>, s: &Settings) -> Genetic {
        let dims = start.len();
        let start = (s.init == Init::Start).then_some((start, s.step));
        Genetic { rng, dims, start, population: s.population, elite: s.elite, crossover: s.crossover, mutation: s.mutation, asked: Vec::new(), first: true }
    }
}

impl Search for Genetic {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        if self.first {
            self.first = false;
            let (dims, population) = (self.dims, self.population);
            self.asked = match self.start.take() {
                Some((start, step)) => {
                    let others: Vec<Vec<f64>> = (1..population).map(|_| neighbour(&mut self.rng, &start, step)).collect();
                    std::iter::once(start).chain(others).collect()
                }
                None => (0..population).map(|_| (0..dims).map(|_| self.rng.unit()).collect()).collect(),
            };
        }
        self.asked.clone()
    }

    fn tell(&mut self, scores: &[f64]) {
        let n = self.asked.len();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]).then(a.cmp(&b)));
        // Rank scaling: the individual of rank r (1 = best) is drawn in proportion to 1/√r.
        let weights: Vec<f64> = (1..=n).map(|r| 1.0 / (r as f64).sqrt()).collect();
        let total: f64 = weights.iter().sum();
        let mut next: Vec<Vec<f64>> = order.iter().take(self.elite).map(|&i| self.asked[i].clone()).collect();
        let children = self.population - next.len();
        let crossed = (self.crossover * children as f64).round() as usize;
        let pick = |rng: &mut Rng| {
            let mut r = rng.unit() * total;
            for (rank, w) in weights.iter().enumerate() {
                if r < *w {
                    return order[rank];
                }
                r -= w;
            }
            order[n - 1]
        };
        for c in 0..children {
            if c < crossed {
                let (a, b) = (pick(&mut self.rng), pick(&mut self.rng));
                let child = (0..self.dims).map(|g| if self.rng.chance(0.5) { self.asked[a][g] } else { self.asked[b][g] }).collect();
                next.push(child);
            } else {
                let a = pick(&mut self.rng);
                let child = (0..self.dims).map(|g| if self.rng.chance(self.mutation) { self.rng.unit() } else { self.asked[a][g] }).collect();
                next.push(child);
            }
        }
        self.asked = next;
    }
}

/// CMA-ES (μ/μ_w, λ) with rank-one and rank-μ updates and cumulative step-size adaptation, in
/// the unit cube; a candidate outside it is put on its border (and told as such).
struct Cmaes {
    rng: Rng,
    n: usize,
    lambda: usize,
    mu: usize,
    weights: Vec<f64>,
    mueff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    pc: DVector<f64>,
    ps: DVector<f64>,
    generation: u64,
    asked: Vec<Vec<f64>>,
}

impl Cmaes {
    fn new(rng: Rng, start: Vec<f64>, s: &Settings) -> Cmaes {
        let n = start.len().max(1);
        let nf = n as f64;
        let lambda = if s.lambda >= 2 { s.lambda } else { 4 + (3.0 * nf.ln()).floor() as usize };
        let mu = lambda / 2;
        let raw: Vec<f64> = (0..mu).map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln()).collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
        let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        let damps = 1.0 + 2.0 * (0.0f64).max(((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0) + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let mut start = start;
        start.resize(n, 0.5);
        Cmaes {
            rng,
            n,
            lambda,
            mu,
            weights,
            mueff,
            cc,
            cs,
            c1,
            cmu,
            damps,
            chi_n,
            mean: DVector::from_vec(start),
            sigma: s.sigma,
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            pc: DVector::zeros(n),
            ps: DVector::zeros(n),
            generation: 0,
            asked: Vec::new(),
        }
    }
}

impl Search for Cmaes {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        let n = self.n;
        self.asked = (0..self.lambda)
            .map(|k| {
                if k == 0 && self.generation == 0 {
                    // The start itself first: the search knows from its first generation what
                    // it has to beat, and the best found is never worse than the file.
                    let mut x: Vec<f64> = self.mean.iter().copied().collect();
                    clamp_unit(&mut x);
                    return x;
                }
                let z = DVector::from_fn(n, |_, _| self.rng.normal());
                let y = &self.b * z.component_mul(&self.d);
                let mut x: Vec<f64> = (&self.mean + self.sigma * y).iter().copied().collect();
                clamp_unit(&mut x);
                x
            })
            .collect();
        self.asked.clone()
    }

    fn tell(&mut self, scores: &[f64]) {
        let n = self.n;
        let nf = n as f64;
        self.generation += 1;
        let mut order: Vec<usize> = (0..self.asked.len()).collect();
        order.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]).then(a.cmp(&b)));
        let old = self.mean.clone();
        let xs: Vec<DVector<f64>> = order.iter().take(self.mu).map(|&i| DVector::from_vec(self.asked[i].clone())).collect();
        let mut mean = DVector::zeros(n);
        for (w, x) in self.weights.iter().zip(&xs) {
            mean += *w * x;
        }
        self.mean = mean;
        let step = (&self.mean - &old) / self.sigma;
        // C^(-1/2) = B D^-1 Bᵀ
        let inv_d = DMatrix::from_diagonal(&self.d.map(|v| 1.0 / v));
        let c_inv_sqrt = &self.b * inv_d * self.b.transpose();
        self.ps = (1.0 - self.cs) * &self.ps + (self.cs * (2.0 - self.cs) * self.mueff).sqrt() * (&c_inv_sqrt * &step);
        let ps_norm = self.ps.norm();
        let hsig = ps_norm / (1.0 - (1.0 - self.cs).powf(2.0 * self.generation as f64)).sqrt() / self.chi_n < 1.4 + 2.0 / (nf + 1.0);
        let h = if hsig { 1.0 } else { 0.0 };
        self.pc = (1.0 - self.cc) * &self.pc + h * (self.cc * (2.0 - self.cc) * self.mueff).sqrt() * &step;
        let mut rank_mu = DMatrix::zeros(n, n);
        for (w, x) in self.weights.iter().zip(&xs) {
            let y = (x - &old) / self.sigma;
            rank_mu += *w * &y * y.transpose();
        }
        let rank_one = &self.pc * self.pc.transpose();
        let keep = 1.0 - self.c1 - self.cmu + (1.0 - h) * self.c1 * self.cc * (2.0 - self.cc);
        self.c = keep * &self.c + self.c1 * rank_one + self.cmu * rank_mu;
        self.sigma *= ((self.cs / self.damps) * (ps_norm / self.chi_n - 1.0)).exp();
        self.sigma = self.sigma.clamp(1e-12, 1.0);
        // Symmetric again, then B and D from the eigendecomposition.
        let c = (&self.c + self.c.transpose()) * 0.5;
        let eig = c.clone().symmetric_eigen();
        if eig.eigenvalues.iter().all(|v| v.is_finite()) {
            self.c = c;
            self.d = eig.eigenvalues.map(|v| v.max(1e-20).sqrt());
            self.b = eig.eigenvectors;
        } else {
            // A covariance broken by numbers beyond f64: start it again.
            self.c = DMatrix::identity(n, n);
            self.b = DMatrix::identity(n, n);
            self.d = DVector::from_element(n, 1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `kind` on `f` for `generations` generations; the best score seen.
    fn minimise(kind: Kind, settings: &Settings, dims: usize, generations: usize, seed: u64, f: impl Fn(&[f64]) -> f64) -> (f64, Vec<f64>) {
        let mut s = new(kind, settings, vec![0.9; dims], seed);
        let mut best = (f64::INFINITY, Vec::new());
        for _ in 0..generations {
            let xs = s.ask();
            let scores: Vec<f64> = xs.iter().map(|x| f(x)).collect();
            for (x, &v) in xs.iter().zip(&scores) {
                if v < best.0 {
                    best = (v, x.clone());
                }
            }
            s.tell(&scores);
        }
        best
    }

    fn sphere(x: &[f64]) -> f64 {
        x.iter().map(|v| (v - 0.3).powi(2)).sum()
    }

    fn rosenbrock(x: &[f64]) -> f64 {
        // On [-2, 2]² mapped from the unit cube; minimum 0 at (1, 1), i.e. (0.75, 0.75).
        let p: Vec<f64> = x.iter().map(|v| 4.0 * v - 2.0).collect();
        p.windows(2).map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2)).sum()
    }

    #[test]
    fn hill_climbing_descends_a_sphere() {
        let (best, x) = minimise(Kind::Hc, &Settings::default(), 4, 60, 1, sphere);
        // From 1.44 at the start; a fixed ±10 % neighbourhood ends within a few hundredths.
        assert!(best < 5e-3, "{best} at {x:?}");
    }

    #[test]
    fn the_genetic_algorithm_finds_the_sphere_minimum() {
        let s = Settings { population: 40, elite: 4, ..Settings::default() };
        let (best, x) = minimise(Kind::Ga, &s, 4, 40, 2, sphere);
        assert!(best < 5e-3, "{best} at {x:?}");
    }

    #[test]
    fn cmaes_converges_on_the_sphere_and_on_rosenbrock() {
        let (best, x) = minimise(Kind::Cmaes, &Settings::default(), 5, 120, 3, sphere);
        assert!(best < 1e-8, "{best} at {x:?}");
        let (best, x) = minimise(Kind::Cmaes, &Settings::default(), 2, 300, 4, rosenbrock);
        assert!(best < 1e-6 && (x[0] - 0.75).abs() < 1e-3 && (x[1] - 0.75).abs() < 1e-3, "{best} at {x:?}");
    }

    #[test]
    fn a_search_is_its_seeds() {
        for kind in [Kind::Hc, Kind::Ga, Kind::Cmaes] {
            let s = Settings { population: 10, elite: 2, ..Settings::default() };
            let a = minimise(kind, &s, 3, 5, 9, sphere);
            assert_eq!(a, minimise(kind, &s, 3, 5, 9, sphere), "{kind:?}");
            assert_ne!(a, minimise(kind, &s, 3, 5, 10, sphere), "{kind:?}");
        }
    }

    #[test]
    fn every_candidate_is_in_the_unit_cube() {
        for kind in [Kind::Hc, Kind::Ga, Kind::Cmaes] {
            let s = Settings { population: 10, elite: 2, sigma: 1.0, step: 1.0, ..Settings::default() };
            let mut search = new(kind, &s, vec![1.0, 0.0], 5);
            for _ in 0..20 {
                let xs = search.ask();
                assert!(xs.iter().flatten().all(|v| (0.0..=1.0).contains(v)), "{kind:?}: {xs:?}");
                let scores: Vec<f64> = xs.iter().map(|x| -x[0]).collect();
                search.tell(&scores);
            }
        }
    }

    #[test]
    fn a_search_from_the_start_evaluates_the_start_first() {
        let start = vec![0.2, 0.7, 1.0];
        let s = Settings { population: 12, elite: 2, init: Init::Start, ..Settings::default() };
        let first = new(Kind::Ga, &s, start.clone(), 3).ask();
        assert_eq!(first[0], start);
        assert_eq!(first.len(), 12);
        for x in &first[1..] {
            assert_ne!(*x, start);
            assert!(x.iter().zip(&start).all(|(v, s0)| (v - s0).abs() <= 0.1 + 1e-12), "{x:?}");
        }
        let random = new(Kind::Ga, &Settings { init: Init::Random, ..s }, start.clone(), 3).ask();
        assert!(random.iter().any(|x| x.iter().zip(&start).any(|(v, s0)| (v - s0).abs() > 0.1)));
        let mut cmaes = new(Kind::Cmaes, &Settings::default(), start.clone(), 3);
        let first = cmaes.ask();
        assert_eq!(first[0], start);
        assert!(first[1..].iter().all(|x| *x != start));
        cmaes.tell(&(0..first.len()).map(|i| i as f64).collect::<Vec<_>>());
        assert!(cmaes.ask().iter().all(|x| *x != start), "only the first generation holds the start");
    }

    #[test]
    fn the_elite_passes_unchanged_and_the_children_are_made_as_set() {
        let s = Settings { population: 20, elite: 3, ..Settings::default() };
        let mut ga = new(Kind::Ga, &s, vec![0.5; 2], 11);
        let first = ga.ask();
        let scores: Vec<f64> = first.iter().map(|x| sphere(x)).collect();
        ga.tell(&scores);
        let second = ga.ask();
        assert_eq!(second.len(), 20);
        let mut order: Vec<usize> = (0..20).collect();
        order.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]));
        for (k, &i) in order.iter().take(3).enumerate() {
            assert_eq!(second[k], first[i]);
        }
    }
}
