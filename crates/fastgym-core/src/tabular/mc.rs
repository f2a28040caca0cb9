//! Monte Carlo prediction and control (Sutton & Barto, chapter 5), as the lecture writes them.
//!
//! Each algorithm is a resumable object: `run(n)` plays `n` more episodes, so a long run can
//! be cut into pieces (for a progress bar or checkpoints) and give the same result as one
//! call. Randomness comes from two NumPy-identical generators, one for the env (exactly the
//! draws the env makes in Python) and one for the agent's own choices, so a Python
//! implementation drawing from NumPy in the same order reproduces every number.

use super::argmax;
use crate::envs::DiscreteEnv;
use crate::rng::Generator;

/// A behaviour the prediction algorithms follow.
#[derive(Clone, Debug, PartialEq)]
pub enum Policy {
    /// One action for each observation index.
    Table(Vec<usize>),
    /// Every action equally likely: `agent_rng.integers(0, n_actions)` at each step.
    Uniform,
}

impl Policy {
    #[inline(always)]
    fn act(&self, obs: usize, n_actions: usize, rng: &mut Generator) -> usize {
        match self {
            Policy::Table(actions) => actions[obs],
            Policy::Uniform => rng.integers(0, n_actions as i64) as usize,
        }
    }
}

/// The lecture's `epsilon_greedy_action`: probabilities `epsilon / n` everywhere and
/// `1 - epsilon + epsilon / n` on the greedy action, then NumPy's `choice(n, p=...)`.
#[inline(always)]
pub fn epsilon_greedy_action(epsilon: f64, q: &[f64], rng: &mut Generator) -> usize {
    let n = q.len();
    let base = epsilon / n as f64;
    let greedy = 1.0 - epsilon + base;
    let best = argmax(q);
    rng.choice_index_weighted_by(n, |i| if i == best { greedy } else { base })
}

/// One step of an episode: the observation index, the action taken and the reward after it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Visit {
    pub obs: usize,
    pub action: usize,
    pub reward: f64,
}

/// Plays one episode with `choose` picking actions, into `episode` (cleared first).
/// Ends on termination, or truncation after `max_steps` steps when one is given.
#[inline(always)]
pub fn play_episode<E: DiscreteEnv>(
    env: &E,
    env_rng: &mut Generator,
    max_steps: Option<usize>,
    episode: &mut Vec<Visit>,
    mut choose: impl FnMut(usize) -> usize,
) {
    episode.clear();
    let mut state = env.reset(env_rng);
    loop {
        let obs = env.obs_index(&state);
        let action = choose(obs);
        let t = env.step_in_place(&mut state, action, env_rng);
        episode.push(Visit { obs, action, reward: t.reward });
        if t.terminated || t.truncated || max_steps.is_some_and(|m| episode.len() >= m) {
            break;
        }
    }
}

/// The discounted return from each step onwards, `G_t = R_{t+1} + gamma * G_{t+1}`.
#[inline(always)]
pub fn returns_into(episode: &[Visit], gamma: f64, out: &mut Vec<f64>) {
    out.clear();
    out.resize(episode.len(), 0.0);
    let mut g = 0.0;
    for (i, v) in episode.iter().enumerate().rev() {
        g = v.reward + gamma * g;
        out[i] = g;
    }
}

/// Settings every algorithm here shares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Common {
    pub gamma: f64,
    /// Truncate an episode after this many steps (the env's time limit).
    pub max_steps: Option<usize>,
}

/// First-visit or every-visit Monte Carlo prediction of action values by sample averages:
/// `Q(s, a) = Returns(s, a) / N(s, a)`. First visit means first visit of the *state*, as
/// in the lecture.
#[derive(Clone, Debug)]
pub struct McPrediction<E: DiscreteEnv> {
    pub env: E,
    pub policy: Policy,
    pub common: Common,
    pub first_visit: bool,
    pub env_rng: Generator,
    pub agent_rng: Generator,
    pub returns: Vec<f64>,
    pub counts: Vec<f64>,
    pub episodes: u64,
    episode: Vec<Visit>,
    g: Vec<f64>,
    seen: Vec<u64>,
}

impl<E: DiscreteEnv> McPrediction<E> {
    pub fn new(env: E, policy: Policy, common: Common, first_visit: bool, env_rng: Generator, agent_rng: Generator) -> Self {
        let size = env.n_obs() * env.n_actions();
        let n_obs = env.n_obs();
        McPrediction {
            env,
            policy,
            common,
            first_visit,
            env_rng,
            agent_rng,
            returns: vec![0.0; size],
            counts: vec![0.0; size],
            episodes: 0,
            episode: Vec::new(),
            g: Vec::new(),
            seen: vec![u64::MAX; n_obs],
        }
    }

    pub fn run(&mut self, n: u64) {
        let n_actions = self.env.n_actions();
        for _ in 0..n {
            let policy = &self.policy;
            let agent_rng = &mut self.agent_rng;
            play_episode(&self.env, &mut self.env_rng, self.common.max_steps, &mut self.episode, |obs| {
                policy.act(obs, n_actions, agent_rng)
            });
            returns_into(&self.episode, self.common.gamma, &mut self.g);
            let stamp = self.episodes;
            for (v, &g) in self.episode.iter().zip(&self.g) {
                if self.first_visit {
                    if self.seen[v.obs] == stamp {
                        continue;
                    }
                    self.seen[v.obs] = stamp;
                }
                let k = v.obs * n_actions + v.action;
                self.returns[k] += g;
                self.counts[k] += 1.0;
            }
            self.episodes += 1;
        }
    }

