//! Sub-envs in groups of equal parameters.
//!
//! A [`Batch`] has one env (one set of parameters) for all its sub-envs. So that sub-envs
//! can have parameters of their own (Gymnasium's `set_attr("gravity", [...])`), [`Groups`]
//! keeps one batch per distinct set of parameters, each holding the sub-envs that have it.
//! Normally there is one group, holding every sub-env in order, and a step is that batch's
//! step; with several, each group's batch is stepped in turn and buffers are gathered in
//! sub-env order.

use super::{AutoresetMode, Batch, BatchError, Outputs, Pool, Slot, VecEnv};
use crate::rng::Generator;
use std::borrow::Cow;

/// One sub-env's rows of a batch's buffers, as it moves from one group to another.
pub struct Row<E: VecEnv> {
    /// `ended` is true also for a sub-env blocked in [`Groups::blocked`].
    pub slot: Slot,
    pub rng: Option<Generator>,
    pub state: E::State,
    pub obs: Vec<E::Obs>,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub info: E::Info,
    pub info_from_reset: bool,
    pub final_obs: Vec<E::Obs>,
    pub final_info: E::Info,
}

/// The sub-envs of one env kind, in one batch per distinct env (set of parameters).
pub struct Groups<E: VecEnv> {
    pub batches: Vec<Batch<E>>,
    /// The sub-envs of each group, in increasing order: `members[g][j]` is sub-env `j` of
    /// batch `g`. With one group it is `0..n`.
    pub members: Vec<Vec<usize>>,
    /// Where each sub-env is: `(group, index in the group)`.
    pub place: Vec<(usize, usize)>,
    /// Autoreset disabled: the sub-env had ended when it was moved into its group. A fresh
    /// batch cannot be told so (it counts its ended sub-envs as they end), so the groups
    /// refuse to step it themselves until it is reset.
    pub blocked: Vec<bool>,
    pub any_blocked: bool,
    /// A state is held for the sub-env (from a reset, or given before its first one).
    pub has_state: Vec<bool>,
    pub mode: AutoresetMode,
    pub limit: Option<u64>,
}

impl<E: VecEnv + Clone + PartialEq> Groups<E> {
    pub fn new(env: E, n: usize, mode: AutoresetMode, limit: Option<u64>) -> Self {
        Groups {
            batches: vec![Batch::new(env, n, mode, limit)],
            members: vec![(0..n).collect()],
            place: (0..n).map(|i| (0, i)).collect(),
            blocked: vec![false; n],
            any_blocked: false,
            has_state: vec![false; n],
            mode,
            limit,
        }
    }

    pub fn len(&self) -> usize {
        self.place.len()
    }

    pub fn is_empty(&self) -> bool {
        self.place.is_empty()
    }

    /// The batch holding every sub-env, in order, when there is one group.
    pub fn whole(&self) -> Option<&Batch<E>> {
        if self.batches.len() == 1 {
            self.batches.first()
        } else {
            None
        }
    }

    /// Sub-env `i`'s batch and its index there.
    pub fn at(&self, i: usize) -> (&Batch<E>, usize) {
        let (g, j) = self.place[i];
        (&self.batches[g], j)
    }

    pub fn rng_mut(&mut self, i: usize) -> &mut Option<Generator> {
        let (g, j) = self.place[i];
        &mut self.batches[g].rngs[j]
    }

