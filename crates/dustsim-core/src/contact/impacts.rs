//! Impact statistics: every contact that begins (first touch: the contact did not touch in the
//! previous force evaluation and touches now) counted by contact kind, with the distributions of
//! its normal impact speed and impact energy at that first touch.
//!
//! Kinds: [`PAIR_KIND`] (index 0) is particle-particle; kind `1 + w` is the analytic wall `w`
//! (`World::walls()` order; all surfaces of a wall, such as a cylinder's side and end discs,
//! are one kind), then kind `1 + walls + m` is mesh `m` (`World::meshes()` order): the order of
//! the walls' columns in `timeseries.csv`.
//!
//! At the first touch, with the contact's kinematics (the half-step velocities the contact law
//! sees, relative velocity at the contact point, normal from j or the wall to i):
//!
//! - normal impact speed `v = -(v_ij . n)`, m/s: the approach speed; a contact that begins while
//!   its surfaces do not approach (grazing, or a wall moving away) has speed 0;
//! - impact energy `E = m* v^2 / 2`, J, with the effective mass the law uses: `m_i m_j / (m_i +
//!   m_j)` for a pair and `m_i` against a wall, where a clump's member sphere has its clump's
//!   mass.
//!
//! Histograms have logarithmic bins, [`BINS_PER_DECADE`] per decade, fixed: speed from
//! [`SPEED_MIN`] to [`SPEED_MAX`] m/s, energy from [`ENERGY_MIN`] to [`ENERGY_MAX`] J, plus an
//! underflow bin (index 0: from 0 to the lowest edge) and an overflow bin (the last index: from
//! the highest edge up). Bin `k` of the others (1 to `edges.len() - 1`) holds
//! `edges[k - 1] <= x < edges[k]` ([`speed_bin_edges`], [`energy_bin_edges`]; the edges are
//! `10^(d + j / 10)` rounded to the nearest f64, then multiplied by the decade: decade edges
//! are exactly the decimal powers of ten).
//!
//! Contacts present in the initial state (the force evaluation that prepares a world, before
//! its first step) are not impacts. Counts are integers; the sums are accumulated per fixed
//! chunk of particles and added chunk by chunk in order, so the statistics, like the state, are
//! bitwise the same for any number of threads.

/// Kind index of particle-particle contacts; kind `1 + w` is wall `w` (analytic walls, then
/// meshes).
pub const PAIR_KIND: usize = 0;

/// Histogram bins per decade of speed or energy.
pub const BINS_PER_DECADE: usize = 10;

/// Lowest edge of the speed histogram, m/s.
pub const SPEED_MIN: f64 = 1e-4;
/// Highest edge of the speed histogram, m/s.
pub const SPEED_MAX: f64 = 10.0;
/// Lowest edge of the energy histogram, J.
pub const ENERGY_MIN: f64 = 1e-12;
/// Highest edge of the energy histogram, J.
pub const ENERGY_MAX: f64 = 1e-2;

/// Decades from [`SPEED_MIN`] to [`SPEED_MAX`].
const SPEED_DECADES: [f64; 6] = [1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0];
/// Decades from [`ENERGY_MIN`] to [`ENERGY_MAX`].
const ENERGY_DECADES: [f64; 11] = [
    1e-12, 1e-11, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2,
];

/// Bins of the speed histogram: 50 logarithmic bins, underflow (index 0) and overflow (last).
pub const SPEED_BINS: usize = (SPEED_DECADES.len() - 1) * BINS_PER_DECADE + 2;
/// Bins of the energy histogram: 100 logarithmic bins, underflow (index 0) and overflow (last).
pub const ENERGY_BINS: usize = (ENERGY_DECADES.len() - 1) * BINS_PER_DECADE + 2;

/// `10^(j / 10)` for j = 0..9, each the f64 nearest to it.
const MANTISSAS: [f64; BINS_PER_DECADE] = [
    1.0,
    1.2589254117941673,
    1.5848931924611134,
    1.9952623149688795,
    2.51188643150958,
    3.1622776601683795,
    3.9810717055349727,
    5.011872336272723,
    6.3095734448019325,
    7.943282347242815,
];

