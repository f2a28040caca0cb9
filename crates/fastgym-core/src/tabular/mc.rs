//! Monte Carlo prediction and control (Sutton & Barto, chapter 5), as the lecture writes them.
//!
//! Each algorithm is a resumable object: `run(n)` plays `n` more episodes, so a long run can
//! be cut into pieces (for a progress bar or checkpoints) and give the same result as one
//! call. Randomness comes from two NumPy-identical generators, one for the env (exactly the
//! draws the env makes in Python) and one for the agent's own choices, so a Python
//! implementation drawing from NumPy in the same order reproduces every number.

use super::argmax;
use crate::envs::{DiscreteEnv, Tabular, Task};
use crate::rng::Generator;

/// [`argmax`] (ties to the lowest action), with two actions (Blackjack's stick and hit)
/// worked out without a loop: the second only when strictly greater than the first.
#[inline(always)]
fn greedy(q: &[f64]) -> usize {
    if q.len() == 2 {
        usize::from(q[1] > q[0])
    } else {
        argmax(q)
    }
}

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
    pub fn new(
        env: E,
        policy: Policy,
        common: Common,
        first_visit: bool,
        env_rng: Generator,
        agent_rng: Generator,
    ) -> Self {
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
        // The generators as locals for the loop, so they can stay in registers.
        let (mut env_rng, mut agent_rng) = (self.env_rng, self.agent_rng);
        for _ in 0..n {
            let policy = &self.policy;
            let agent_rng = &mut agent_rng;
            play_episode(&self.env, &mut env_rng, self.common.max_steps, &mut self.episode, |obs| {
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
        (self.env_rng, self.agent_rng) = (env_rng, agent_rng);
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
        // The generators as locals for the loop, so they can stay in registers.
        let (mut env_rng, mut agent_rng) = (self.env_rng, self.agent_rng);
        for _ in 0..n {
            self.epsilon = (self.epsilon * self.epsilon_decay).max(self.epsilon_min);
            let epsilon = self.epsilon;
            let q = &self.q;
            let agent_rng = &mut agent_rng;
            play_episode(&self.env, &mut env_rng, self.common.max_steps, &mut self.episode, |obs| {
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
        (self.env_rng, self.agent_rng) = (env_rng, agent_rng);
    }
}

// -- The algorithms of the book's chapter 5 ---------------------------------------------
//
// These follow Sutton & Barto's boxes: each episode is played forward, then processed
// backwards, `G <- gamma * G + R_{t+1}` for `t = T-1, ..., 0`. First visit means the first
// visit of the *pair* `(S_t, A_t)` in the episode, as the book's boxes check it.

/// Why an algorithm refused its settings.
#[derive(Clone, Debug, PartialEq)]
pub enum McError {
    Gamma(f64),
    Alpha(f64),
    Epsilon(f64),
    InitialValue(f64),
    /// A table given for every observation has the wrong length.
    TableLength {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// A row of probabilities is not a distribution.
    Probabilities {
        what: &'static str,
        obs: usize,
        reason: String,
    },
    NoStartStates,
    /// An observation index the env cannot start an episode from.
    Start(usize),
    /// The value of one state needs a behaviour policy that does not learn.
    LearningBehavior,
}

impl std::fmt::Display for McError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            McError::Gamma(g) => write!(f, "gamma must be in [0, 1], got {g}"),
            McError::Alpha(a) => write!(f, "the step size alpha must be in (0, 1], got {a}"),
            McError::Epsilon(e) => write!(f, "epsilon must be in [0, 1], got {e}"),
            McError::InitialValue(v) => write!(f, "the initial value must be a finite number, got {v}"),
            McError::TableLength { what, expected, got } => {
                write!(f, "the {what} table needs {expected} entries, got {got}")
            }
            McError::Probabilities { what, obs, reason } => {
                write!(f, "the {what} probabilities at observation index {obs} are not a distribution: {reason}")
            }
            McError::NoStartStates => write!(f, "exploring starts need at least one start state"),
            McError::Start(obs) => write!(f, "observation index {obs} is not a state an episode can start from"),
            McError::LearningBehavior => {
                write!(
                    f,
                    "the value of one state is estimated under a fixed behaviour policy, not an epsilon-greedy one"
                )
            }
        }
    }
}

impl std::error::Error for McError {}

/// The tolerance on a probability row's sum (as `fastgym.dp` checks policies).
pub const PROB_TOLERANCE: f64 = 1e-9;

fn check_gamma(gamma: f64) -> Result<(), McError> {
    if (0.0..=1.0).contains(&gamma) {
        Ok(())
    } else {
        Err(McError::Gamma(gamma))
    }
}

fn check_initial(v: f64) -> Result<(), McError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(McError::InitialValue(v))
    }
}

fn check_epsilon(e: f64) -> Result<(), McError> {
    if (0.0..=1.0).contains(&e) {
        Ok(())
    } else {
        Err(McError::Epsilon(e))
    }
}

/// Checks a table of `n_obs` rows of `n_actions` probabilities: finite, non-negative, each
/// row summing to 1 within [`PROB_TOLERANCE`].
pub fn check_probability_table(
    what: &'static str,
    table: &[f64],
    n_obs: usize,
    n_actions: usize,
) -> Result<(), McError> {
    let expected = n_obs * n_actions;
    if table.len() != expected {
        return Err(McError::TableLength { what, expected, got: table.len() });
    }
    for (obs, row) in table.chunks(n_actions).enumerate() {
        let bad = |reason: String| McError::Probabilities { what, obs, reason };
        if let Some(p) = row.iter().find(|p| !p.is_finite() || **p < 0.0) {
            return Err(bad(format!("{p} is not a probability")));
        }
        let total: f64 = row.iter().sum();
        if (total - 1.0).abs() > PROB_TOLERANCE {
            return Err(bad(format!("they sum to {total}")));
        }
    }
    Ok(())
}

/// How the return of a visit moves its estimate: the average of all returns so far
/// (`Q = sum of returns / N`, the book's `average(Returns(s, a))`), or a constant step
/// `Q <- Q + alpha (G - Q)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepSize {
    SampleAverage,
    Constant(f64),
}

