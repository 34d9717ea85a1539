//! [`Tape::enclose`]: range enclosures by the natural extension and the mean-value form.

use super::Tape;
use setloc_interval::Interval;

impl Tape {
    /// Enclosures of the outputs' ranges over the box `x` (one per output, in order): the
    /// natural extension intersected with the mean-value form `f(m) + ∇f([x])·([x] − m)` at the
    /// midpoint `m`. Both contain the range, hence so does their intersection; on a narrow box
    /// the mean-value form overestimates only to second order in the width, where the natural
    /// extension pays for every repeated variable. Allocates: meant for set-up, not hot loops.
    ///
    /// ```
    /// use setloc_ctc::{Expr, internal::Tape};
    /// use setloc_interval::Interval;
    /// let x = Expr::var(0);
    /// let t = Tape::compile(&[&x * (Expr::constant(1.0) - &x)], 1);
    /// let r = t.enclose(&[Interval::new(0.2, 0.21)])[0];
    /// // The natural extension gives [0.158, 0.168]; the true range is [0.16, 0.1659].
    /// assert!(r.inf() > 0.1599 && r.sup() < 0.1661);
    /// ```
    pub fn enclose(&self, x: &[Interval]) -> Vec<Interval> {
        assert_eq!(x.len(), self.n_vars, "box and tape dimensions differ");
        let mut vals = self.workspace();
        vals.load(x);
        let mut grads = self.grad_workspace();
        self.forward_grad_sparse(&mut vals, &mut grads);
        let mut mid_vals = self.workspace();
        for (i, xi) in x.iter().enumerate() {
            mid_vals.set(i, Interval::point(xi.mid()));
        }
        self.forward(&mut mid_vals);
        self.outputs
            .iter()
            .map(|&o| {
                let o = o as usize;
                let natural = vals.get(o);
                let (vars, p0) = self.grad_row(o);
                let mut centred = mid_vals.get(o);
                for (k, &v) in vars.iter().enumerate() {
                    let v = v as usize;
                    centred += grads[p0 + k] * (x[v] - x[v].mid());
                }
                // An unbounded gradient (or f(m)) makes the centred form the whole line, and
                // the intersection the natural extension: still an enclosure.
                if centred.is_empty() {
                    natural
                } else {
                    natural & centred
                }
            })
            .collect()
    }
}