/// The `N` edges of a logarithmic histogram over `decades` (ascending powers of ten, `N - 1`
/// bins of a tenth of a decade): decade times mantissa, the decade itself at each decade.
const fn log_edges<const N: usize>(decades: &[f64]) -> [f64; N] {
    let mut out = [0.0; N];
    let mut k = 0;
    while k < N {
        let (d, j) = (k / BINS_PER_DECADE, k % BINS_PER_DECADE);
        out[k] = if j == 0 {
            decades[d]
        } else {
            decades[d] * MANTISSAS[j]
        };
        k += 1;
    }
    out
}

/// The speed histogram's edges, m/s, ascending.
const SPEED_EDGES: [f64; SPEED_BINS - 1] = log_edges(&SPEED_DECADES);
/// The energy histogram's edges, J, ascending.
const ENERGY_EDGES: [f64; ENERGY_BINS - 1] = log_edges(&ENERGY_DECADES);

/// The edges of the speed histogram, m/s, ascending: [`SPEED_MIN`] to [`SPEED_MAX`], 51 of
/// them. Bin `k` (1 to 50) of [`KindImpacts::speed_histogram`] is `edges[k - 1] <= v <
/// edges[k]`; bin 0 is below `edges[0]`, bin 51 at or above `edges[50]`.
pub fn speed_bin_edges() -> &'static [f64] {
    &SPEED_EDGES
}

/// The edges of the energy histogram, J, ascending: [`ENERGY_MIN`] to [`ENERGY_MAX`], 101 of
/// them. Bin `k` (1 to 100) of [`KindImpacts::energy_histogram`] is `edges[k - 1] <= E <
/// edges[k]`; bin 0 is below `edges[0]`, bin 101 at or above `edges[100]`.
pub fn energy_bin_edges() -> &'static [f64] {
    &ENERGY_EDGES
}

/// The bin of `x` in a histogram with `edges`: 0 below the first edge (and for NaN), `k` for
/// `edges[k - 1] <= x < edges[k]`, `edges.len()` at or above the last.
#[inline]
fn bin_of(edges: &[f64], x: f64) -> usize {
    edges.partition_point(|&e| e <= x)
}

/// The range of bin `bin` of a histogram with `edges`: `(0, edges[0])` for the underflow bin,
/// `(edges[last], inf)` for the overflow bin.
fn range_of(edges: &[f64], bin: usize) -> (f64, f64) {
    let low = if bin == 0 { 0.0 } else { edges[bin - 1] };
    let high = edges.get(bin).copied().unwrap_or(f64::INFINITY);
    (low, high)
}

/// The bin of the speed histogram that speed `v` (m/s) falls in.
pub fn speed_bin(v: f64) -> usize {
    bin_of(&SPEED_EDGES, v)
}

/// The bin of the energy histogram that energy `e` (J) falls in.
pub fn energy_bin(e: f64) -> usize {
    bin_of(&ENERGY_EDGES, e)
}

/// The speeds (m/s) bin `bin` of the speed histogram holds, from its low edge (included) to its
/// high edge (excluded): `(0, SPEED_MIN)` for the underflow bin, `(SPEED_MAX, inf)` for the
/// overflow bin.
pub fn speed_bin_range(bin: usize) -> (f64, f64) {
    range_of(&SPEED_EDGES, bin)
}

/// The energies (J) bin `bin` of the energy histogram holds, from its low edge (included) to
/// its high edge (excluded): `(0, ENERGY_MIN)` for the underflow bin, `(ENERGY_MAX, inf)` for
/// the overflow bin.
pub fn energy_bin_range(bin: usize) -> (f64, f64) {
    range_of(&ENERGY_EDGES, bin)
}

