//! The cases a run still has to compute, taken batch by batch from the case set without
//! listing them: in case order, or seed by seed when a confidence target runs in rounds.

use super::signals::{caught, check, CHECK_EVERY};
use crate::scenario::{Case, CaseSet};
use std::collections::HashSet;

pub(super) struct Todo<'a> {
    cases: &'a CaseSet,
    /// Matrix indices of the cases already committed (by the run this one resumes).
    done: HashSet<u64>,
    /// With rounds, the positions still to do in (seed, position) order; without, none: the
    /// positions are walked in case order.
    by_seed: Option<Vec<usize>>,
    next: usize,
    remaining: usize,
    /// The cursor before the last `take`, for `untake`.
    before_take: (usize, usize),
}

impl<'a> Todo<'a> {
    pub(super) fn new(
        cases: &'a CaseSet,
        done: HashSet<u64>,
        by_seed: bool,
    ) -> crate::error::Result<Self> {
        let remaining = cases.len() - done.len();
        let by_seed = by_seed.then(|| {
            let m = cases.matrix();
            let mut order: Vec<(u64, usize)> = (0..cases.len())
                .take_while(|k| k % CHECK_EVERY != 0 || caught().is_none())
                .map(|k| (cases.index(k), k))
                .filter(|(i, _)| !done.contains(i))
                .map(|(i, k)| (m.seed_of(i), k))
                .collect();
            order.sort_unstable();
            order.into_iter().map(|(_, k)| k).collect()
        });
        check()?;
        Ok(Todo {
            cases,
            done,
            by_seed,
            next: 0,
            remaining,
            before_take: (0, remaining),
        })
    }

    /// Cases not yet taken.
    pub(super) fn remaining(&self) -> usize {
        self.remaining
    }

    /// The next case to take: its position in the case set and its matrix index.
    fn peek(&mut self) -> Option<(usize, u64)> {
        match &self.by_seed {
            Some(order) => order.get(self.next).map(|&k| (k, self.cases.index(k))),
            None => {
                while self.next < self.cases.len() {
                    let i = self.cases.index(self.next);
                    if !self.done.contains(&i) {
                        return Some((self.next, i));
                    }
                    self.next += 1;
                }
                None
            }
        }
    }

    /// The seed of the next case, if any is left.
    pub(super) fn next_seed(&mut self) -> Option<u64> {
        let m = self.cases.matrix().clone();
        self.peek().map(|(_, i)| m.seed_of(i))
    }

    /// Up to `n` cases, stopping before the first of a seed above `max_seed`; with the position
    /// of the first, which names the batch.
    pub(super) fn take(&mut self, n: usize, max_seed: Option<u64>) -> (usize, Vec<Case>) {
        let m = self.cases.matrix().clone();
        self.before_take = (self.next, self.remaining);
        let mut first = None;
        let mut batch = Vec::with_capacity(n.min(self.remaining));
        while batch.len() < n {
            let Some((k, i)) = self.peek() else { break };
            if max_seed.is_some_and(|s| m.seed_of(i) > s) {
                break;
            }
            first.get_or_insert(k);
            batch.push(m.case(i));
            self.next += 1;
            self.remaining -= 1;
        }
        (first.unwrap_or(0), batch)
    }

    /// Puts the last batch taken back, to be taken again (on another backend).
    pub(super) fn untake(&mut self) {
        (self.next, self.remaining) = self.before_take;
    }
}
