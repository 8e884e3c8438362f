//! Cell-linked list (Hockney & Eastwood 1988; Monaghan & Lattanzio 1985).
//!
//! Square cells of side h (half the support 2h) cover the particles' bounding
//! box; particles are sorted by cell (a sort of unique (cell, index) keys, so
//! the order is the same whatever the thread count) and each cell is a
//! contiguous slice. The
//! 5 cells of a row of the 5x5 neighbourhood are consecutive in the linear cell
//! index, so a particle's neighbours are five contiguous index ranges.
//!
//! Why cells of side h rather than 2h: the 5x5 stencil covers (5h)^2 = 25 h^2
//! against (6h)^2 = 36 h^2 for the 3x3 one, so each particle tests 30 % fewer
//! candidates against the support (about 49 rather than 71 at h = 1.4 dx, for
//! 25 neighbours).

use crate::particles::Vec2;
use rayon::prelude::*;

/// A symmetry plane x = x0: the model holds the side x >= x0 and each particle
/// has a mirror image at (2 x0 - x, y) moving with (-vx, vy).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mirror {
    pub x0: f64,
}

impl Mirror {
    #[inline]
    pub fn image(&self, p: &Vec2) -> Vec2 {
        Vec2::new(2.0 * self.x0 - p.x, p.y)
    }

    #[inline]
    pub fn image_vel(&self, v: &Vec2) -> Vec2 {
        Vec2::new(-v.x, v.y)
    }
}

/// What a neighbour loop does with each pair: `visit(b, r, r^2, mirrored)` with
/// r = x - x_b (or x minus the image of x_b). Any closure is a visitor. The
/// interaction passes implement it on a struct of their sums, with
/// `#[inline(always)]`: the loop calls its visitor from two sites (the real
/// rows, then the image rows), and the compiler declined to inline a closure
/// as large as the pair terms at both, calling it per pair with its sums in
/// memory (inlined, the dam break's interaction passes take 0.75 of that time
/// with the default scheme and 0.84 with Verlet).
pub trait Visit {
    fn visit(&mut self, b: usize, r: Vec2, r2: f64, mirrored: bool);
}

/// A neighbour loop that takes each pair of one block once ([`CellList::visit_half`]):
/// `visit` as for [`Visit`] for a neighbour outside the block or an image,
/// and `visit_both(b, r, r^2)` for a neighbour b > a of the same block, whose
/// share the visitor adds to b itself.
pub trait VisitHalf: Visit {
    fn visit_both(&mut self, b: usize, r: Vec2, r2: f64);

    /// Whether the loop hands the visitor each run of later neighbours whole
    /// (`visit_both_run`) rather than one by one; only the visitors that
    /// take a run several candidates at a time set it, since the two forms
    /// compile differently.
    const RUNS: bool = false;

    /// The later neighbours of the block among the candidates `s..e` (none if
    /// e <= s) of the point `x`: by default each one closer than sqrt(s2)
    /// through `visit_both` ([`visit_both_each`]). A visitor may take the
    /// run several candidates at a time instead (the interaction's lanes).
    #[inline(always)]
    fn visit_both_run(&mut self, pos: &[Vec2], x: &Vec2, s: usize, e: usize, s2: f64) {
        visit_both_each(self, pos, x, s, e, s2)
    }
}

/// The candidates `s..e` of `x` one by one: `visit_both` for each closer
/// than sqrt(s2).
#[inline(always)]
pub fn visit_both_each<V: VisitHalf + ?Sized>(
    v: &mut V,
    pos: &[Vec2],
    x: &Vec2,
    s: usize,
    e: usize,
    s2: f64,
) {
    for (k, p) in pos[s..e.max(s)].iter().enumerate() {
        let r = x - p;
        let r2 = r.norm_squared();
        if r2 < s2 {
            v.visit_both(s + k, r, r2);
        }
    }
}

