//! Fixed-lag smoothing of the guaranteed boxes (non-causal: the box at `t` uses the measurements
//! up to `t + lag`).
//!
//! The causal tracker leaves, at every correction `k` of a drone, a box `Bₖ` at time `tₖ` that
//! holds the truth under its assumptions. The position at `t` lies within the speed bound of the
//! position at any later `tₖ` as well as any earlier one, so the box at `t` is carried backwards
//! from the corrections in `(t, t + lag]`: `Sₖ = Bₖ ∩ grow(Sₖ₊₁, tₖ₊₁ − tₖ)`, and each range of
//! a correction that needed no outlier (`q = 0`) is applied again to the narrower `Sₖ` (the
//! causal box already assumed it right). With cooperation, a second sweep applies each
//! inter-drone range again with the neighbour's smoothed box of the first sweep at that instant.
//! The box at `t` is the last causal correction's `S` carried forward to `t`, intersected with
//! the next one's carried back. An empty intersection (an assumption failed) falls back to the
//! causal box, so the smoothed box is never wider than the causal one and never empty.

use setloc_ctc::{Contractor, CtcDist, Term};
use setloc_interval::{Interval, IntervalBox};
use setloc_track::TrackerOptions;

/// The other end of a range re-applied by the smoother.
#[derive(Clone, Copy, Debug)]
pub enum RingEnd {
    /// A fixed anchor.
    Anchor([f64; 3]),
    /// Drone `j`'s correction `k` of the same range (its box then).
    Drone {
        /// The neighbour.
        j: usize,
        /// The neighbour's correction of the same range.
        k: usize,
    },
}

/// One causal correction of a drone, as the smoother needs it.
#[derive(Clone, Copy, Debug)]
pub struct Node {
    /// Its time (s).
    pub t: f64,
    /// The causal box after it.
    pub state: [Interval; 3],
    /// Its range, when the correction was one and needed no outlier (`q = 0`).
    pub ring: Option<(RingEnd, Interval)>,
}

/// The smoother's buffers (one per drone), reused across evaluation instants.
#[derive(Debug, Default)]
pub struct Smoother {
    /// Per drone, the first swept node and the smoothed boxes from it on.
    first: Vec<usize>,
    swept: Vec<Vec<[Interval; 3]>>,
    previous: Vec<Vec<[Interval; 3]>>,
    scratch: Option<IntervalBox>,
}

fn meet(a: &[Interval; 3], b: &[Interval; 3]) -> [Interval; 3] {
    [a[0] & b[0], a[1] & b[1], a[2] & b[2]]
}

fn empty(b: &[Interval; 3]) -> bool {
    b.iter().any(|i| i.is_empty())
}

impl Smoother {
    /// The smoothed boxes of every drone at `t` (one per drone, `out[i]`), using the
    /// corrections up to `t + lag` (the flight volume where a drone has none yet).
    pub fn boxes_at(
        &mut self,
        nodes: &[Vec<Node>],
        params: &TrackerOptions,
        t: f64,
        lag: f64,
        cooperation: bool,
        out: &mut Vec<[Interval; 3]>,
    ) {
        let n = nodes.len();
        self.first.resize(n, 0);
        self.swept.resize_with(n, Vec::new);
        self.previous.resize_with(n, Vec::new);
        let sweeps = if cooperation { 2 } else { 1 };
        for sweep in 0..sweeps {
            std::mem::swap(&mut self.swept, &mut self.previous);
            for i in 0..n {
                self.sweep(nodes, params, i, t, lag, sweep > 0);
            }
        }
        out.clear();
        for (i, ns) in nodes.iter().enumerate() {
            let causal_k = ns.partition_point(|nd| nd.t <= t);
            let causal = match causal_k.checked_sub(1) {
                Some(k) => meet(&params.speed.grow(&ns[k].state, ns[k].t, t), &params.prior),
                None => params.prior,
            };
            let s = &self.swept[i];
            let f = self.first[i];
            let mut b = causal;
            // The last correction at or before `t`, carried forward, and the next one, carried
            // back (each already holds the later ones).
            if let Some(k) = causal_k
                .checked_sub(1)
                .filter(|&k| k >= f && k - f < s.len())
            {
                b = meet(&b, &params.speed.grow(&s[k - f], ns[k].t, t));
            }
            if causal_k >= f && causal_k - f < s.len() {
                b = meet(&b, &params.speed.grow(&s[causal_k - f], ns[causal_k].t, t));
            }
            out.push(if empty(&b) { causal } else { b });
        }
    }

    /// One backward sweep of drone `i` over its corrections from the last one at or before `t`
    /// to the last one at or before `t + lag`; with `coop`, the inter-drone ranges use the
    /// previous sweep's boxes.
    fn sweep(
        &mut self,
        nodes: &[Vec<Node>],
        params: &TrackerOptions,
        i: usize,
        t: f64,
        lag: f64,
        coop: bool,
    ) {
        let ns = &nodes[i];
        let first = ns.partition_point(|nd| nd.t <= t).saturating_sub(1);
        let last = ns.partition_point(|nd| nd.t <= t + lag);
        self.first[i] = first;
        let mut swept = std::mem::take(&mut self.swept[i]);
        swept.clear();
        if first >= last {
            self.swept[i] = swept;
            return;
        }
        swept.resize(last - first, [Interval::EMPTY; 3]);
        let mut later: Option<(f64, [Interval; 3])> = None;
        for k in (first..last).rev() {
            let nd = &ns[k];
            let mut s = match later {
                Some((tl, sl)) => meet(&nd.state, &params.speed.grow(&sl, tl, nd.t)),
                None => nd.state,
            };
            if empty(&s) {
                s = nd.state;
            }
            self.ring(nodes, nd, coop, &mut s);
            swept[k - first] = s;
            later = Some((nd.t, s));
        }
        self.swept[i] = swept;
    }

    /// `s` contracted by the range of `nd` (if it has one, and unless that empties it).
    fn ring(&mut self, nodes: &[Vec<Node>], nd: &Node, coop: bool, s: &mut [Interval; 3]) {
        let Some((end, rho)) = nd.ring else {
            return;
        };
        let centre = match end {
            RingEnd::Anchor(a) => a.map(Interval::point),
            RingEnd::Drone { j, k: kj } if coop => {
                let (f, p) = (self.first[j], &self.previous[j]);
                if kj >= f && kj - f < p.len() {
                    p[kj - f]
                } else {
                    nodes[j][kj].state
                }
            }
            RingEnd::Drone { j, k: kj } => nodes[j][kj].state,
        };
        let scratch = self.scratch.get_or_insert_with(|| IntervalBox::entire(3));
        for d in 0..3 {
            scratch[d] = s[d];
        }
        CtcDist::new(
            [Term::Dim(0), Term::Dim(1), Term::Dim(2)],
            centre.map(Term::Const),
            Term::Const(rho),
        )
        .contract(scratch);
        if !scratch.is_empty() {
            *s = [scratch[0], scratch[1], scratch[2]];
        }
    }
}
