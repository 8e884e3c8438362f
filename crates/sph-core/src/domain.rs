//! Domain decomposition: one run split between ranks (MPI processes, or the
//! threads of [`LocalComm`] in the tests), each owning a slab of whole blocks
//! of cell rows (`CellList::blocks`), with every result bit for bit that of
//! one process.
//!
//! Why that holds. One process sorts the particles by (cell, index before the
//! sort) and cuts the cell rows into blocks from the rows' particle counts
//! alone; the half-stencil passes take each pair of a block once, so a sum's
//! order is fixed by the blocks and the sorted order. Here every rank forms
//! the same grid (from the global bounding box: a min/max, exact), the same
//! global row counts (integer sums) and so the same blocks; the particles are
//! keyed by (cell, global index before the sort), so each rank holds a
//! contiguous slice of the one process's sorted array: its own blocks, and a
//! halo of 2 SPAN cell rows either side. A pass over its own blocks then adds
//! the same terms in the same order as the one process. Two rows of halo are
//! what a particle's neighbours read (SPAN rows, one support); two more make
//! exact the halo values that are themselves neighbour sums (the Adami wall
//! states, the Antuono density gradients, the colour gradients), so each pass
//! needs no exchange of its inputs. Reductions are gathered to every rank and
//! folded in rank order, which is the one process's particle order: the body
//! force sums per particle in that order, the time step takes a maximum.
//!
//! Each step's first neighbour pass sorts, migrates and fetches the halo in
//! one all-to-all (every rank re-balances to an equal share of whole blocks,
//! so the load follows the flow and the body; the particles that stay are
//! not copied through a message). A rank steps its own particles (`own`);
//! the halo's copies are fetched again from their owners wherever a pass
//! reads them after a drift, a kick or a shift ([`Domain::refresh`]: before
//! the symplectic density pass, after the Verlet scheme's shift) and at the
//! step's end, for what reads neighbours between steps (the probes, the
//! gauges, the clumping check). The next sort sends only the own particles.

use crate::cells::{split_rows, CellList, SPAN};
use crate::diagnostics::{Instability, Offender};
use crate::particles::{Kind, Particles, Vec2};
use crate::probes::Sample;
use crate::solver::{Frame, State};
use rayon::prelude::*;
use std::ops::Range;
use std::sync::{Arc, Barrier, Mutex};

/// The message passing a domain needs: one all-to-all exchange of bytes.
/// MPI implements it with `MPI_Alltoallv`; [`LocalComm`] with threads.
pub trait Comm: Send + Sync {
    fn rank(&self) -> usize;
    fn size(&self) -> usize;
    /// Send `send[q]` to rank q (its own included) and return what each rank
    /// sent to this one, by rank. Every rank calls it, in the same order.
    fn exchange(&self, send: Vec<Vec<u8>>) -> Vec<Vec<u8>>;
}

/// Ranks as threads of one process, for tests: [`LocalComm::group`] makes
/// the `size` handles, one per thread.
pub struct LocalComm {
    rank: usize,
    shared: Arc<Mailbox>,
}

struct Mailbox {
    size: usize,
    /// `slots[to][from]`.
    slots: Mutex<Vec<Vec<Vec<u8>>>>,
    barrier: Barrier,
}

impl LocalComm {
    pub fn group(size: usize) -> Vec<LocalComm> {
        let shared = Arc::new(Mailbox {
            size,
            slots: Mutex::new(vec![vec![Vec::new(); size]; size]),
            barrier: Barrier::new(size),
        });
        (0..size)
            .map(|rank| LocalComm {
                rank,
                shared: shared.clone(),
            })
            .collect()
    }
}

impl Comm for LocalComm {
    fn rank(&self) -> usize {
        self.rank
    }
    fn size(&self) -> usize {
        self.shared.size
    }
    fn exchange(&self, send: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        {
            let mut slots = self.shared.slots.lock().expect("mailbox");
            for (to, bytes) in send.into_iter().enumerate() {
                slots[to][self.rank] = bytes;
            }
        }
        self.shared.barrier.wait();
        let got = std::mem::replace(
            &mut self.shared.slots.lock().expect("mailbox")[self.rank],
            vec![Vec::new(); self.shared.size],
        );
        // Nobody writes the next exchange's messages before all have read.
        self.shared.barrier.wait();
        got
    }
}