impl<F: FnMut(usize, Vec2, f64, bool)> Visit for F {
    #[inline(always)]
    fn visit(&mut self, b: usize, r: Vec2, r2: f64, mirrored: bool) {
        self(b, r, r2, mirrored)
    }
}

/// Cells per support radius: the stencil is (2 SPAN + 1)^2 cells.
pub const SPAN: usize = 2;

#[derive(Debug, Default, Clone)]
pub struct CellList {
    pub cell_size: f64,
    pub origin: Vec2,
    pub nx: usize,
    pub ny: usize,
    /// `start[c]..start[c + 1]` are the particles of cell c (after sorting).
    pub start: Vec<u32>,
    /// Cell of each particle, in sorted order.
    pub cell_of: Vec<u32>,
    /// Bounds of the blocks (`blocks[k]..blocks[k + 1]`): runs of whole cell
    /// rows, of at least `BLOCK_ROWS` rows and 1/`BLOCKS` of the particles,
    /// within which a half-stencil pass takes each pair once. They follow
    /// from the particles alone, not from the thread count.
    pub blocks: Vec<u32>,
    /// (cell << 32 | particle) sort keys, kept to reuse their buffer.
    keys: Vec<u64>,
    /// The widest stencil's half-width in cells, where a pass looks beyond
    /// SPAN (variable resolution, `levels.rs`; 0: SPAN).
    pub wide_span: usize,
}

/// Fewest cell rows in a block: the pairs that cross a block's edge rows are
/// taken from both sides, one pair at a time, so a block of R rows visits
/// about (2.5 R + 3) / 5 R of the full stencil's pairs (0.5375 at 16 rows,
/// 0.575 at 8, against 0.5 for no edges). 16 rather than 8 made the matched
/// dam break (scripts/speed_bench.py) about 5 % faster on one thread and 4 %
/// on two; 32 was faster still on one thread, but leaves a small scene too
/// few blocks to share among many threads (docs/performance.md).
pub const BLOCK_ROWS: usize = 16;
/// About this many blocks at least, so that the threads can share them out.
pub const BLOCKS: usize = 64;

impl CellList {
    /// Bin `pos` into cells of side support / SPAN, writing into `order` the
    /// permutation that sorts particles by cell (new i holds old `order[i]`).
    /// The caller applies the permutation; `cell_of` is already in sorted order.
    ///
    /// Every phase runs in parallel: the bounding box (a min/max reduction), the
    /// cell of each particle, a sort of (cell, index) keys (unique keys, so
    /// the order is the stable one whatever the thread count; the particles
    /// come nearly sorted from the last step, which the sort exploits), and the
    /// cell starts, each chunk of cells finding its first particle by
    /// bisection. A serial counting sort here took 5 % of a one-thread step
    /// at 1e6 particles, and 8 % on two threads.
    pub fn build(&mut self, pos: &[Vec2], support: f64, order: &mut Vec<u32>) {
        let n = pos.len();
        let inf = Vec2::repeat(f64::INFINITY);
        let (lo, hi) = if n == 0 {
            (Vec2::zeros(), Vec2::zeros())
        } else {
            pos.par_iter()
                .fold(|| (inf, -inf), |(lo, hi), p| (lo.inf(p), hi.sup(p)))
                .reduce(|| (inf, -inf), |a, b| (a.0.inf(&b.0), a.1.sup(&b.1)))
        };
        self.set_grid(lo, hi, support, n);

        let mut keys = std::mem::take(&mut self.keys);
        let grid = &*self;
        keys.clear();
        keys.par_extend(
            pos.par_iter()
                .enumerate()
                .map(|(i, p)| (u64::from(grid.cell_index(p)) << 32) | i as u64),
        );
        keys.par_sort_unstable();
        order.clear();
        order.par_extend(keys.par_iter().map(|&k| k as u32));
        self.cell_of.clear();
        self.cell_of
            .par_extend(keys.par_iter().map(|&k| (k >> 32) as u32));
        self.keys = keys;
        self.fill_starts();
        let start = &self.start;
        let nx = self.nx;
        self.blocks = split_rows(self.ny, n, |y| start[(y + 1) * nx] as usize);
    }

