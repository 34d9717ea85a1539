//! [`Subpaving`]: the paver's result, a list of boxes and their hull.

use setloc_interval::IntervalBox;

/// Counters of one paving.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PaveStats {
    /// Contractor calls.
    pub contractions: usize,
    /// Bisections.
    pub bisections: usize,
    /// The box budget stopped the paving: the boxes not yet processed are kept as they were
    /// (wider than eps, uncontracted since their parent's contraction), so the subpaving still
    /// encloses the set, only more coarsely.
    pub budget_stopped: bool,
}

/// An outer approximation of a set: boxes (non-overlapping interiors) and their hull.
#[derive(Clone, Debug, PartialEq)]
pub struct Subpaving {
    boxes: Vec<IntervalBox>,
    hull: IntervalBox,
    /// Counters of the paving that produced it.
    pub stats: PaveStats,
}

impl Subpaving {
    /// A subpaving of `n`-dimensional boxes (the empty ones are dropped).
    pub fn from_boxes(n: usize, boxes: Vec<IntervalBox>, stats: PaveStats) -> Self {
        let boxes: Vec<IntervalBox> = boxes.into_iter().filter(|b| !b.is_empty()).collect();
        let mut hull = IntervalBox::entire(n);
        hull.set_empty();
        for b in &boxes {
            hull.hull_with(b);
        }
        Subpaving { boxes, hull, stats }
    }

    /// The boxes.
    pub fn boxes(&self) -> &[IntervalBox] {
        &self.boxes
    }

    /// Iterator over the boxes.
    pub fn iter(&self) -> std::slice::Iter<'_, IntervalBox> {
        self.boxes.iter()
    }

    /// Number of boxes.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// True if the set is empty (no box).
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// Bounding box of all boxes (an empty box if there is none).
    pub fn hull(&self) -> &IntervalBox {
        &self.hull
    }

    /// True if some box contains the point.
    pub fn contains(&self, p: &[f64]) -> bool {
        self.boxes.iter().any(|b| b.contains(p))
    }

    /// Projection on the dimensions `dims` (boxes may then overlap).
    pub fn project(&self, dims: &[usize]) -> Subpaving {
        let boxes = self.boxes.iter().map(|b| b.project(dims)).collect();
        Subpaving::from_boxes(dims.len(), boxes, self.stats)
    }

    /// Keeps the boxes for which `f` returns true after it possibly narrowed them; recomputes
    /// the hull. Used to contract a subpaving box by box.
    pub fn retain_mut(&mut self, mut f: impl FnMut(&mut IntervalBox) -> bool) {
        self.boxes.retain_mut(|b| f(b) && !b.is_empty());
        self.recompute_hull();
    }

    /// Keeps the first `len` boxes (all of them if there are fewer); recomputes the hull.
    pub fn truncate(&mut self, len: usize) {
        self.boxes.truncate(len);
        self.recompute_hull();
    }

    /// Appends the boxes of `other` (same dimension), whose hull widens this one's; the
    /// result is budget-stopped if either was.
    pub fn append(&mut self, other: &Subpaving) {
        self.boxes.extend(other.boxes.iter().cloned());
        self.hull.hull_with(&other.hull);
        self.stats.budget_stopped |= other.stats.budget_stopped;
    }

    /// True if a box budget stopped the paving (see [`PaveStats::budget_stopped`]).
    pub fn budget_stopped(&self) -> bool {
        self.stats.budget_stopped
    }

    fn recompute_hull(&mut self) {
        self.hull.set_empty();
        for b in &self.boxes {
            self.hull.hull_with(b);
        }
    }

    /// Consumes the subpaving, returning its boxes.
    pub fn into_boxes(self) -> Vec<IntervalBox> {
        self.boxes
    }
}

impl<'a> IntoIterator for &'a Subpaving {
    type Item = &'a IntervalBox;
    type IntoIter = std::slice::Iter<'a, IntervalBox>;
    fn into_iter(self) -> Self::IntoIter {
        self.boxes.iter()
    }
}