/// Little-endian encoding of the messages.
#[derive(Default)]
struct Wire(Vec<u8>);

impl Wire {
    fn f64(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn vec2(&mut self, v: &Vec2) {
        self.f64(v.x);
        self.f64(v.y);
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
}

struct Read<'a> {
    b: &'a [u8],
    i: usize,
}

impl<'a> Read<'a> {
    fn new(b: &'a [u8]) -> Self {
        Read { b, i: 0 }
    }
    fn done(&self) -> bool {
        self.i >= self.b.len()
    }
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let a = self.b[self.i..self.i + N]
            .try_into()
            .expect("message length");
        self.i += N;
        a
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
    fn vec2(&mut self) -> Vec2 {
        Vec2::new(self.f64(), self.f64())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    fn str(&mut self) -> String {
        let n = self.u64() as usize;
        let s = String::from_utf8_lossy(&self.b[self.i..self.i + n]).into_owned();
        self.i += n;
        s
    }
}

fn kind_of(b: u8) -> Kind {
    match b {
        0 => Kind::Fluid,
        1 => Kind::Wall,
        2 => Kind::Body,
        _ => Kind::Air,
    }
}

/// This rank's share of the run.
pub struct Domain {
    comm: Arc<dyn Comm>,
    /// Bytes this rank has sent to the others so far.
    sent: std::sync::atomic::AtomicU64,
    /// Whether the particles carry the damping zones' running mean and the
    /// Verlet scheme's older chain (the same on every rank, even one with no
    /// particles).
    has_vmean: bool,
    has_prev: bool,
    /// Whether they carry the rates one step back (the fused symplectic
    /// scheme).
    has_rates_prev: bool,
    /// Whether they carry the air's density at the atmosphere's pressure
    /// (`cavities`).
    has_atm: bool,
    /// Global sorted index of local particle 0.
    first: usize,
    /// The local particles this rank owns; the others are halo copies.
    pub own: Range<usize>,
    /// Each rank's own and held (own and halo) particles, as global sorted
    /// indices, from the last sort.
    owned: Vec<Range<usize>>,
    held: Vec<Range<usize>>,
    /// The first and last cell row of this rank's own particles.
    own_rows: (usize, usize),
    /// Whether the halo and the cell list are those of the last sort (not
    /// after a restore).
    halo: bool,
}

impl Domain {
    /// This rank's first share of `all` (the whole scene, built the same on
    /// every rank): an equal run of the scene's order, which the first sort
    /// re-deals by blocks.
    pub fn split(comm: Arc<dyn Comm>, all: &Particles) -> (Self, Particles) {
        let (rank, size, n) = (comm.rank(), comm.size(), all.len());
        let r = rank * n / size..(rank + 1) * n / size;
        let mut own = all.clone();
        keep(&mut own, r.clone());
        let d = Domain {
            comm,
            sent: Default::default(),
            has_vmean: !all.vmean.is_empty(),
            has_prev: !all.vel_prev.is_empty(),
            has_rates_prev: !all.acc_prev.is_empty(),
            has_atm: !all.rho_atm.is_empty(),
            first: r.start,
            own: 0..own.len(),
            owned: Vec::new(),
            held: Vec::new(),
            own_rows: (0, 0),
            halo: false,
        };
        (d, own)
    }

    pub fn rank(&self) -> usize {
        self.comm.rank()
    }

    pub fn size(&self) -> usize {
        self.comm.size()
    }

    fn allgather(&self, bytes: Vec<u8>) -> Vec<Vec<u8>> {
        self.exchange(vec![bytes; self.comm.size()])
    }

    /// [`Comm::exchange`], counting the bytes that leave this rank.
    fn exchange(&self, send: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        let me = self.rank();
        let out: usize = (send.iter().enumerate())
            .filter(|(q, _)| *q != me)
            .map(|(_, m)| m.len())
            .sum();
        self.sent
            .fetch_add(out as u64, std::sync::atomic::Ordering::Relaxed);
        self.comm.exchange(send)
    }