    /// The grid of cells of side support / SPAN over the bounding box
    /// `lo..hi` of `n` particles (a domain's ranks give the global box).
    pub fn set_grid(&mut self, lo: Vec2, hi: Vec2, support: f64, n: usize) {
        let cell_size = support / SPAN as f64;
        // An empty ring of SPAN cells around the particles so that the stencil
        // of a border cell never leaves the grid (half a cell more, so that
        // round-off in (p - origin)/cell_size cannot drop the lowest particle
        // into the ring). A symmetry plane's images lie up to one support (SPAN
        // cells) beyond the particles, so the ring is 2 SPAN + 1/2 cells wide.
        self.cell_size = cell_size;
        let ring = 2 * SPAN.max(self.wide_span);
        self.origin = lo - Vec2::repeat((ring as f64 + 0.5) * cell_size);
        self.nx = ((hi.x - self.origin.x) / cell_size) as usize + ring + 1;
        self.ny = ((hi.y - self.origin.y) / cell_size) as usize + ring + 1;
        let ncell = self.nx * self.ny;
        assert!(
            ncell < u32::MAX as usize && n < u32::MAX as usize,
            "{ncell} cells for {n} particles: beyond the 32-bit cell index"
        );
    }

    /// Take `cell_of` (the cell of each particle, sorted) and `blocks` as
    /// given, on the grid of [`Self::set_grid`], and form the cell starts:
    /// a domain's share of the particles, sorted as the whole run sorts them.
    pub fn set_sorted(&mut self, cell_of: Vec<u32>, blocks: Vec<u32>) {
        self.cell_of = cell_of;
        self.fill_starts();
        self.blocks = blocks;
    }

    /// start[c] = the number of particles in cells below c, each chunk of
    /// cells finding its first particle by bisection.
    fn fill_starts(&mut self) {
        const CELLS: usize = 4096;
        let n = self.cell_of.len();
        let cell_of = &self.cell_of;
        self.start.clear();
        self.start.resize(self.nx * self.ny + 1, 0);
        self.start
            .par_chunks_mut(CELLS)
            .enumerate()
            .for_each(|(j, chunk)| {
                let c0 = j * CELLS;
                let mut i = cell_of.partition_point(|&c| (c as usize) < c0);
                for (k, s) in chunk.iter_mut().enumerate() {
                    while i < n && (cell_of[i] as usize) < c0 + k {
                        i += 1;
                    }
                    *s = i as u32;
                }
            });
    }

    #[inline]
    pub fn cell_index(&self, p: &Vec2) -> u32 {
        let cx = ((p.x - self.origin.x) / self.cell_size) as usize;
        let cy = ((p.y - self.origin.y) / self.cell_size) as usize;
        (cy * self.nx + cx) as u32
    }

    /// The contiguous index ranges (one per row) holding the stencil of the
    /// cell containing `p` (any point inside the grid's interior).
    #[inline]
    pub fn neighbour_ranges_of_point(&self, p: &Vec2) -> [std::ops::Range<usize>; 2 * SPAN + 1] {
        self.neighbour_ranges(self.cell_index(p) as usize)
    }

    /// The contiguous index ranges (one per row) holding the stencil of cell `c`.
    #[inline]
    pub fn neighbour_ranges(&self, c: usize) -> [std::ops::Range<usize>; 2 * SPAN + 1] {
        let nx = self.nx;
        let row = |c0: usize| self.start[c0 - SPAN] as usize..self.start[c0 + SPAN + 1] as usize;
        std::array::from_fn(|k| row(c + k * nx - SPAN * nx))
    }