    /// A buffer of `width` elements a sub-env, in sub-env order (borrowed with one group).
    /// Rows a buffer lacks (the final buffers outside SameStep) are defaults.
    pub fn gather<'a, T: Copy + Default>(&'a self, width: usize, f: impl Fn(&'a Batch<E>) -> &'a [T]) -> Cow<'a, [T]> {
        if let Some(b) = self.whole() {
            let buf = f(b);
            if buf.len() == self.len() * width {
                return Cow::Borrowed(buf);
            }
        }
        let mut out = Vec::with_capacity(self.len() * width);
        for &(g, j) in &self.place {
            match f(&self.batches[g]).get(j * width..(j + 1) * width) {
                Some(row) => out.extend_from_slice(row),
                None => out.extend(std::iter::repeat_n(T::default(), width)),
            }
        }
        Cow::Owned(out)
    }

    /// Sub-env `i`'s value of a per-sub-env quantity of its batch.
    pub fn each<T>(&self, f: impl Fn(&Batch<E>, usize) -> T) -> Vec<T> {
        self.place.iter().map(|&(g, j)| f(&self.batches[g], j)).collect()
    }

    /// `Batch::reset` over the groups, with `mask` in sub-env order.
    pub fn reset(&mut self, mask: Option<&[bool]>, options: &E::Options) -> Result<(), BatchError> {
        let n = self.len();
        if let Some(m) = mask {
            if m.len() != n {
                return Err(BatchError::Length { what: "reset_mask", expected: n, got: m.len() });
            }
        }
        if self.batches.len() == 1 {
            self.batches[0].reset(mask, options)?;
        } else {
            for (b, members) in self.batches.iter_mut().zip(&self.members) {
                let local: Option<Vec<bool>> = mask.map(|m| members.iter().map(|&i| m[i]).collect());
                b.reset(local.as_deref(), options).map_err(|e| globalize(e, members))?;
            }
        }
        for i in 0..n {
            if mask.is_none_or(|m| m[i]) {
                self.blocked[i] = false;
                self.has_state[i] = true;
            }
        }
        self.any_blocked = self.blocked.iter().any(|&b| b);
        Ok(())
    }

    /// What `Batch::step` refuses, over all groups and in sub-env order, so that no group
    /// is stepped when another would refuse.
    pub fn check(&self) -> Result<(), BatchError> {
        for (i, &(g, j)) in self.place.iter().enumerate() {
            let s = &self.batches[g].slots[j];
            if !s.started {
                return Err(BatchError::NotReset { index: i });
            }
            if self.mode == AutoresetMode::Disabled && (s.ended || self.blocked[i]) {
                return Err(BatchError::Ended { index: i });
            }
        }
        Ok(())
    }

    /// `Batch::step` over the groups, with `actions` in sub-env order.
    pub fn step(&mut self, actions: &[E::Action]) -> Result<(), BatchError> {
        let n = self.len();
        if actions.len() != n {
            return Err(BatchError::Length { what: "actions", expected: n, got: actions.len() });
        }
        if self.batches.len() == 1 && !self.any_blocked {
            return self.batches[0].step(actions);
        }
        self.check()?;
        for (b, members) in self.batches.iter_mut().zip(&self.members) {
            let local: Vec<E::Action> = members.iter().map(|&i| actions[i]).collect();
            b.step(&local).map_err(|e| globalize(e, members))?;
        }
        Ok(())
    }

    /// [`Groups::step`] that also writes the results into `out` in sub-env order: by the
    /// batch's own step with one group, else copied once every group has stepped.
    pub fn step_into(&mut self, actions: &[E::Action], out: Outputs<'_, E>) -> Result<(), BatchError> {
        if self.batches.len() == 1 && !self.any_blocked {
            return self.batches[0].step_into(actions, Pool::global(), Some(out));
        }
        self.step(actions)?;
        out.write(
            &self.gather(E::OBS_LEN, |b| b.obs.as_slice()),
            &self.gather(1, |b| b.rewards.as_slice()),
            &self.gather(1, |b| b.terminated.as_slice()),
            &self.gather(1, |b| b.truncated.as_slice()),
        );
        Ok(())
    }

    /// Sub-env `i`'s rows.
    pub fn row(&self, i: usize) -> Row<E> {
        let l = E::OBS_LEN;
        let (b, j) = self.at(i);
        let mut slot = b.slots[j];
        slot.ended |= self.blocked[i];
        Row {
            slot,
            rng: b.rngs[j],
            state: b.states[j],
            obs: b.obs[j * l..(j + 1) * l].to_vec(),
            reward: b.rewards[j],
            terminated: b.terminated[j],
            truncated: b.truncated[j],
            info: b.infos[j],
            info_from_reset: b.info_from_reset[j],
            final_obs: b.final_obs.get(j * l..(j + 1) * l).map(|r| r.to_vec()).unwrap_or_default(),
            final_info: b.final_infos.get(j).copied().unwrap_or_default(),
        }
    }

    /// Puts every sub-env `i` into the group of `envs[i]`, with the rows `rows[i]`.
    pub fn rebuild(&mut self, envs: &[E], rows: &[Row<E>]) {
        let n = self.len();
        let l = E::OBS_LEN;
        let mut kinds: Vec<E> = Vec::new();
        let mut members: Vec<Vec<usize>> = Vec::new();
        for (i, env) in envs.iter().enumerate() {
            match kinds.iter().position(|k| k == env) {
                Some(g) => members[g].push(i),
                None => {
                    kinds.push(env.clone());
                    members.push(vec![i]);
                }
            }
        }
        let mut batches = Vec::with_capacity(kinds.len());
        let mut place = vec![(0, 0); n];
        for (g, (env, ms)) in kinds.into_iter().zip(&members).enumerate() {
            let mut b = Batch::new(env, ms.len(), self.mode, self.limit);
            // The started sub-envs go through a reset, so that the batch counts them itself;
            // all their rows are then overwritten.
            let started: Vec<bool> = ms.iter().map(|&i| rows[i].slot.started).collect();
            if started.iter().any(|&s| s) {
                // Cannot fail: the mask has the batch's length.
                let _ = b.reset(Some(&started), &E::Options::default());
            }
            for (j, &i) in ms.iter().enumerate() {
                let r = &rows[i];
                place[i] = (g, j);
                b.slots[j].elapsed = r.slot.elapsed;
                if self.mode == AutoresetMode::Disabled {
                    self.blocked[i] = r.slot.ended && r.slot.started;
                } else {
                    b.slots[j].ended = r.slot.ended;
                    self.blocked[i] = false;
                }
                b.rngs[j] = r.rng;
                b.states[j] = r.state;
                b.obs[j * l..(j + 1) * l].copy_from_slice(&r.obs);
                b.rewards[j] = r.reward;
                b.terminated[j] = r.terminated;
                b.truncated[j] = r.truncated;
                b.infos[j] = r.info;
                b.info_from_reset[j] = r.info_from_reset;
                if let (Some(dst), Some(fi)) = (b.final_obs.get_mut(j * l..(j + 1) * l), b.final_infos.get_mut(j)) {
                    if r.final_obs.len() == l {
                        dst.copy_from_slice(&r.final_obs);
                    }
                    *fi = r.final_info;
                }
            }
            batches.push(b);
        }
        self.batches = batches;
        self.members = members;
        self.place = place;
        self.any_blocked = self.blocked.iter().any(|&b| b);
    }
}