    /// Bytes this rank has sent to the other ranks so far.
    pub fn bytes_sent(&self) -> u64 {
        self.sent.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Sort the run's particles by cell and give this rank its blocks and
    /// halo: `pt` (this rank's own particles `self.own`, in the order of the
    /// last sort, and a halo) becomes its held slice of the sorted whole, and
    /// `cells` its cell list (the global grid; the blocks its own).
    pub fn sort(&mut self, pt: &mut Particles, cells: &mut CellList, support: f64) {
        let (me, size) = (self.rank(), self.size());
        let own_pos = &pt.pos[self.own.clone()];
        // The global bounding box and count.
        let inf = Vec2::repeat(f64::INFINITY);
        let (lo, hi) = own_pos
            .iter()
            .fold((inf, -inf), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
        let mut w = Wire::default();
        w.vec2(&lo);
        w.vec2(&hi);
        w.u64(own_pos.len() as u64);
        let (mut glo, mut ghi, mut n) = (inf, -inf, 0usize);
        for m in self.allgather(w.0) {
            let mut r = Read::new(&m);
            let (l, h, k) = (r.vec2(), r.vec2(), r.u64() as usize);
            if k > 0 {
                glo = glo.inf(&l);
                ghi = ghi.sup(&h);
            }
            n += k;
        }
        if n == 0 {
            (glo, ghi) = (Vec2::zeros(), Vec2::zeros());
        }
        cells.set_grid(glo, ghi, support, n);
        let (nx, ny) = (cells.nx, cells.ny);
        let grid = &*cells;
        let cell: Vec<u32> = own_pos.par_iter().map(|p| grid.cell_index(p)).collect();
        // The global particle count of each cell row, and where each row
        // starts in the sorted whole.
        let mut rows = vec![0u32; ny];
        for &c in &cell {
            rows[c as usize / nx] += 1;
        }
        let mut w = Wire::default();
        for &k in &rows {
            w.u32(k);
        }
        let mut count = vec![0usize; ny];
        for m in self.allgather(w.0) {
            let mut r = Read::new(&m);
            for c in count.iter_mut() {
                *c += r.u32() as usize;
            }
        }
        let mut row_start = vec![0usize; ny + 1];
        for y in 0..ny {
            row_start[y + 1] = row_start[y] + count[y];
        }
        let blocks = split_rows(ny, n, |y| row_start[y + 1]);
        // Each rank's run of blocks: the block edge nearest its equal share.
        let nb = blocks.len() - 1;
        let mut k = vec![0usize; size + 1];
        k[size] = nb;
        for q in 1..size {
            let target = (q * n / size) as i64;
            k[q] = (k[q - 1]..=nb)
                .min_by_key(|&j| (i64::from(blocks[j]) - target).abs())
                .unwrap_or(nb);
        }
        let row_of = |g: usize| row_start.partition_point(|&s| s <= g) - 1;
        let mut held_rows = Vec::with_capacity(size);
        self.owned.clear();
        self.held.clear();
        for q in 0..size {
            let o = blocks[k[q]] as usize..blocks[k[q + 1]] as usize;
            if o.is_empty() {
                held_rows.push(0..0);
                self.held.push(o.start..o.start);
            } else {
                if q == me {
                    self.own_rows = (row_of(o.start), row_of(o.end - 1));
                }
                let y0 = row_of(o.start).saturating_sub(2 * SPAN);
                let y1 = (row_of(o.end - 1) + 2 * SPAN + 1).min(ny);
                held_rows.push(y0..y1);
                self.held.push(row_start[y0]..row_start[y1]);
            }
            self.owned.push(o);
        }
        // Each particle to every rank that holds its row, with its sort key;
        // those this rank keeps stay in place (no copy through a message).
        let mut send: Vec<Wire> = (0..size).map(|_| Wire::default()).collect();
        let mut kept: Vec<(u64, Option<&[u8]>, usize)> = Vec::new();
        for (&c, i) in cell.iter().zip(self.own.clone()) {
            let y = c as usize / nx;
            let key = (u64::from(c) << 32) | (self.first + i) as u64;
            for (q, rows) in held_rows.iter().enumerate() {
                if rows.contains(&y) {
                    if q == me {
                        kept.push((key, None, i));
                    } else {
                        self.put(&mut send[q], pt, i, key);
                    }
                }
            }
        }
        let got = self.exchange(send.into_iter().map(|w| w.0).collect());
        let rec = self.record_len();
        let mut recs = kept;
        recs.extend(got.iter().flat_map(|m| m.chunks_exact(rec)).map(|b| {
            (
                u64::from_le_bytes(b[..8].try_into().expect("key")),
                Some(b),
                0,
            )
        }));
        recs.par_sort_unstable_by_key(|r| r.0);
        let held = self.held[me].clone();
        assert_eq!(recs.len(), held.len(), "rank {me}: held particles");
        let mut new = Particles::default();
        for (_, b, i) in &recs {
            match b {
                Some(b) => self.take(&mut new, &b[8..]),
                None => new.push_from(pt, *i),
            }
        }
        *pt = new;
        let cell_of: Vec<u32> = recs.iter().map(|r| (r.0 >> 32) as u32).collect();
        let own = self.owned[me].clone();
        let local_blocks = if own.is_empty() {
            Vec::new()
        } else {
            blocks[k[me]..=k[me + 1]]
                .iter()
                .map(|&b| b - held.start as u32)
                .collect()
        };
        cells.set_sorted(cell_of, local_blocks);
        self.halo = true;
        self.first = held.start;
        self.own = own.start - held.start..own.end - held.start;
    }

    fn record_len(&self) -> usize {
        // key, pos, vel, rho, mass, kind, id, acc, drho, xsph, [vmean], [vel_prev, rho_prev],
        // [acc_prev, drho_prev], [rho_atm]
        8 + 16
            + 16
            + 8
            + 8
            + 1
            + 4
            + 16
            + 8
            + 16
            + if self.has_vmean { 16 } else { 0 }
            + if self.has_prev { 24 } else { 0 }
            + if self.has_rates_prev { 24 } else { 0 }
            + if self.has_atm { 8 } else { 0 }
    }

    fn put(&self, w: &mut Wire, pt: &Particles, i: usize, key: u64) {
        w.u64(key);
        w.vec2(&pt.pos[i]);
        w.vec2(&pt.vel[i]);
        w.f64(pt.rho[i]);
        w.f64(pt.mass[i]);
        w.u8(pt.kind[i] as u8);
        w.u32(pt.id[i]);
        w.vec2(&pt.acc[i]);
        w.f64(pt.drho[i]);
        w.vec2(&pt.xsph[i]);
        if self.has_vmean {
            w.vec2(&pt.vmean[i]);
        }
        if self.has_prev {
            w.vec2(&pt.vel_prev[i]);
            w.f64(pt.rho_prev[i]);
        }
        if self.has_rates_prev {
            w.vec2(&pt.acc_prev[i]);
            w.f64(pt.drho_prev[i]);
        }
        if self.has_atm {
            w.f64(pt.rho_atm[i]);
        }
    }

    fn take(&self, pt: &mut Particles, b: &[u8]) {
        let mut r = Read::new(b);
        pt.pos.push(r.vec2());
        pt.vel.push(r.vec2());
        pt.rho.push(r.f64());
        pt.mass.push(r.f64());
        pt.kind.push(kind_of(r.u8()));
        pt.id.push(r.u32());
        pt.acc.push(r.vec2());
        pt.drho.push(r.f64());
        pt.xsph.push(r.vec2());
        if self.has_vmean {
            pt.vmean.push(r.vec2());
        }
        if self.has_prev {
            pt.vel_prev.push(r.vec2());
            pt.rho_prev.push(r.f64());
        }
        if self.has_rates_prev {
            pt.acc_prev.push(r.vec2());
            pt.drho_prev.push(r.f64());
        }
        if self.has_atm {
            pt.rho_atm.push(r.f64());
        }
    }

    /// Fetch the halo's positions, velocities and densities (and the Verlet
    /// scheme's older density) from their owners: after a drift, a kick or a
    /// shift since the sort.
    pub fn refresh(&self, pt: &mut Particles) {
        let (me, size) = (self.rank(), self.size());
        let mine = &self.owned[me];
        let send = (0..size)
            .map(|q| {
                let mut w = Wire::default();
                if q != me {
                    for g in overlap(mine, &self.held[q]) {
                        let i = g - self.first;
                        w.vec2(&pt.pos[i]);
                        w.vec2(&pt.vel[i]);
                        w.f64(pt.rho[i]);
                        if self.has_prev {
                            w.f64(pt.rho_prev[i]);
                        }
                    }
                }
                w.0
            })
            .collect();
        let got = self.exchange(send);
        for (q, m) in got.iter().enumerate() {
            if q == me {
                continue;
            }
            let mut r = Read::new(m);
            for g in overlap(&self.owned[q], &self.held[me]) {
                let i = g - self.first;
                pt.pos[i] = r.vec2();
                pt.vel[i] = r.vec2();
                pt.rho[i] = r.f64();
                if self.has_prev {
                    pt.rho_prev[i] = r.f64();
                }
            }
            debug_assert!(r.done());
        }
    }

    /// Whether the halo and cell list are the last sort's (not after a
    /// restore): what neighbour queries between steps need.
    pub fn has_halo(&self) -> bool {
        self.halo
    }

    /// The global sorted index of local particle i.
    pub fn global_index(&self, i: usize) -> usize {
        self.first + i
    }

    /// Take back a state (see `Simulation::restore`): a whole run's,
    /// checked against the run and dealt out as at the start, or this rank's
    /// own share as saved. Returns this rank's part. Collective.
    pub fn restore(&mut self, mut s: State, now: &Particles) -> Result<State, String> {
        let n_now = self.sum_counts([self.own.len()])[0];
        let first = match s.share {
            Some(first) => first,
            None => {
                let n = s.particles.len();
                if n != n_now || s.pressure.len() != n {
                    return Err(format!(
                        "the saved state has {n} particles, the case makes {n_now}"
                    ));
                }
                if s.particles.vmean.is_empty() == self.has_vmean {
                    return Err(
                        "the saved state and the case disagree on the damping zones' running mean"
                            .into(),
                    );
                }
                if s.particles.vel_prev.is_empty() == self.has_prev
                    || s.particles.acc_prev.is_empty() == self.has_rates_prev
                {
                    return Err("the saved state and the case disagree on time.scheme".into());
                }
                if s.particles.rho_atm.is_empty() == self.has_atm {
                    return Err("the saved state and the case disagree on air.cavities".into());
                }
                let mine: [usize; 4] = std::array::from_fn(|k| {
                    now.kind[self.own.clone()]
                        .iter()
                        .filter(|x| **x as usize == k)
                        .count()
                });
                let counts = self.sum_counts(mine);
                for (k, c) in counts.iter().enumerate() {
                    if s.particles
                        .kind
                        .iter()
                        .filter(|x| **x as usize == k)
                        .count()
                        != *c
                    {
                        return Err(format!(
                            "the saved state has a different number of {:?} particles",
                            kind_of(k as u8)
                        ));
                    }
                }
                let (rank, size) = (self.rank(), self.size());
                let r = rank * n / size..(rank + 1) * n / size;
                keep(&mut s.particles, r.clone());
                keep_range(&mut s.pressure, r.clone());
                s.share = Some(r.start);
                r.start
            }
        };
        self.first = first;
        self.own = 0..s.particles.len();
        self.halo = false;
        Ok(s)
    }

    /// Every rank's share of a state to rank 0, as the whole run's (in rank
    /// order: the sorted order); the other ranks get one without particles.
    pub fn gather_state(&self, s: State) -> State {
        let mut w = Wire::default();
        for i in 0..s.particles.len() {
            self.put(&mut w, &s.particles, i, 0);
            w.f64(s.pressure[i]);
        }
        let rec = self.record_len() + 8;
        let mut all = State {
            particles: Particles::default(),
            pressure: Vec::new(),
            share: None,
            ..s
        };
        for m in self.gather_to_root(w.0) {
            for b in m.chunks_exact(rec) {
                self.take(&mut all.particles, &b[8..rec - 8]);
                all.pressure.push(f64::from_le_bytes(
                    b[rec - 8..].try_into().expect("pressure"),
                ));
            }
        }
        all
    }

    /// Sums of the particle counts of every rank.
    pub fn sum_counts<const N: usize>(&self, c: [usize; N]) -> [usize; N] {
        let mut w = Wire::default();
        for &k in &c {
            w.u64(k as u64);
        }
        let mut out = [0usize; N];
        for m in self.allgather(w.0) {
            let mut r = Read::new(&m);
            for o in out.iter_mut() {
                *o += r.u64() as usize;
            }
        }
        out
    }

    /// [`crate::diagnostics::deterministic_sum`] over the whole run, given
    /// this rank's values of its own particles in order: the same chunks of
    /// the sorted whole, summed the same way (a chunk split between ranks is
    /// summed from its values in order), so the same bits.
    pub fn sum_chunks(&self, own: &[f64]) -> f64 {
        use crate::diagnostics::CHUNK;
        let g0 = self.first + self.own.start;
        let mut w = Wire::default();
        let mut i = 0;
        while i < own.len() {
            let g = g0 + i;
            let c = g / CHUNK;
            let end = ((c + 1) * CHUNK - g0).min(own.len());
            let whole = g.is_multiple_of(CHUNK) && end - i == CHUNK;
            w.u64(c as u64);
            w.u8(whole as u8);
            if whole {
                w.f64(own[i..end].iter().sum());
            } else {
                w.u64((end - i) as u64);
                for &v in &own[i..end] {
                    w.f64(v);
                }
            }
            i = end;
        }
        // Chunk by chunk, in order: a whole chunk's sum, or the values of a
        // split one from the ranks in turn.
        let mut chunks: Vec<(u64, Vec<f64>, Option<f64>)> = Vec::new();
        for m in self.allgather(w.0) {
            let mut r = Read::new(&m);
            while !r.done() {
                let c = r.u64();
                let whole = r.u8() == 1;
                if chunks.last().is_none_or(|l| l.0 != c) {
                    chunks.push((c, Vec::new(), None));
                }
                let last = chunks.last_mut().expect("a chunk");
                if whole {
                    last.2 = Some(r.f64());
                } else {
                    for _ in 0..r.u64() {
                        last.1.push(r.f64());
                    }
                }
            }
        }
        let partial: Vec<f64> = chunks
            .iter()
            .map(|(_, vals, whole)| whole.unwrap_or_else(|| vals.iter().sum()))
            .collect();
        partial.iter().sum()
    }

    /// Every rank's count and first offenders (by id) as one: the count
    /// summed, the first five by id.
    pub fn merge_offenders(&self, count: usize, first: Vec<Offender>) -> (usize, Vec<Offender>) {
        let mut w = Wire::default();
        w.u64(count as u64);
        for o in &first {
            w.u32(o.id);
            w.vec2(&o.pos);
            w.f64(o.value);
        }
        let (mut n, mut all) = (0, Vec::new());
        for m in self.allgather(w.0) {
            let mut r = Read::new(&m);
            n += r.u64() as usize;
            while !r.done() {
                all.push(Offender {
                    id: r.u32(),
                    pos: r.vec2(),
                    value: r.f64(),
                });
            }
        }
        all.sort_by_key(|o| o.id);
        all.truncate(5);
        (n, all)
    }

    /// Whether a point's neighbours (one support) are all held here: its
    /// cell row lies within SPAN rows of this rank's own rows.
    pub fn sees(&self, cells: &CellList, x: &Vec2) -> bool {
        let own = &self.owned[self.rank()];
        if own.is_empty() || !cells.contains(x) {
            return false;
        }
        let row = cells.cell_index(x) as usize / cells.nx;
        let (r0, r1) = self.own_rows;
        row + SPAN >= r0 && row <= r1 + SPAN
    }

    /// Point samples taken on every rank: each one from the first rank that
    /// sees all of its points (`exact`), else rank 0's (a point off the grid,
    /// which every rank finds dry). Collective; every rank gets them all.
    pub fn pick_samples(&self, local: &[Sample], exact: &[bool]) -> Vec<Sample> {
        let mut w = Wire::default();
        for (s, &e) in local.iter().zip(exact) {
            w.u8(e as u8);
            w.f64(s.pressure);
            w.f64(s.shepard);
            w.u8(s.valid as u8);
        }
        let mut out: Vec<Option<Sample>> = vec![None; local.len()];
        let mut first: Vec<Sample> = Vec::new();
        for (q, m) in self.allgather(w.0).into_iter().enumerate() {
            let mut r = Read::new(&m);
            for o in out.iter_mut() {
                let e = r.u8() == 1;
                let s = Sample {
                    pressure: r.f64(),
                    shepard: r.f64(),
                    valid: r.u8() == 1,
                };
                if q == 0 {
                    first.push(s);
                }
                if e && o.is_none() {
                    *o = Some(s);
                }
            }
        }
        out.into_iter()
            .zip(first)
            .map(|(o, f)| o.unwrap_or(f))
            .collect()
    }

    /// The largest of each value over the ranks.
    pub fn max(&self, v: &[f64]) -> Vec<f64> {
        let mut w = Wire::default();
        for &x in v {
            w.f64(x);
        }
        let mut out = vec![f64::NEG_INFINITY; v.len()];
        for m in self.allgather(w.0) {
            let mut r = Read::new(&m);
            for o in out.iter_mut() {
                *o = o.max(r.f64());
            }
        }
        out
    }

    /// The per-particle body loads of all ranks, in rank order (the one
    /// process's particle order), summed in that order.
    pub fn sum_in_order(&self, terms: &[(Vec2, f64)]) -> (Vec2, f64) {
        let mut w = Wire::default();
        for (f, m) in terms {
            w.vec2(f);
            w.f64(*m);
        }
        let mut sum = (Vec2::zeros(), 0.0);
        for m in self.allgather(w.0) {
            let mut r = Read::new(&m);
            while !r.done() {
                let (f, mz) = (r.vec2(), r.f64());
                sum = (sum.0 + f, sum.1 + mz);
            }
        }
        sum
    }

    /// One verdict from every rank's check: the first failing check of any
    /// rank (the checks run in a fixed order), its count summed and its
    /// first offenders by id, as one process reports it.
    ///
    /// `maxima` rides along: each value's largest over the ranks comes back
    /// with the verdict (the time step's speeds, in the same exchange).
    pub fn agree(
        &self,
        local: Result<(), Instability>,
        order: &[&str],
        maxima: &[f64],
    ) -> (Result<(), Instability>, Vec<f64>) {
        let mut w = Wire::default();
        for &x in maxima {
            w.f64(x);
        }
        match &local {
            Ok(()) => w.u8(0),
            Err(e) => {
                w.u8(1);
                let rank = order.iter().position(|q| e.quantity.starts_with(q));
                w.u64(rank.unwrap_or(order.len()) as u64);
                w.str(&e.quantity);
                w.u64(e.step);
                w.f64(e.time);
                w.u64(e.count as u64);
                w.u64(e.offenders.len() as u64);
                for o in &e.offenders {
                    w.u32(o.id);
                    w.vec2(&o.pos);
                    w.f64(o.value);
                }
            }
        }
        let mut worst: Option<(u64, Instability)> = None;
        let mut most = vec![f64::NEG_INFINITY; maxima.len()];
        for m in self.allgather(w.0) {
            let mut r = Read::new(&m);
            for x in most.iter_mut() {
                *x = x.max(r.f64());
            }
            if r.u8() == 0 {
                continue;
            }
            let which = r.u64();
            let mut e = Instability {
                quantity: r.str(),
                step: r.u64(),
                time: r.f64(),
                count: r.u64() as usize,
                offenders: Vec::new(),
            };
            for _ in 0..r.u64() {
                e.offenders.push(Offender {
                    id: r.u32(),
                    pos: r.vec2(),
                    value: r.f64(),
                });
            }
            match &mut worst {
                Some((w, acc)) if *w == which => {
                    acc.count += e.count;
                    acc.offenders.append(&mut e.offenders);
                }
                Some((w, _)) if *w < which => {}
                _ => worst = Some((which, e)),
            }
        }
        let verdict = match worst {
            None => Ok(()),
            Some((_, mut e)) => {
                e.offenders.sort_by_key(|o| o.id);
                e.offenders.truncate(5);
                Err(e)
            }
        };
        (verdict, most)
    }

    /// Every rank's bytes to every rank, by rank (rank order is the sorted
    /// order).
    pub fn all_gather(&self, bytes: Vec<u8>) -> Vec<Vec<u8>> {
        self.exchange(vec![bytes; self.size()])
    }

    /// Gather every rank's values of its own particles to rank 0, by rank
    /// (rank order is the sorted order); other ranks get nothing back.
    pub fn gather_to_root(&self, bytes: Vec<u8>) -> Vec<Vec<u8>> {
        let size = self.size();
        let mut send = vec![Vec::new(); size];
        send[0] = bytes;
        let got = self.exchange(send);
        if self.rank() == 0 {
            got
        } else {
            Vec::new()
        }
    }
}

impl Domain {
    /// Every rank's part of a frame (its own particles by id) to rank 0, as
    /// the whole run's frame by id; the other ranks get one without
    /// particles.
    pub fn gather_frame(&self, f: Frame) -> Frame {
        let mut w = Wire::default();
        for i in 0..f.id.len() {
            w.u32(f.id[i]);
            w.vec2(&f.pos[i]);
            w.vec2(&f.vel[i]);
            w.f64(f.rho[i]);
            w.f64(f.p[i]);
            w.u8(f.kind[i]);
            w.f64(f.mass[i]);
        }
        let mut all = Frame {
            time: f.time,
            step: f.step,
            ..Default::default()
        };
        let mut parts: Vec<(u32, Vec2, Vec2, f64, f64, u8, f64)> = Vec::new();
        for m in self.gather_to_root(w.0) {
            let mut r = Read::new(&m);
            while !r.done() {
                parts.push((
                    r.u32(),
                    r.vec2(),
                    r.vec2(),
                    r.f64(),
                    r.f64(),
                    r.u8(),
                    r.f64(),
                ));
            }
        }
        parts.sort_by_key(|p| p.0);
        for (id, pos, vel, rho, p, kind, mass) in parts {
            all.id.push(id);
            all.pos.push(pos);
            all.vel.push(vel);
            all.rho.push(rho);
            all.p.push(p);
            all.kind.push(kind);
            all.mass.push(mass);
        }
        all
    }
}

/// The global indices in both ranges.
fn overlap(a: &Range<usize>, b: &Range<usize>) -> Range<usize> {
    a.start.max(b.start)..a.end.min(b.end).max(a.start.max(b.start))
}

/// Keep the particles `r` of every array.
fn keep(pt: &mut Particles, r: Range<usize>) {
    keep_range(&mut pt.pos, r.clone());
    keep_range(&mut pt.vel, r.clone());
    keep_range(&mut pt.rho, r.clone());
    keep_range(&mut pt.mass, r.clone());
    keep_range(&mut pt.kind, r.clone());
    keep_range(&mut pt.id, r.clone());
    keep_range(&mut pt.acc, r.clone());
    keep_range(&mut pt.drho, r.clone());
    keep_range(&mut pt.xsph, r.clone());
    keep_range(&mut pt.vmean, r.clone());
    keep_range(&mut pt.vel_prev, r.clone());
    keep_range(&mut pt.rho_prev, r.clone());
    keep_range(&mut pt.acc_prev, r.clone());
    keep_range(&mut pt.drho_prev, r.clone());
    keep_range(&mut pt.rho_atm, r);
}

/// Keep the entries `r` of a per-particle array (unless it is empty).
pub fn keep_range<T>(v: &mut Vec<T>, r: Range<usize>) {
    if !v.is_empty() {
        v.truncate(r.end);
        v.drain(..r.start);
    }
}