    /// Visit every neighbour of the point `x` closer than sqrt(s2): each real
    /// particle b with r = x - x_b, and with a symmetry plane also the image of
    /// each real particle (flag `true`) with r = x - image(x_b). The callback gets
    /// (b, r, r^2, mirrored). The order is fixed by the cell list, so sums over it
    /// are the same for any thread count. `x` must lie inside the grid.
    #[inline]
    pub fn for_each_neighbour(
        &self,
        pos: &[Vec2],
        x: &Vec2,
        s2: f64,
        mirror: Option<&Mirror>,
        f: impl FnMut(usize, Vec2, f64, bool),
    ) {
        self.visit_neighbours(pos, x, s2, mirror, f);
    }

    /// [`Self::for_each_neighbour`] with any visitor, handed back with
    /// whatever it summed.
    #[inline]
    pub fn visit_neighbours<V: Visit>(
        &self,
        pos: &[Vec2],
        x: &Vec2,
        s2: f64,
        mirror: Option<&Mirror>,
        mut f: V,
    ) -> V {
        for range in self.neighbour_ranges_of_point(x) {
            for b in range {
                let r = x - pos[b];
                let r2 = r.norm_squared();
                if r2 < s2 {
                    f.visit(b, r, r2, false);
                }
            }
        }
        if let Some(m) = mirror {
            self.visit_images(pos, x, s2, m, &mut f);
        }
        f
    }

    /// [`Self::visit_neighbours`] over the stencil of `span` cells each way
    /// (at most `wide_span`) instead of SPAN: variable resolution's coarse
    /// pairs, which reach farther than the finest level's cells.
    #[inline]
    pub fn visit_span<V: Visit>(
        &self,
        pos: &[Vec2],
        x: &Vec2,
        span: usize,
        s2: f64,
        mirror: Option<&Mirror>,
        mut f: V,
    ) -> V {
        debug_assert!(span <= SPAN.max(self.wide_span));
        let (c, nx) = (self.cell_index(x) as usize, self.nx);
        for k in 0..=2 * span {
            let c0 = c + k * nx - span * nx;
            let run = self.start[c0 - span] as usize..self.start[c0 + span + 1] as usize;
            for b in run {
                let r = x - pos[b];
                let r2 = r.norm_squared();
                if r2 < s2 {
                    f.visit(b, r, r2, false);
                }
            }
        }
        if let Some(m) = mirror {
            self.visit_span_images(pos, x, span, s2, m, &mut f);
        }
        f
    }

    /// [`Self::visit_images`] over the stencil of `span` cells each way
    /// about the image of `x` (variable resolution's wider reach).
    #[inline(always)]
    fn visit_span_images<V: Visit>(
        &self,
        pos: &[Vec2],
        x: &Vec2,
        span: usize,
        s2: f64,
        m: &Mirror,
        f: &mut V,
    ) {
        if (x.x - m.x0).powi(2) < s2 {
            let (c, nx) = (self.cell_index(&m.image(x)) as usize, self.nx);
            for k in 0..=2 * span {
                let c0 = c + k * nx - span * nx;
                let run = self.start[c0 - span] as usize..self.start[c0 + span + 1] as usize;
                for b in run {
                    let r = x - m.image(&pos[b]);
                    let r2 = r.norm_squared();
                    if r2 < s2 {
                        f.visit(b, r, r2, true);
                    }
                }
            }
        }
    }

    /// The images across `m` closer to `x` than sqrt(s2), to `f.visit` with
    /// the flag `true`: images near x are images of particles near the image
    /// of x.
    #[inline(always)]
    fn visit_images<V: Visit>(&self, pos: &[Vec2], x: &Vec2, s2: f64, m: &Mirror, f: &mut V) {
        if (x.x - m.x0).powi(2) < s2 {
            let xi = m.image(x);
            for range in self.neighbour_ranges_of_point(&xi) {
                for b in range {
                    let r = x - m.image(&pos[b]);
                    let r2 = r.norm_squared();
                    if r2 < s2 {
                        f.visit(b, r, r2, true);
                    }
                }
            }
        }
    }