impl StepSize {
    pub fn new(alpha: Option<f64>) -> Result<Self, McError> {
        match alpha {
            None => Ok(StepSize::SampleAverage),
            Some(a) if a > 0.0 && a <= 1.0 => Ok(StepSize::Constant(a)),
            Some(a) => Err(McError::Alpha(a)),
        }
    }
}

/// An environment that can start an episode at a chosen observation: what exploring
/// starts and the value of a single state need (Blackjack's `options={"state": ...}`).
pub trait StartFrom: DiscreteEnv {
    /// What [`StartFrom::start_from`] needs of a start observation, worked out once.
    type Start: Copy;
    /// The start at observation index `obs`, or None if an episode cannot start there.
    fn prepare_start(&self, obs: usize) -> Option<Self::Start>;
    /// Starts an episode, drawing from `rng` what the env's reset option draws.
    fn start_from(&self, start: &Self::Start, rng: &mut Generator) -> Self::State;
}

/// A [`Tabular`] env that can start an episode at a chosen observation, as its reset
/// option does: the env implements this, and [`Task`] of it is then a [`StartFrom`].
pub trait Starts: Tabular {
    /// What [`Starts::start_from`] needs of a start observation, worked out once.
    type Start: Copy + Send + Sync;
    /// The start at observation index `obs`, or None if an episode cannot start there.
    fn prepare_start(p: &Self::Params, obs: usize) -> Option<Self::Start>;
    /// Starts an episode, drawing from `rng` what the env's reset option draws.
    fn start_from(p: &Self::Params, start: &Self::Start, rng: &mut Generator) -> Self::State;
}

impl<E: Starts> StartFrom for Task<E>
where
    E::State: Copy,
{
    type Start = E::Start;

    fn prepare_start(&self, obs: usize) -> Option<E::Start> {
        E::prepare_start(&self.params, obs)
    }

    #[inline(always)]
    fn start_from(&self, start: &E::Start, rng: &mut Generator) -> E::State {
        E::start_from(&self.params, start, rng)
    }
}

/// One step of an episode as the chapter's algorithms keep it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    pub obs: usize,
    pub action: usize,
    pub reward: f64,
    /// `b(A_t | S_t)`, the probability the behaviour policy gave the action (1 on-policy).
    pub prob: f64,
    /// Whether this is the first visit of `(S_t, A_t)` in the episode.
    pub first: bool,
}

/// First-visit bookkeeping: `seen[pair]` holds the number of the last episode that
/// visited the pair.
struct Visits<'a> {
    seen: &'a mut [u64],
    stamp: u64,
    n_actions: usize,
}

/// Plays from `state` until termination (or truncation after `max_steps` steps), with
/// `choose(t, obs)` giving each action and its behaviour probability, marking the first
/// visit of each pair when `visits` is given (every step counts as first otherwise).
#[inline(always)]
fn play_from<E: DiscreteEnv>(
    env: &E,
    mut state: E::State,
    env_rng: &mut Generator,
    max_steps: Option<usize>,
    episode: &mut Vec<Step>,
    mut visits: Option<Visits<'_>>,
    mut choose: impl FnMut(usize, usize) -> (usize, f64),
) {
    episode.clear();
    loop {
        let obs = env.obs_index(&state);
        let (action, prob) = choose(episode.len(), obs);
        let first = match &mut visits {
            Some(v) => {
                let k = obs * v.n_actions + action;
                let first = v.seen[k] != v.stamp;
                v.seen[k] = v.stamp;
                first
            }
            None => true,
        };
        let t = env.step_in_place(&mut state, action, env_rng);
        episode.push(Step { obs, action, reward: t.reward, prob, first });
        if t.terminated || t.truncated || max_steps.is_some_and(|m| episode.len() >= m) {
            break;
        }
    }
}

/// `epsilon_greedy_action` together with the probability it gave the chosen action.
#[inline(always)]
pub fn epsilon_greedy_with_prob(epsilon: f64, q: &[f64], rng: &mut Generator) -> (usize, f64) {
    let n = q.len();
    let base = epsilon / n as f64;
    let greedy = 1.0 - epsilon + base;
    let best = argmax(q);
    let a = rng.choice_index_weighted_by(n, |i| if i == best { greedy } else { base });
    (a, if a == best { greedy } else { base })
}

/// The lecture's epsilon-greedy choice for a fixed epsilon, with NumPy's normalised
/// cumulative sums worked out once for each greedy action: `cdf[best * n + i]` is
/// `(w_0 + ... + w_i) / total`, formed in the order and arithmetic of
/// [`Generator::choice_index_weighted_by`], so a choice gives the same action from the same
/// draw without summing and dividing at every step.
#[derive(Clone, Debug, PartialEq)]
pub struct EpsilonGreedy {
    pub epsilon: f64,
    n: usize,
    cdf: Vec<f64>,
    /// The probability of the greedy action and of each other action.
    greedy: f64,
    base: f64,
}

impl EpsilonGreedy {
    pub fn new(epsilon: f64, n_actions: usize) -> Self {
        let n = n_actions;
        let base = epsilon / n as f64;
        let greedy = 1.0 - epsilon + base;
        let mut cdf = vec![0.0; n * n];
        for best in 0..n {
            let w = |i: usize| if i == best { greedy } else { base };
            let mut total = 0.0;
            for i in 0..n {
                total += w(i);
            }
            let mut acc = 0.0;
            for i in 0..n {
                acc += w(i);
                cdf[best * n + i] = acc / total;
            }
        }
        EpsilonGreedy { epsilon, n, cdf, greedy, base }
    }

