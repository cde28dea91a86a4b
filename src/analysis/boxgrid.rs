//! TISEAN's box-assisted neighbour search (Hegger, Kantz & Schreiber 1999): points keyed by
//! two coordinates are put in square boxes of side ε, box indices wrapped modulo G (a power
//! of two). Every point within ε of a query in both coordinates lies in the 3×3 boxes around
//! the query's box, so a search there followed by the full distance test is exact; wrapping
//! only adds candidates that the distance test rejects.

pub struct BoxGrid {
    mask: usize,
    g: usize,
    eps: f64,
    head: Vec<u32>,
    next: Vec<u32>,
}

const EMPTY: u32 = u32::MAX;

impl BoxGrid {
    /// A grid of G × G boxes, G = 2^bits.
    pub fn new(bits: u32) -> BoxGrid {
        let g = 1usize << bits;
        BoxGrid {
            mask: g - 1,
            g,
            eps: 1.0,
            head: vec![EMPTY; g * g],
            next: Vec::new(),
        }
    }

    #[inline]
    fn index(&self, a: f64, b: f64) -> (usize, usize) {
        (
            ((a / self.eps) as i64 as usize) & self.mask,
            ((b / self.eps) as i64 as usize) & self.mask,
        )
    }

    /// Put points 0..count in boxes of side `eps` by their keys (a, b) (rescaled data ≥ 0).
    pub fn fill(&mut self, eps: f64, count: usize, key: impl Fn(usize) -> (f64, f64)) {
        self.eps = eps;
        self.head.iter_mut().for_each(|h| *h = EMPTY);
        self.next.clear();
        self.next.resize(count, EMPTY);
        for j in 0..count {
            let (a, b) = key(j);
            let (x, y) = self.index(a, b);
            let cell = x * self.g + y;
            self.next[j] = self.head[cell];
            self.head[cell] = j as u32;
        }
    }

    /// Call `f(j)` for every stored point in the 3×3 boxes around key (a, b).
    #[inline]
    pub fn for_each_near(&self, a: f64, b: f64, mut f: impl FnMut(usize)) {
        let (x, y) = self.index(a, b);
        for dx in [self.mask, 0, 1] {
            let xx = (x + dx) & self.mask;
            for dy in [self.mask, 0, 1] {
                let yy = (y + dy) & self.mask;
                let mut j = self.head[xx * self.g + yy];
                while j != EMPTY {
                    f(j as usize);
                    j = self.next[j as usize];
                }
            }
        }
    }
}