    /// The pairs of particle a (sorted index) over the stencil of its cell,
    /// each pair of one block taken once: a neighbour b > a of a's block
    /// (`block`) goes to `visit_both`, one of an earlier index in the block is
    /// skipped (it took the pair), and with `outside` a neighbour of another
    /// block, or an image, goes to `visit`. The stencil is that of the cell
    /// the particle was binned in, so b is in a's stencil exactly when a is in
    /// b's. The order is fixed by the cell list and the blocks, so sums over
    /// it are the same for any thread count.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn visit_half<V: VisitHalf>(
        &self,
        pos: &[Vec2],
        a: usize,
        block: &std::ops::Range<usize>,
        s2: f64,
        mirror: Option<&Mirror>,
        outside: bool,
        mut f: V,
    ) -> V {
        let x = &pos[a];
        // The candidates of index s..e (none if e <= s) closer than sqrt(s2).
        let near = |s: usize, e: usize, visit: &mut dyn FnMut(usize, Vec2, f64)| {
            for (k, p) in pos[s..e.max(s)].iter().enumerate() {
                let r = x - p;
                let r2 = r.norm_squared();
                if r2 < s2 {
                    visit(s + k, r, r2);
                }
            }
        };
        for range in self.neighbour_ranges(self.cell_of[a] as usize) {
            let (lo, hi) = (range.start, range.end);
            if outside {
                near(lo, hi.min(block.start), &mut |b, r, r2| {
                    f.visit(b, r, r2, false)
                });
            }
            if V::RUNS {
                f.visit_both_run(pos, x, lo.max(a + 1), hi.min(block.end), s2);
            } else {
                near(lo.max(a + 1), hi.min(block.end), &mut |b, r, r2| {
                    f.visit_both(b, r, r2)
                });
            }
            if outside {
                near(lo.max(block.end), hi, &mut |b, r, r2| {
                    f.visit(b, r, r2, false)
                });
            }
        }
        if let (true, Some(m)) = (outside, mirror) {
            self.visit_images(pos, x, s2, m, &mut f);
        }
        f
    }

    /// [`Self::visit_half`] for a particle that looks `span` cells each way
    /// and as far as sqrt(s2) (variable resolution: its reach, `levels.rs`).
    /// The pair of two particles of one block is taken by the earlier one,
    /// which finds the later since every reach covers h_a + the largest h
    /// near a; a pair across blocks is taken from both sides, as there. The
    /// visitor checks each candidate against the pair's own support.
    #[inline]
    // The visitor takes the index of each candidate, not only its position.
    #[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
    pub fn visit_half_span<V: VisitHalf>(
        &self,
        pos: &[Vec2],
        a: usize,
        block: &std::ops::Range<usize>,
        span: usize,
        s2: f64,
        mirror: Option<&Mirror>,
        outside: bool,
        mut f: V,
    ) -> V {
        debug_assert!(span <= SPAN.max(self.wide_span));
        let x = &pos[a];
        // Plain loops, not a closure taking the visitor as `dyn FnMut`: that
        // one was not inlined, and took a call per pair (a quarter of the
        // step).
        let (c, nx) = (self.cell_of[a] as usize, self.nx);
        for k in 0..=2 * span {
            let c0 = c + k * nx - span * nx;
            let (lo, hi) = (
                self.start[c0 - span] as usize,
                self.start[c0 + span + 1] as usize,
            );
            if outside {
                for b in lo..hi.min(block.start) {
                    let r = x - pos[b];
                    let r2 = r.norm_squared();
                    if r2 < s2 {
                        f.visit(b, r, r2, false);
                    }
                }
            }
            if V::RUNS {
                f.visit_both_run(pos, x, lo.max(a + 1), hi.min(block.end), s2);
            } else {
                for b in lo.max(a + 1)..hi.min(block.end) {
                    let r = x - pos[b];
                    let r2 = r.norm_squared();
                    if r2 < s2 {
                        f.visit_both(b, r, r2);
                    }
                }
            }
            if outside {
                for b in lo.max(block.end)..hi {
                    let r = x - pos[b];
                    let r2 = r.norm_squared();
                    if r2 < s2 {
                        f.visit(b, r, r2, false);
                    }
                }
            }
        }
        if let (true, Some(m)) = (outside, mirror) {
            self.visit_span_images(pos, x, span, s2, m, &mut f);
        }
        f
    }

    pub fn heap_bytes(&self) -> usize {
        use crate::particles::vec_bytes;
        vec_bytes(&self.start)
            + vec_bytes(&self.cell_of)
            + vec_bytes(&self.keys)
            + vec_bytes(&self.blocks)
    }

    /// Whether a point lies inside the grid's interior (where the stencil is valid).
    pub fn contains(&self, p: &Vec2) -> bool {
        let q = (p - self.origin) / self.cell_size;
        let s = SPAN as f64;
        q.x >= s && q.y >= s && q.x < (self.nx - SPAN) as f64 && q.y < (self.ny - SPAN) as f64
    }
}