    /// The action for the row `q` of action values, and its probability.
    #[inline(always)]
    pub fn act(&self, q: &[f64], rng: &mut Generator) -> (usize, f64) {
        let n = self.n;
        if n == 2 {
            // Two actions (Blackjack's stick and hit): the search is one comparison.
            let best = greedy(&q[..2]);
            let a = usize::from(self.cdf[best * 2] <= rng.random());
            return (a, if a == best { self.greedy } else { self.base });
        }
        let best = argmax(q);
        let u = rng.random();
        let row = &self.cdf[best * n..(best + 1) * n - 1];
        // NumPy's search (side right) gives the first index whose cumulative sum is above
        // `u`. The sums never decrease (non-negative weights added in order, divided by
        // the same positive total), so that index is the number of sums at or below `u`:
        // counted without a jump, the same action. The last sum is total / total = 1
        // (epsilon in [0, 1] keeps the total positive and finite), above every draw, so
        // it is left out and the count stops at `n - 1`.
        let a = row.iter().map(|&c| usize::from(c <= u)).sum::<usize>();
        (a, if a == best { self.greedy } else { self.base })
    }
}

/// Action values estimated from returns, as the on-policy algorithms keep them.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimates {
    pub q: Vec<f64>,
    /// The sum of the returns averaged into each pair (sample averages only).
    pub returns: Vec<f64>,
    /// How many returns each pair has seen.
    pub counts: Vec<f64>,
}

impl Estimates {
    fn new(size: usize, initial: f64) -> Self {
        Estimates { q: vec![initial; size], returns: vec![0.0; size], counts: vec![0.0; size] }
    }

    #[inline(always)]
    fn update(&mut self, k: usize, g: f64, step: StepSize) {
        self.counts[k] += 1.0;
        match step {
            StepSize::SampleAverage => {
                self.returns[k] += g;
                self.q[k] = self.returns[k] / self.counts[k];
            }
            StepSize::Constant(alpha) => self.q[k] += alpha * (g - self.q[k]),
        }
    }

    /// The backward pass of the on-policy boxes: `G <- gamma G + R`, and each (first)
    /// visit's estimate moves towards `G`.
    #[inline(always)]
    fn learn(&mut self, episode: &[Step], n_actions: usize, gamma: f64, step: StepSize) {
        let mut g = 0.0;
        for st in episode.iter().rev() {
            g = gamma * g + st.reward;
            if st.first {
                self.update(st.obs * n_actions + st.action, g, step);
            }
        }
    }
}

/// Monte Carlo ES (exploring starts), the book's Figure 5.2 box.
///
/// Each episode starts at `starts[agent_rng.integers(0, len(starts))]` with the action
/// `agent_rng.integers(0, n_actions)` (those two draws, in that order, are all the agent
/// draws), then follows the greedy policy of Q (`argmax`, ties to the lowest action).
#[derive(Clone, Debug)]
pub struct ExploringStarts<E: StartFrom> {
    pub env: E,
    pub common: Common,
    pub step: StepSize,
    pub first_visit: bool,
    /// Observation indices the episodes start from.
    pub starts: Vec<usize>,
    pub env_rng: Generator,
    pub agent_rng: Generator,
    pub values: Estimates,
    pub episodes: u64,
    prepared: Vec<E::Start>,
    episode: Vec<Step>,
    seen: Vec<u64>,
}

impl<E: StartFrom> ExploringStarts<E> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        env: E,
        common: Common,
        step: StepSize,
        first_visit: bool,
        initial_value: f64,
        starts: Vec<usize>,
        env_rng: Generator,
        agent_rng: Generator,
    ) -> Result<Self, McError> {
        check_gamma(common.gamma)?;
        check_initial(initial_value)?;
        if starts.is_empty() {
            return Err(McError::NoStartStates);
        }
        let prepared =
            starts.iter().map(|&s| env.prepare_start(s).ok_or(McError::Start(s))).collect::<Result<Vec<_>, _>>()?;
        let size = env.n_obs() * env.n_actions();
        Ok(ExploringStarts {
            env,
            common,
            step,
            first_visit,
            starts,
            env_rng,
            agent_rng,
            values: Estimates::new(size, initial_value),
            episodes: 0,
            prepared,
            episode: Vec::new(),
            seen: vec![u64::MAX; size],
        })
    }

    pub fn run(&mut self, n: u64) {
        let n_actions = self.env.n_actions();
        let n_starts = self.prepared.len() as i64;
        // The generators as locals for the loop, so they can stay in registers.
        let (mut env_rng, mut agent_rng) = (self.env_rng, self.agent_rng);
        for _ in 0..n {
            let start = self.prepared[agent_rng.integers(0, n_starts) as usize];
            let first_action = agent_rng.integers(0, n_actions as i64) as usize;
            let state = self.env.start_from(&start, &mut env_rng);
            let q = &self.values.q;
            let visits = self.first_visit.then(|| Visits { seen: &mut self.seen, stamp: self.episodes, n_actions });
            play_from(&self.env, state, &mut env_rng, self.common.max_steps, &mut self.episode, visits, |t, obs| {
                let a = if t == 0 { first_action } else { greedy(&q[obs * n_actions..(obs + 1) * n_actions]) };
                (a, 1.0)
            });
            self.values.learn(&self.episode, n_actions, self.common.gamma, self.step);
            self.episodes += 1;
        }
        (self.env_rng, self.agent_rng) = (env_rng, agent_rng);
    }
}