    /// `Returns / N`, zero where a pair was never visited.
    pub fn q(&self) -> Vec<f64> {
        self.returns.iter().zip(&self.counts).map(|(&r, &n)| if n > 0.0 { r / n } else { 0.0 }).collect()
    }
}

/// Every-visit constant-alpha Monte Carlo control with an epsilon-greedy policy whose
/// epsilon decays geometrically to a floor, updated before each episode, as in the lecture.
#[derive(Clone, Debug)]
pub struct ConstantAlphaControl<E: DiscreteEnv> {
    pub env: E,
    pub common: Common,
    pub alpha: f64,
    pub epsilon: f64,
    pub epsilon_decay: f64,
    pub epsilon_min: f64,
    pub env_rng: Generator,
    pub agent_rng: Generator,
    pub q: Vec<f64>,
    pub counts: Vec<f64>,
    pub episodes: u64,
    episode: Vec<Visit>,
    g: Vec<f64>,
}

impl<E: DiscreteEnv> ConstantAlphaControl<E> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        env: E,
        common: Common,
        alpha: f64,
        epsilon: f64,
        epsilon_decay: f64,
        epsilon_min: f64,
        env_rng: Generator,
        agent_rng: Generator,
    ) -> Self {
        let size = env.n_obs() * env.n_actions();
        ConstantAlphaControl {
            env,
            common,
            alpha,
            epsilon,
            epsilon_decay,
            epsilon_min,
            env_rng,
            agent_rng,
            q: vec![0.0; size],
            counts: vec![0.0; size],
            episodes: 0,
            episode: Vec::new(),
            g: Vec::new(),
        }
    }

    pub fn run(&mut self, n: u64) {
        let n_actions = self.env.n_actions();
        for _ in 0..n {
            self.epsilon = (self.epsilon * self.epsilon_decay).max(self.epsilon_min);
            let epsilon = self.epsilon;
            let q = &self.q;
            let agent_rng = &mut self.agent_rng;
            play_episode(&self.env, &mut self.env_rng, self.common.max_steps, &mut self.episode, |obs| {
                epsilon_greedy_action(epsilon, &q[obs * n_actions..(obs + 1) * n_actions], agent_rng)
            });
            returns_into(&self.episode, self.common.gamma, &mut self.g);
            for (v, &g) in self.episode.iter().zip(&self.g) {
                let k = v.obs * n_actions + v.action;
                self.q[k] += self.alpha * (g - self.q[k]);
                self.counts[k] += 1.0;
            }
            self.episodes += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::blackjack::{self, Blackjack};

    fn stick_at_20() -> Policy {
        Policy::Table(
            (0..blackjack::N_OBS).map(|i| if blackjack::obs_from_index(i).0 >= 20 { 0 } else { 1 }).collect(),
        )
    }

    #[test]
    fn chunked_runs_equal_one_run() {
        let common = Common { gamma: 1.0, max_steps: None };
        let mk = || {
            ConstantAlphaControl::new(Blackjack::default(), common, 0.01, 1.0, 0.9999, 0.05, Generator::from_seed(1), Generator::from_seed(2))
        };
        let mut a = mk();
        a.run(5000);
        let mut b = mk();
        for _ in 0..10 {
            b.run(500);
        }
        assert_eq!(a.q, b.q);
        assert_eq!(a.epsilon, b.epsilon);
    }

    #[test]
    fn prediction_of_stick_at_20_is_a_sample_average_in_range() {
        let common = Common { gamma: 1.0, max_steps: None };
        let mut p = McPrediction::new(Blackjack::default(), stick_at_20(), common, false, Generator::from_seed(3), Generator::from_seed(4));
        p.run(20_000);
        let q = p.q();
        assert!(q.iter().all(|v| (-1.0..=1.0).contains(v)));
        // Sticking on 20 wins more often than not; hitting on 13 loses more often than not.
        let stick20 = blackjack::obs_index(20, 5, false) * 2;
        let hit13 = blackjack::obs_index(13, 10, false) * 2 + 1;
        assert!(q[stick20] > 0.3, "{}", q[stick20]);
        assert!(q[hit13] < -0.2, "{}", q[hit13]);
    }

    #[test]
    fn epsilon_one_picks_actions_evenly_and_zero_greedily() {
        let mut rng = Generator::from_seed(9);
        let q = [0.0, 1.0, 0.5];
        let mut counts = [0usize; 3];
        for _ in 0..30_000 {
            counts[epsilon_greedy_action(1.0, &q, &mut rng)] += 1;
        }
        assert!(counts.iter().all(|&c| (9_000..11_000).contains(&c)), "{counts:?}");
        for _ in 0..100 {
            assert_eq!(epsilon_greedy_action(0.0, &q, &mut rng), 1);
        }
    }
}