/// Cut `ny` cell rows holding `n` particles into blocks (`CellList::blocks`),
/// `row_end(y)` being the number of particles in rows 0..=y: serial, one
/// test per row. A function of the counts alone, so that the ranks of a
/// domain, given the global counts, cut the rows as one process does.
pub fn split_rows(ny: usize, n: usize, row_end: impl Fn(usize) -> usize) -> Vec<u32> {
    let target = n.div_ceil(BLOCKS);
    let mut blocks = vec![0];
    let (mut first, mut rows) = (0, 0);
    for y in 0..ny {
        rows += 1;
        let end = row_end(y);
        if rows >= BLOCK_ROWS && end - first >= target.max(1) {
            blocks.push(end as u32);
            (first, rows) = (end, 0);
        }
    }
    if first < n {
        blocks.push(n as u32);
    }
    blocks
}

/// A pass's outputs that can be cut at a particle index, for [`for_blocks`].
pub trait SplitAt: Sized + Send {
    fn split_at(self, k: usize) -> (Self, Self);
}

impl<T: Send> SplitAt for &mut [T] {
    fn split_at(self, k: usize) -> (Self, Self) {
        self.split_at_mut(k)
    }
}

/// The blocks `bounds[0]..bounds[1]`, ... (`CellList::blocks`) in parallel,
/// each with its part of `out` (which covers all the particles; a domain's
/// blocks may cover only its own), by halving (no allocation). Each block
/// writes only its own particles, so the sums do not depend on the thread
/// count.
pub fn for_blocks<O: SplitAt>(
    bounds: &[u32],
    out: O,
    f: &(impl Fn(std::ops::Range<usize>, O) + Sync),
) {
    let (Some(&lo), Some(&hi)) = (bounds.first(), bounds.last()) else {
        return;
    };
    let (_, rest) = out.split_at(lo as usize);
    let (mine, _) = rest.split_at((hi - lo) as usize);
    for_blocks_of(bounds, mine, f)
}