/// On-policy first-visit MC control for epsilon-soft policies (the book's section 5.4):
/// episodes from the env's own reset, actions epsilon-greedy in Q with a fixed epsilon
/// (the lecture's `epsilon_greedy_action`, one `choice(n, p=...)` per step).
#[derive(Clone, Debug)]
pub struct OnPolicyControl<E: DiscreteEnv> {
    pub env: E,
    pub common: Common,
    pub step: StepSize,
    pub first_visit: bool,
    pub policy: EpsilonGreedy,
    pub env_rng: Generator,
    pub agent_rng: Generator,
    pub values: Estimates,
    pub episodes: u64,
    episode: Vec<Step>,
    seen: Vec<u64>,
}

impl<E: DiscreteEnv> OnPolicyControl<E> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        env: E,
        common: Common,
        step: StepSize,
        first_visit: bool,
        initial_value: f64,
        epsilon: f64,
        env_rng: Generator,
        agent_rng: Generator,
    ) -> Result<Self, McError> {
        check_gamma(common.gamma)?;
        check_initial(initial_value)?;
        check_epsilon(epsilon)?;
        let size = env.n_obs() * env.n_actions();
        let policy = EpsilonGreedy::new(epsilon, env.n_actions());
        Ok(OnPolicyControl {
            env,
            common,
            step,
            first_visit,
            policy,
            env_rng,
            agent_rng,
            values: Estimates::new(size, initial_value),
            episodes: 0,
            episode: Vec::new(),
            seen: vec![u64::MAX; size],
        })
    }

    pub fn run(&mut self, n: u64) {
        let n_actions = self.env.n_actions();
        // The generators as locals for the loop, so they can stay in registers.
        let (mut env_rng, mut agent_rng) = (self.env_rng, self.agent_rng);
        for _ in 0..n {
            let state = self.env.reset(&mut env_rng);
            let (q, policy, agent_rng) = (&self.values.q, &self.policy, &mut agent_rng);
            let visits = self.first_visit.then(|| Visits { seen: &mut self.seen, stamp: self.episodes, n_actions });
            play_from(&self.env, state, &mut env_rng, self.common.max_steps, &mut self.episode, visits, |_, obs| {
                (policy.act(&q[obs * n_actions..(obs + 1) * n_actions], agent_rng).0, 1.0)
            });
            self.values.learn(&self.episode, n_actions, self.common.gamma, self.step);
            self.episodes += 1;
        }
        (self.env_rng, self.agent_rng) = (env_rng, agent_rng);
    }
}

/// How off-policy returns are averaged (the book's section 5.5).
///
/// - `Weighted`: `C <- C + W`, `Q <- Q + (W / C) (G - Q)`, the book's incremental box;
///   a return of weight 0 changes nothing, so the backward pass stops at the first zero
///   ratio, as the book's does.
/// - `Ordinary(step)`: the scaled return `W G` averaged as chapter 2 averages rewards,
///   `N <- N + 1`, `Q <- Q + (1 / N) (W G - Q)` (or a constant `alpha` for `1 / N`). A
///   return of weight 0 still counts (as a 0 in the average), so the pass cannot stop
///   early: the earlier visits of an episode each add a zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Weighting {
    Weighted,
    Ordinary(StepSize),
}

/// The policy an off-policy method follows.
#[derive(Clone, Debug, PartialEq)]
pub enum Behavior {
    /// `agent_rng.integers(0, n_actions)` at each step; `b(a|s) = 1 / n_actions`.
    Uniform,
    /// A row of probabilities per observation: `agent_rng.choice(n, p=row)` at each step.
    Probs(Vec<f64>),
    /// Epsilon-greedy in the current Q (control only), as `epsilon_greedy_action`.
    EpsilonGreedy(EpsilonGreedy),
}

impl Behavior {
    fn check(&self, n_obs: usize, n_actions: usize) -> Result<(), McError> {
        match self {
            Behavior::Uniform => Ok(()),
            Behavior::Probs(p) => check_probability_table("behaviour policy", p, n_obs, n_actions),
            Behavior::EpsilonGreedy(e) => check_epsilon(e.epsilon),
        }
    }

    #[inline(always)]
    fn act(&self, obs: usize, q: &[f64], n_actions: usize, rng: &mut Generator) -> (usize, f64) {
        match self {
            Behavior::Uniform => (rng.integers(0, n_actions as i64) as usize, 1.0 / n_actions as f64),
            Behavior::Probs(p) => {
                let row = &p[obs * n_actions..(obs + 1) * n_actions];
                let a = rng.choice_index_weighted_unchecked(row);
                (a, row[a])
            }
            Behavior::EpsilonGreedy(e) => e.act(&q[obs * n_actions..(obs + 1) * n_actions], rng),
        }
    }
}

/// The policy an off-policy method evaluates or improves.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// `pi(a|s)` for every observation and action (prediction).
    Probs(Vec<f64>),
    /// Greedy in the current Q, ties to the lowest action (control, section 5.7).
    Greedy,
}

/// Off-policy MC prediction (section 5.6, `Target::Probs`) and control (section 5.7,
/// `Target::Greedy`) by importance sampling, incremental as the book's boxes:
///
/// ```text
/// G <- 0, W <- 1
/// for t = T-1, ..., 0:
///     G <- gamma G + R_{t+1}
///     (first visit of (S_t, A_t), or every visit) update Q(S_t, A_t) with G and W
///     W <- W pi(A_t|S_t) / b(A_t|S_t)        (control: pi(S_t) = argmax_a Q(S_t, a) after the update)
///     if W = 0 and weighted: stop
/// ```
///
/// `b(A_t|S_t)` is the probability in force when the action was taken.
#[derive(Clone, Debug)]
pub struct OffPolicyMc<E: DiscreteEnv> {
    pub env: E,
    pub common: Common,
    pub target: Target,
    pub behavior: Behavior,
    pub weighting: Weighting,
    pub first_visit: bool,
    pub env_rng: Generator,
    pub agent_rng: Generator,
    pub q: Vec<f64>,
    /// `C(s, a)`, the cumulative weights (weighted importance sampling).
    pub weights: Vec<f64>,
    /// How many returns each pair has averaged in.
    pub counts: Vec<f64>,
    pub episodes: u64,
    episode: Vec<Step>,
    seen: Vec<u64>,
}