/// A group's error with the sub-env's index in the whole batch.
pub fn globalize(e: BatchError, members: &[usize]) -> BatchError {
    match e {
        BatchError::NotReset { index } => BatchError::NotReset { index: members.get(index).copied().unwrap_or(index) },
        BatchError::Ended { index } => BatchError::Ended { index: members.get(index).copied().unwrap_or(index) },
        e => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::cartpole::CartPole;

    #[test]
    fn sub_envs_with_their_own_parameters_step_as_their_own_batches() {
        let n = 6;
        let mut g = Groups::new(CartPole::default(), n, AutoresetMode::NextStep, Some(40));
        for i in 0..n {
            *g.rng_mut(i) = Some(Generator::from_seed(i as u128));
        }
        g.reset(None, &None).unwrap();
        // Odd sub-envs get a lower gravity.
        let mut moon = CartPole::default();
        moon.params.gravity = 1.6;
        let envs: Vec<CartPole> = (0..n).map(|i| if i % 2 == 1 { moon } else { CartPole::default() }).collect();
        let rows: Vec<Row<CartPole>> = (0..n).map(|i| g.row(i)).collect();
        g.rebuild(&envs, &rows);
        assert_eq!(g.batches.len(), 2);
        // Each sub-env alone, with its own parameters and generator.
        let mut alone: Vec<Batch<CartPole>> = (0..n)
            .map(|i| {
                let mut b = Batch::new(envs[i], 1, AutoresetMode::NextStep, Some(40));
                b.rngs[0] = Some(Generator::from_seed(i as u128));
                b.reset(None, &None).unwrap();
                b
            })
            .collect();
        for t in 0..100 {
            let actions: Vec<u8> = (0..n).map(|i| ((t + i) % 2) as u8).collect();
            g.step(&actions).unwrap();
            for (i, b) in alone.iter_mut().enumerate() {
                b.step(&actions[i..=i]).unwrap();
                let obs = g.gather(4, |b| b.obs.as_slice());
                assert_eq!(&obs[i * 4..(i + 1) * 4], &b.obs[..], "sub-env {i}, step {t}");
            }
        }
    }
}