/// [`for_blocks`] with `out` starting at `bounds[0]`.
fn for_blocks_of<O: SplitAt>(
    bounds: &[u32],
    out: O,
    f: &(impl Fn(std::ops::Range<usize>, O) + Sync),
) {
    match bounds.len() {
        0 | 1 => {}
        2 => f(bounds[0] as usize..bounds[1] as usize, out),
        len => {
            let mid = len / 2;
            let (lo, hi) = out.split_at((bounds[mid] - bounds[0]) as usize);
            rayon::join(
                || for_blocks_of(&bounds[..=mid], lo, f),
                || for_blocks_of(&bounds[mid..], hi, f),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pair closer than the cell size is found, against brute force.
    #[test]
    fn matches_brute_force() {
        // A deterministic scatter (LCG) with clusters and gaps.
        let mut s: u64 = 12345;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pos: Vec<Vec2> = (0..3000)
            .map(|i| {
                let c = if i % 3 == 0 { 0.3 } else { 1.0 };
                Vec2::new(rnd() * 2.0 * c - 0.5, rnd() * 1.3 * c + 0.2)
            })
            .collect();
        let rc = 0.05;
        let mut cl = CellList::default();
        let mut order = Vec::new();
        cl.build(&pos, rc, &mut order);
        let sorted: Vec<Vec2> = order.iter().map(|&o| pos[o as usize]).collect();
        for i in 0..sorted.len() {
            let mut found: Vec<u32> = Vec::new();
            for r in cl.neighbour_ranges(cl.cell_of[i] as usize) {
                for j in r {
                    if (sorted[i] - sorted[j]).norm() < rc {
                        found.push(order[j]);
                    }
                }
            }
            found.sort();
            let mut brute: Vec<u32> = (0..pos.len())
                .filter(|&j| (sorted[i] - pos[j]).norm() < rc)
                .map(|j| j as u32)
                .collect();
            brute.sort();
            assert_eq!(found, brute, "particle {}", order[i]);
        }
        // Sorted by cell, and each particle lies in its cell.
        assert!(cl.cell_of.windows(2).all(|w| w[0] <= w[1]));
        for (i, p) in sorted.iter().enumerate() {
            assert_eq!(cl.cell_index(p), cl.cell_of[i]);
        }
    }

    /// The half-stencil loop takes every pair of one block once and every
    /// other pair from both sides: each particle gets the same neighbours as
    /// from the full stencil, against brute force.
    #[test]
    fn half_stencil_takes_each_pair_of_a_block_once() {
        struct Pairs<'a> {
            a: usize,
            found: &'a mut Vec<Vec<usize>>,
            both: &'a mut usize,
        }
        impl Visit for Pairs<'_> {
            fn visit(&mut self, b: usize, _: Vec2, _: f64, _: bool) {
                self.found[self.a].push(b);
            }
        }
        impl VisitHalf for Pairs<'_> {
            fn visit_both(&mut self, b: usize, _: Vec2, _: f64) {
                self.found[self.a].push(b);
                self.found[b].push(self.a);
                *self.both += 1;
            }
        }
        let mut s: u64 = 777;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pos: Vec<Vec2> = (0..4000)
            .map(|_| Vec2::new(rnd() * 1.5, rnd() * 2.0))
            .collect();
        let rc = 0.06;
        let mut cl = CellList::default();
        let mut order = Vec::new();
        cl.build(&pos, rc, &mut order);
        let pos: Vec<Vec2> = order.iter().map(|&o| pos[o as usize]).collect();
        // Several blocks of whole rows, covering all particles in order.
        assert!(cl.blocks.len() > 4, "{} blocks", cl.blocks.len() - 1);
        assert_eq!((cl.blocks[0], *cl.blocks.last().unwrap()), (0, 4000));
        let mut found = vec![Vec::new(); pos.len()];
        let mut both = 0;
        for w in cl.blocks.windows(2) {
            let block = w[0] as usize..w[1] as usize;
            assert_eq!(cl.start[cl.cell_of[block.start] as usize], w[0]);
            for a in block.clone() {
                let v = Pairs {
                    a,
                    found: &mut found,
                    both: &mut both,
                };
                cl.visit_half(&pos, a, &block, rc * rc, None, true, v);
            }
        }
        let mut total = 0;
        for (a, f) in found.iter_mut().enumerate() {
            f.sort();
            let brute: Vec<usize> = (0..pos.len())
                .filter(|&b| b != a && (pos[a] - pos[b]).norm() < rc)
                .collect();
            assert_eq!(*f, brute, "particle {a}");
            total += brute.len();
        }
        // Most pairs lie within one block and were evaluated once.
        let share = 2.0 * both as f64 / total as f64;
        assert!(share > 0.6, "pairs within a block: {share}");
    }
}