/// The new contacts of one kind: their number and the distributions of their impact speeds and
/// energies.
///
/// Aligned to a cache line (64 bytes), as [`crate::wall::WallLoad`]: the chunks of a contact
/// stage count their impacts side by side.
#[derive(Debug, Clone, PartialEq)]
#[repr(align(64))]
pub struct KindImpacts {
    /// New contacts (first touches), count.
    pub new_contacts: u64,
    /// New contacts per normal impact speed bin (m/s; [`speed_bin_edges`]), counts; they sum to
    /// `new_contacts`.
    pub speed_histogram: [u64; SPEED_BINS],
    /// New contacts per impact energy bin (J; [`energy_bin_edges`]), counts; they sum to
    /// `new_contacts`.
    pub energy_histogram: [u64; ENERGY_BINS],
    /// Sum of the normal impact speeds, m/s.
    pub speed_sum: f64,
    /// Sum of the impact energies, J.
    pub energy_sum: f64,
}

impl Default for KindImpacts {
    fn default() -> Self {
        Self {
            new_contacts: 0,
            speed_histogram: [0; SPEED_BINS],
            energy_histogram: [0; ENERGY_BINS],
            speed_sum: 0.0,
            energy_sum: 0.0,
        }
    }
}

impl KindImpacts {
    /// Counts one new contact whose normal relative velocity is `normal_velocity` (m/s, `v_ij .
    /// n`: negative while approaching) with effective mass `effective_mass` (kg).
    // NOTE: kept out of line: new contacts are rare, and the contact loops stay small.
    #[cold]
    #[inline(never)]
    pub fn record(&mut self, normal_velocity: f64, effective_mass: f64) {
        let speed = if normal_velocity < 0.0 {
            -normal_velocity
        } else {
            0.0
        };
        let energy = 0.5 * effective_mass * speed * speed;
        self.new_contacts += 1;
        self.speed_histogram[speed_bin(speed)] += 1;
        self.energy_histogram[energy_bin(energy)] += 1;
        self.speed_sum += speed;
        self.energy_sum += energy;
    }

    /// Adds `other`'s counts and sums (the sums in this order: `self + other`).
    pub fn add(&mut self, other: &KindImpacts) {
        self.new_contacts += other.new_contacts;
        for (a, b) in self.speed_histogram.iter_mut().zip(&other.speed_histogram) {
            *a += b;
        }
        for (a, b) in self
            .energy_histogram
            .iter_mut()
            .zip(&other.energy_histogram)
        {
            *a += b;
        }
        self.speed_sum += other.speed_sum;
        self.energy_sum += other.energy_sum;
    }

    /// Mean normal impact speed, m/s (NaN without new contacts).
    pub fn mean_speed(&self) -> f64 {
        self.speed_sum / self.new_contacts as f64
    }

    /// Mean impact energy, J (NaN without new contacts).
    pub fn mean_energy(&self) -> f64 {
        self.energy_sum / self.new_contacts as f64
    }
}

/// The impact statistics of a world since the start of its run: one [`KindImpacts`] per
/// contact kind ([`PAIR_KIND`], then the analytic walls, then the meshes). Part of the world's
/// state: snapshots and checkpoints carry it, so a resumed run continues the counts.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImpactStatistics {
    kinds: Vec<KindImpacts>,
}

impl ImpactStatistics {
    /// Statistics of `kinds` kinds, all zero.
    pub fn new(kinds: usize) -> Self {
        Self {
            kinds: vec![KindImpacts::default(); kinds],
        }
    }

    /// Statistics with the given per-kind values (kind order), e.g. read from a checkpoint.
    pub fn from_kinds(kinds: Vec<KindImpacts>) -> Self {
        Self { kinds }
    }

    /// Number of contact kinds: 1 (pairs) plus the analytic walls plus the meshes (0 for
    /// statistics not yet sized to a world).
    pub fn kinds(&self) -> usize {
        self.kinds.len()
    }

    /// The statistics of kind `kind`. Panics when `kind >= self.kinds()`.
    pub fn kind(&self, kind: usize) -> &KindImpacts {
        &self.kinds[kind]
    }

    /// The statistics of every kind, in kind order.
    pub fn per_kind(&self) -> &[KindImpacts] {
        &self.kinds
    }

    /// New contacts of kind `kind` since the start of the run, count (0 for a kind the world
    /// does not have).
    pub fn total_new_contacts(&self, kind: usize) -> u64 {
        self.kinds.get(kind).map_or(0, |k| k.new_contacts)
    }