impl<E: DiscreteEnv> OffPolicyMc<E> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        env: E,
        common: Common,
        target: Target,
        behavior: Behavior,
        weighting: Weighting,
        first_visit: bool,
        initial_value: f64,
        env_rng: Generator,
        agent_rng: Generator,
    ) -> Result<Self, McError> {
        check_gamma(common.gamma)?;
        check_initial(initial_value)?;
        let (n_obs, n_actions) = (env.n_obs(), env.n_actions());
        if let Target::Probs(p) = &target {
            check_probability_table("target policy", p, n_obs, n_actions)?;
        }
        behavior.check(n_obs, n_actions)?;
        let size = n_obs * n_actions;
        Ok(OffPolicyMc {
            env,
            common,
            target,
            behavior,
            weighting,
            first_visit,
            env_rng,
            agent_rng,
            q: vec![initial_value; size],
            weights: vec![0.0; size],
            counts: vec![0.0; size],
            episodes: 0,
            episode: Vec::new(),
            seen: vec![u64::MAX; size],
        })
    }

    pub fn run(&mut self, n: u64) {
        let n_actions = self.env.n_actions();
        // The generators as locals for the loop, so they can stay in registers.
        let (mut env_rng, mut agent_rng) = (self.env_rng, self.agent_rng);
        for _ in 0..n {
            let state = self.env.reset(&mut env_rng);
            let (q, behavior, agent_rng) = (&self.q, &self.behavior, &mut agent_rng);
            let visits = self.first_visit.then(|| Visits { seen: &mut self.seen, stamp: self.episodes, n_actions });
            play_from(&self.env, state, &mut env_rng, self.common.max_steps, &mut self.episode, visits, |_, obs| {
                behavior.act(obs, q, n_actions, agent_rng)
            });
            self.learn(n_actions);
            self.episodes += 1;
        }
        (self.env_rng, self.agent_rng) = (env_rng, agent_rng);
    }

    #[inline(always)]
    fn learn(&mut self, n_actions: usize) {
        let gamma = self.common.gamma;
        let mut g = 0.0;
        let mut w = 1.0;
        for st in self.episode.iter().rev() {
            g = gamma * g + st.reward;
            let k = st.obs * n_actions + st.action;
            if st.first {
                self.counts[k] += 1.0;
                match self.weighting {
                    Weighting::Weighted => {
                        self.weights[k] += w;
                        self.q[k] += (w / self.weights[k]) * (g - self.q[k]);
                    }
                    Weighting::Ordinary(step) => {
                        let alpha = match step {
                            StepSize::SampleAverage => 1.0 / self.counts[k],
                            StepSize::Constant(a) => a,
                        };
                        self.q[k] += alpha * (w * g - self.q[k]);
                    }
                }
            }
            let pi = match &self.target {
                Target::Probs(p) => p[k],
                Target::Greedy => {
                    if greedy(&self.q[st.obs * n_actions..(st.obs + 1) * n_actions]) == st.action {
                        1.0
                    } else {
                        0.0
                    }
                }
            };
            w *= pi / st.prob;
            if w == 0.0 && self.weighting == Weighting::Weighted {
                break;
            }
        }
    }
}

/// The value of one state under a target policy, estimated off-policy from episodes that
/// all start there (the book's Figures 5.3 and 5.4), recorded after chosen episodes.
///
/// The weight of the return from step `t` is `rho_{t:T-1}`, the product of
/// `pi(A_k|S_k) / b(A_k|S_k)` for `k = t, ..., T-1` (the first action's ratio included, as
/// for a state value). First visit uses the return from the start, `t = 0`; every visit
/// also the later returns to the start state. Weighted: `C <- C + W`, `V <- V + (W / C)
/// (G - V)` for `W != 0`; ordinary: `N <- N + 1`, `V <- V + (1 / N) (W G - V)`.
#[derive(Clone, Debug)]
pub struct OffPolicyStateValue<E: StartFrom> {
    pub env: E,
    pub common: Common,
    pub start: usize,
    pub target: Vec<f64>,
    pub behavior: Behavior,
    pub weighting: Weighting,
    pub first_visit: bool,
    pub env_rng: Generator,
    pub agent_rng: Generator,
    pub value: f64,
    /// The cumulative weight (weighted) of the returns averaged in.
    pub weight: f64,
    /// How many returns have been averaged in.
    pub count: f64,
    pub episodes: u64,
    /// Episode numbers (1-based, increasing) after which to record the estimate; None
    /// records after every episode.
    pub checkpoints: Option<Vec<u64>>,
    /// The estimates recorded so far.
    pub trajectory: Vec<f64>,
    next_checkpoint: usize,
    prepared: E::Start,
    episode: Vec<Step>,
}