    /// New contacts of all kinds since the start of the run, count.
    pub fn all_new_contacts(&self) -> u64 {
        self.kinds.iter().map(|k| k.new_contacts).sum()
    }

    /// Sizes the statistics for `kinds` kinds (new kinds, at the end, start at zero).
    pub(crate) fn resize(&mut self, kinds: usize) {
        self.kinds.resize(kinds, KindImpacts::default());
    }

    /// Inserts a kind at zero at index `kind` (an analytic wall added before the meshes), when
    /// the statistics are sized already.
    pub(crate) fn insert_kind(&mut self, kind: usize) {
        if kind <= self.kinds.len() && !self.kinds.is_empty() {
            self.kinds.insert(kind, KindImpacts::default());
        }
    }

    /// The statistics of kind `kind`, for adding to.
    pub(crate) fn kind_mut(&mut self, kind: usize) -> &mut KindImpacts {
        &mut self.kinds[kind]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_are_ascending_logarithmic_and_exact_at_the_decades() {
        let s = speed_bin_edges();
        assert_eq!(s.len(), 51);
        assert_eq!((s[0], s[10], s[40], s[50]), (1e-4, 1e-3, 1.0, 10.0));
        let e = energy_bin_edges();
        assert_eq!(e.len(), 101);
        assert_eq!((e[0], e[100]), (ENERGY_MIN, ENERGY_MAX));
        for edges in [s, e] {
            for w in edges.windows(2) {
                let ratio = w[1] / w[0];
                assert!((ratio - 10f64.powf(0.1)).abs() < 1e-14, "{w:?}");
            }
        }
        for (k, x) in s.iter().enumerate() {
            let exact = 10f64.powf(-4.0 + k as f64 / 10.0);
            assert!((x / exact - 1.0).abs() < 1e-15, "edge {k}: {x} vs {exact}");
        }
    }

    #[test]
    fn bins_hold_their_ranges() {
        assert_eq!(speed_bin(0.0), 0);
        assert_eq!(speed_bin(0.99e-4), 0);
        assert_eq!(speed_bin(1e-4), 1);
        assert_eq!(speed_bin(10.0), SPEED_BINS - 1);
        assert_eq!(speed_bin(f64::NAN), 0);
        assert_eq!(energy_bin(1e-3), ENERGY_BINS - 11);
        for bin in 0..SPEED_BINS {
            let (low, high) = speed_bin_range(bin);
            assert_eq!(speed_bin(low), bin);
            assert!(low < high);
            if high.is_finite() {
                assert_eq!(speed_bin(high), bin + 1);
                assert_eq!(speed_bin(high.next_down()), bin);
            }
        }
        assert_eq!(speed_bin_range(0), (0.0, 1e-4));
        assert_eq!(speed_bin_range(SPEED_BINS - 1), (10.0, f64::INFINITY));
        assert_eq!(energy_bin_range(ENERGY_BINS - 1).0, 1e-2);
    }

    #[test]
    fn a_record_counts_speed_and_energy_and_adds_up() {
        let mut k = KindImpacts::default();
        k.record(-0.5, 2e-5);
        k.record(0.1, 2e-5);
        assert_eq!(k.new_contacts, 2);
        assert_eq!(k.speed_histogram[speed_bin(0.5)], 1);
        assert_eq!(k.speed_histogram[0], 1, "no approach: speed 0");
        assert_eq!(k.energy_histogram[energy_bin(0.5 * 2e-5 * 0.25)], 1);
        assert_eq!(k.speed_sum, 0.5);
        assert_eq!(k.energy_sum, 0.5 * 2e-5 * 0.5 * 0.5);
        let mut total = ImpactStatistics::new(2);
        total.kind_mut(1).add(&k);
        total.kind_mut(1).add(&k);
        assert_eq!(total.total_new_contacts(1), 4);
        assert_eq!(total.total_new_contacts(0), 0);
        assert_eq!(total.total_new_contacts(7), 0);
        assert_eq!(total.all_new_contacts(), 4);
        assert_eq!(total.kind(1).speed_histogram.iter().sum::<u64>(), 4);
        assert_eq!(total.kind(1).mean_speed(), 0.25);
    }
}