impl<E: StartFrom> OffPolicyStateValue<E> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        env: E,
        common: Common,
        start: usize,
        target: Vec<f64>,
        behavior: Behavior,
        weighting: Weighting,
        first_visit: bool,
        initial_value: f64,
        checkpoints: Option<Vec<u64>>,
        env_rng: Generator,
        agent_rng: Generator,
    ) -> Result<Self, McError> {
        check_gamma(common.gamma)?;
        check_initial(initial_value)?;
        let prepared = env.prepare_start(start).ok_or(McError::Start(start))?;
        let (n_obs, n_actions) = (env.n_obs(), env.n_actions());
        check_probability_table("target policy", &target, n_obs, n_actions)?;
        if matches!(behavior, Behavior::EpsilonGreedy(_)) {
            return Err(McError::LearningBehavior);
        }
        behavior.check(n_obs, n_actions)?;
        Ok(OffPolicyStateValue {
            env,
            common,
            start,
            target,
            behavior,
            weighting,
            first_visit,
            env_rng,
            agent_rng,
            value: initial_value,
            weight: 0.0,
            count: 0.0,
            episodes: 0,
            checkpoints,
            trajectory: Vec::new(),
            next_checkpoint: 0,
            prepared,
            episode: Vec::new(),
        })
    }

    pub fn run(&mut self, n: u64) {
        let n_actions = self.env.n_actions();
        // The generators as locals for the loop, so they can stay in registers.
        let (mut env_rng, mut agent_rng) = (self.env_rng, self.agent_rng);
        for _ in 0..n {
            let state = self.env.start_from(&self.prepared, &mut env_rng);
            let (behavior, agent_rng) = (&self.behavior, &mut agent_rng);
            play_from(&self.env, state, &mut env_rng, self.common.max_steps, &mut self.episode, None, |_, obs| {
                behavior.act(obs, &[], n_actions, agent_rng)
            });
            self.learn(n_actions);
            self.episodes += 1;
            match &self.checkpoints {
                None => self.trajectory.push(self.value),
                Some(at) => {
                    while self.next_checkpoint < at.len() && at[self.next_checkpoint] <= self.episodes {
                        if at[self.next_checkpoint] == self.episodes {
                            self.trajectory.push(self.value);
                        }
                        self.next_checkpoint += 1;
                    }
                }
            }
        }
        (self.env_rng, self.agent_rng) = (env_rng, agent_rng);
    }

    #[inline(always)]
    fn learn(&mut self, n_actions: usize) {
        let gamma = self.common.gamma;
        let mut g = 0.0;
        let mut w = 1.0;
        for (t, st) in self.episode.iter().enumerate().rev() {
            g = gamma * g + st.reward;
            w *= self.target[st.obs * n_actions + st.action] / st.prob;
            if st.obs == self.start && (t == 0 || !self.first_visit) {
                match self.weighting {
                    Weighting::Weighted => {
                        if w != 0.0 {
                            self.count += 1.0;
                            self.weight += w;
                            self.value += (w / self.weight) * (g - self.value);
                        }
                    }
                    Weighting::Ordinary(step) => {
                        self.count += 1.0;
                        let alpha = match step {
                            StepSize::SampleAverage => 1.0 / self.count,
                            StepSize::Constant(a) => a,
                        };
                        self.value += alpha * (w * g - self.value);
                    }
                }
            }
            if w == 0.0 && self.weighting == Weighting::Weighted {
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::blackjack::{self, Blackjack, BlackjackEnv};
    use crate::envs::infinite_variance::{InfiniteVariance, InfiniteVarianceEnv};

    fn stick_at_20() -> Policy {
        Policy::Table((0..blackjack::N_OBS).map(|i| if blackjack::obs_from_index(i).0 >= 20 { 0 } else { 1 }).collect())
    }

    #[test]
    fn chunked_runs_equal_one_run() {
        let common = Common { gamma: 1.0, max_steps: None };
        let mk = || {
            ConstantAlphaControl::new(
                Task::<BlackjackEnv>::new(Blackjack::default()),
                common,
                0.01,
                1.0,
                0.9999,
                0.05,
                Generator::from_seed(1),
                Generator::from_seed(2),
            )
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
        let mut p = McPrediction::new(
            Task::<BlackjackEnv>::new(Blackjack::default()),
            stick_at_20(),
            common,
            false,
            Generator::from_seed(3),
            Generator::from_seed(4),
        );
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
    fn the_precomputed_epsilon_greedy_choice_is_the_lectures() {
        for (epsilon, q) in [
            (0.1, vec![0.0, 1.0]),
            (0.3, vec![2.0, 1.0, 0.5]),
            (1.0, vec![0.0; 4]),
            (0.0, vec![0.0, 3.0]),
            (0.7, vec![1.0, 2.0, 3.0, 4.0, 5.0]),
        ] {
            let table = EpsilonGreedy::new(epsilon, q.len());
            let (mut a, mut b) = (Generator::from_seed(21), Generator::from_seed(21));
            for _ in 0..20_000 {
                assert_eq!(table.act(&q, &mut a), epsilon_greedy_with_prob(epsilon, &q, &mut b));
            }
            assert_eq!(a, b);
        }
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

    // -- chapter 5 ----------------------------------------------------------------------
    use crate::tabular::blackjack_dp;

    const SAB_RULES: blackjack::Rules = blackjack::Rules { natural: false, sab: true };

    fn sab() -> Task<BlackjackEnv> {
        Task::new(Blackjack { rules: SAB_RULES })
    }

    fn common() -> Common {
        Common { gamma: 1.0, max_steps: None }
    }

    fn book_states() -> Vec<usize> {
        let mut out = Vec::new();
        for usable in [false, true] {
            for sum in 12..=21 {
                for d in 1..=10 {
                    out.push(blackjack::obs_index(sum, d, usable));
                }
            }
        }
        out
    }

    fn rngs(seed: u128) -> (Generator, Generator) {
        (Generator::from_seed(seed), Generator::from_seed(seed + 1_000))
    }

    fn es(seed: u128, step: StepSize, first_visit: bool) -> ExploringStarts<Task<BlackjackEnv>> {
        let (e, a) = rngs(seed);
        ExploringStarts::new(sab(), common(), step, first_visit, 0.0, book_states(), e, a).unwrap()
    }

    #[test]
    fn exploring_starts_finds_the_optimal_policy_off_the_near_ties() {
        let mut algo = es(1, StepSize::SampleAverage, true);
        algo.run(400_000);
        let best = blackjack_dp::optimal(SAB_RULES);
        let mut wrong = Vec::new();
        for &obs in &book_states() {
            let q = &algo.values.q[obs * 2..obs * 2 + 2];
            let margin = (best.q[obs * 2] - best.q[obs * 2 + 1]).abs();
            if margin > 0.1 && argmax(q) != best.policy[obs] {
                wrong.push(blackjack::obs_from_index(obs));
            }
        }
        assert!(wrong.is_empty(), "{wrong:?}");
        // Every start state and action was tried.
        assert!(book_states().iter().all(|&o| algo.values.counts[o * 2] > 0.0 && algo.values.counts[o * 2 + 1] > 0.0));
    }

    #[test]
    fn exploring_starts_averages_are_sums_over_counts() {
        let mut algo = es(2, StepSize::SampleAverage, false);
        algo.run(20_000);
        let v = &algo.values;
        for k in 0..v.q.len() {
            if v.counts[k] > 0.0 {
                assert_eq!(v.q[k], v.returns[k] / v.counts[k]);
            } else {
                assert_eq!(v.q[k], 0.0);
            }
        }
    }

    #[test]
    fn chapter_algorithms_resume_exactly() {
        let mut a = es(3, StepSize::Constant(0.05), true);
        a.run(6_000);
        let mut b = es(3, StepSize::Constant(0.05), true);
        b.run(1_000);
        b.run(5_000);
        assert_eq!(a.values, b.values);
        assert_eq!((a.env_rng, a.agent_rng), (b.env_rng, b.agent_rng));

        let on = |seed| {
            let (e, g) = rngs(seed);
            OnPolicyControl::new(sab(), common(), StepSize::SampleAverage, true, 0.0, 0.1, e, g).unwrap()
        };
        let (mut a, mut b) = (on(4), on(4));
        a.run(5_000);
        for _ in 0..5 {
            b.run(1_000);
        }
        assert_eq!(a.values, b.values);

        let value = |seed| {
            let (e, g) = rngs(seed);
            let start = blackjack::obs_index(13, 2, true);
            OffPolicyStateValue::new(
                sab(),
                common(),
                start,
                blackjack_dp::stick_at(20),
                Behavior::Uniform,
                Weighting::Weighted,
                true,
                0.0,
                None,
                e,
                g,
            )
            .unwrap()
        };
        let (mut a, mut b) = (value(5), value(5));
        a.run(3_000);
        b.run(1_000);
        b.run(2_000);
        assert_eq!(a.trajectory, b.trajectory);
        assert_eq!(a.trajectory.len(), 3_000);
    }

    #[test]
    fn on_policy_control_is_near_optimal() {
        let (e, a) = rngs(6);
        let mut algo = OnPolicyControl::new(sab(), common(), StepSize::SampleAverage, true, 0.0, 0.1, e, a).unwrap();
        algo.run(300_000);
        let best = blackjack_dp::optimal(SAB_RULES);
        let agree =
            book_states().iter().filter(|&&o| argmax(&algo.values.q[o * 2..o * 2 + 2]) == best.policy[o]).count();
        assert!(agree >= 170, "{agree} of 200");
    }

    #[test]
    fn weighted_state_value_of_the_book_state_approaches_the_exact_value() {
        let start = blackjack::obs_index(13, 2, true);
        let exact = blackjack_dp::evaluate(SAB_RULES, &blackjack_dp::stick_at(20)).v[start];
        assert!((exact + 0.27726).abs() < 1e-4, "{exact}");
        for weighting in [Weighting::Weighted, Weighting::Ordinary(StepSize::SampleAverage)] {
            let (e, a) = rngs(7);
            let mut algo = OffPolicyStateValue::new(
                sab(),
                common(),
                start,
                blackjack_dp::stick_at(20),
                Behavior::Uniform,
                weighting,
                true,
                0.0,
                Some(vec![10, 1_000, 100_000]),
                e,
                a,
            )
            .unwrap();
            algo.run(100_000);
            assert_eq!(algo.trajectory.len(), 3);
            assert!((algo.value - exact).abs() < 0.02, "{weighting:?}: {} vs {exact}", algo.value);
            assert_eq!(algo.trajectory[2], algo.value);
        }
    }

    #[test]
    fn off_policy_prediction_of_stick_at_20_approaches_the_exact_q() {
        let exact = blackjack_dp::evaluate(SAB_RULES, &blackjack_dp::stick_at(20));
        for weighting in [Weighting::Weighted, Weighting::Ordinary(StepSize::SampleAverage)] {
            let (e, a) = rngs(8);
            let target = Target::Probs(blackjack_dp::stick_at(20));
            let mut algo =
                OffPolicyMc::new(sab(), common(), target, Behavior::Uniform, weighting, false, 0.0, e, a).unwrap();
            algo.run(300_000);
            // Pairs seen often: sticking on 20 against a 10, hitting 15 against a 7.
            for (s, d, u, act) in [(20, 10, false, 0), (15, 7, false, 1)] {
                let k = blackjack::obs_index(s, d, u) * 2 + act;
                assert!(
                    (algo.q[k] - exact.q[k]).abs() < 0.05,
                    "{weighting:?} {:?}: {} vs {}",
                    (s, d, u, act),
                    algo.q[k],
                    exact.q[k]
                );
            }
        }
    }

    #[test]
    fn ordinary_sampling_counts_zero_weight_returns_and_weighted_stops_at_them() {
        // Target "always stick", behaviour uniform: every hit before the last action has
        // weight 0. Weighted stops there; ordinary still counts each as a zero.
        let target = Target::Probs((0..blackjack::N_OBS).flat_map(|_| [1.0, 0.0]).collect());
        let mk = |w| {
            let (e, a) = rngs(9);
            OffPolicyMc::new(sab(), common(), target.clone(), Behavior::Uniform, w, false, 0.0, e, a).unwrap()
        };
        let (mut weighted, mut ordinary) = (mk(Weighting::Weighted), mk(Weighting::Ordinary(StepSize::SampleAverage)));
        weighted.run(5_000);
        ordinary.run(5_000);
        let total = |v: &[f64]| v.iter().sum::<f64>();
        assert!(total(&ordinary.counts) > total(&weighted.counts));
        // The same episodes were played.
        assert_eq!(weighted.env_rng, ordinary.env_rng);
        assert!(weighted.weights.iter().zip(&weighted.counts).all(|(c, n)| (*c > 0.0) == (*n > 0.0)));
    }

    #[test]
    fn off_policy_control_with_weighted_sampling_is_near_optimal() {
        let best = blackjack_dp::optimal(SAB_RULES);
        for behavior in [Behavior::EpsilonGreedy(EpsilonGreedy::new(0.3, 2)), Behavior::Uniform] {
            let (e, a) = rngs(10);
            let mut algo = OffPolicyMc::new(
                sab(),
                common(),
                Target::Greedy,
                behavior.clone(),
                Weighting::Weighted,
                false,
                0.0,
                e,
                a,
            )
            .unwrap();
            algo.run(300_000);
            let agree = book_states().iter().filter(|&&o| argmax(&algo.q[o * 2..o * 2 + 2]) == best.policy[o]).count();
            assert!(agree >= 170, "{behavior:?}: {agree} of 200");
        }
    }

    #[test]
    fn infinite_variance_weighted_estimate_is_exactly_one_once_a_left_episode_ends() {
        let left = vec![1.0, 0.0, 1.0, 0.0];
        let (e, a) = rngs(11);
        let mut w = OffPolicyStateValue::new(
            Task::<InfiniteVarianceEnv>::new(InfiniteVariance),
            common(),
            0,
            left.clone(),
            Behavior::Uniform,
            Weighting::Weighted,
            true,
            0.0,
            None,
            e,
            a,
        )
        .unwrap();
        w.run(2_000);
        let first = w.trajectory.iter().position(|&v| v != 0.0).unwrap();
        assert!(w.trajectory[first..].iter().all(|&v| v == 1.0));
        let (e, a) = rngs(11);
        let mut o = OffPolicyStateValue::new(
            Task::<InfiniteVarianceEnv>::new(InfiniteVariance),
            common(),
            0,
            left,
            Behavior::Uniform,
            Weighting::Ordinary(StepSize::SampleAverage),
            true,
            0.0,
            None,
            e,
            a,
        )
        .unwrap();
        o.run(2_000);
        // Ordinary sampling: the average of 2^T (all-left episodes) and 0s, never negative.
        assert!(o.trajectory.iter().all(|&v| v >= 0.0));
        assert_eq!(o.count, 2_000.0);
        assert_eq!(w.env_rng, o.env_rng);
    }

    #[test]
    fn bad_settings_are_refused_with_their_values() {
        let (e, a) = rngs(12);
        let bad_gamma = Common { gamma: 1.5, max_steps: None };
        assert_eq!(
            ExploringStarts::new(sab(), bad_gamma, StepSize::SampleAverage, true, 0.0, book_states(), e, a).err(),
            Some(McError::Gamma(1.5))
        );
        let bust = blackjack::obs_index(25, 3, false);
        let err = ExploringStarts::new(sab(), common(), StepSize::SampleAverage, true, 0.0, vec![bust], e, a).err();
        assert_eq!(err, Some(McError::Start(bust)));
        assert_eq!(
            ExploringStarts::new(sab(), common(), StepSize::SampleAverage, true, 0.0, vec![], e, a).err(),
            Some(McError::NoStartStates)
        );
        assert_eq!(StepSize::new(Some(0.0)), Err(McError::Alpha(0.0)));
        let short = Target::Probs(vec![0.5; 3]);
        assert!(matches!(
            OffPolicyMc::new(sab(), common(), short, Behavior::Uniform, Weighting::Weighted, false, 0.0, e, a).err(),
            Some(McError::TableLength { .. })
        ));
        let mut skewed = blackjack_dp::stick_at(20);
        skewed[7] = 0.7;
        let err = OffPolicyMc::new(
            sab(),
            common(),
            Target::Greedy,
            Behavior::Probs(skewed),
            Weighting::Weighted,
            false,
            0.0,
            e,
            a,
        )
        .err();
        assert!(matches!(err, Some(McError::Probabilities { obs: 3, .. })), "{err:?}");
        assert!(OnPolicyControl::new(sab(), common(), StepSize::SampleAverage, true, f64::NAN, 0.1, e, a).is_err());
        assert!(OnPolicyControl::new(sab(), common(), StepSize::SampleAverage, true, 0.0, 1.1, e, a).is_err());
        let err = OffPolicyStateValue::new(
            sab(),
            common(),
            blackjack::obs_index(13, 2, true),
            blackjack_dp::stick_at(20),
            Behavior::EpsilonGreedy(EpsilonGreedy::new(0.1, 2)),
            Weighting::Weighted,
            true,
            0.0,
            None,
            e,
            a,
        )
        .err();
        assert_eq!(err, Some(McError::LearningBehavior));
    }
}
