//! The lane arithmetic the pair law is written in once ([`super::pair_law::law`]): one contact
//! in `f64`, or four in an AVX2 register ([`Avx4`]). Each operation is one IEEE operation a
//! lane, never fused, so every lane type gives the bits of the `f64` one (`tests/fast_engine.rs`
//! pins the portable and the AVX2 builds to the same bits).

/// An IEEE double-precision value per lane, with the operations the pair law needs.
pub(super) trait Lane: Copy {
    /// A comparison's result per lane.
    type Mask: Copy;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn div(self, o: Self) -> Self;
    fn sqrt(self) -> Self;
    /// The sign flipped (−x, also for 0 and NaN).
    fn neg(self) -> Self;
    /// The sign cleared (|x|).
    fn abs(self) -> Self;
    /// `self` where `self > o`, else `o` (so `o` where either is NaN), as `maxpd`.
    fn max(self, o: Self) -> Self;
    /// `self ≤ o` (false where either is NaN).
    fn le(self, o: Self) -> Self::Mask;
    /// `self > o` (false where either is NaN).
    fn gt(self, o: Self) -> Self::Mask;
    /// `self < o` (false where either is NaN).
    fn lt(self, o: Self) -> Self::Mask;
    /// `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Whether `m` holds in every lane.
    fn all(m: Self::Mask) -> bool;
}

impl Lane for f64 {
    type Mask = bool;
    #[inline(always)]
    fn add(self, o: f64) -> f64 {
        self + o
    }
    #[inline(always)]
    fn sub(self, o: f64) -> f64 {
        self - o
    }
    #[inline(always)]
    fn mul(self, o: f64) -> f64 {
        self * o
    }
    #[inline(always)]
    fn div(self, o: f64) -> f64 {
        self / o
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn neg(self) -> f64 {
        -self
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, o: f64) -> f64 {
        if self > o {
            self
        } else {
            o
        }
    }
    #[inline(always)]
    fn le(self, o: f64) -> bool {
        self <= o
    }
    #[inline(always)]
    fn gt(self, o: f64) -> bool {
        self > o
    }
    #[inline(always)]
    fn lt(self, o: f64) -> bool {
        self < o
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
}

/// a · b, summed in the order (a₀b₀ + a₁b₁) + a₂b₂ of the reference's vectors.
#[inline(always)]
pub(super) fn dot<L: Lane>(a: [L; 3], b: [L; 3]) -> L {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
}

/// Whether a listed pair at separation `d` = x_i − x_j touches (|d|² < `c2`) and whether it
/// is closer than the overlap guard (|d|² < `guard2`): the compaction's test, written once for
/// the portable and the AVX2 builds ([`super::grid::touching_pairs`]).
#[inline(always)]
pub(super) fn closeness<L: Lane>(d: [L; 3], c2: L, guard2: L) -> (L::Mask, L::Mask) {
    let d2 = dot(d, d);
    (d2.lt(c2), d2.lt(guard2))
}

#[cfg(target_arch = "x86_64")]
pub(super) use avx::Avx4;

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::Lane;
    use std::arch::x86_64::*;

    /// Four lanes in an AVX2 register. A value exists only by [`Avx4::new`], whose caller
    /// vouches for AVX2, so the safe operations below run only on a CPU that has it.
    #[derive(Clone, Copy)]
    pub(in crate::dem::fast) struct Avx4(__m256d);

    impl Avx4 {
        /// # Safety
        /// The CPU has AVX2 (every operation on the value, and on those made from it, uses it).
        #[inline(always)]
        pub(in crate::dem::fast) unsafe fn new(v: __m256d) -> Avx4 {
            Avx4(v)
        }

        #[inline(always)]
        pub(in crate::dem::fast) fn get(self) -> __m256d {
            self.0
        }
    }

    /// One intrinsic a lane operation.
    macro_rules! via {
        ($name:ident, $op:ident) => {
            #[inline(always)]
            fn $name(self, o: Avx4) -> Avx4 {
                // SAFETY: an `Avx4` exists only where the CPU has AVX2 (`Avx4::new`).
                Avx4(unsafe { $op(self.0, o.0) })
            }
        };
    }

    impl Lane for Avx4 {
        type Mask = Avx4;
        via!(add, _mm256_add_pd);
        via!(sub, _mm256_sub_pd);
        via!(mul, _mm256_mul_pd);
        via!(div, _mm256_div_pd);
        via!(max, _mm256_max_pd);
        #[inline(always)]
        fn sqrt(self) -> Avx4 {
            // SAFETY: as `via!`.
            Avx4(unsafe { _mm256_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn neg(self) -> Avx4 {
            // SAFETY: as `via!`.
            Avx4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
        #[inline(always)]
        fn abs(self) -> Avx4 {
            // SAFETY: as `via!`.
            Avx4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn le(self, o: Avx4) -> Avx4 {
            // SAFETY: as `via!`.
            Avx4(unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn gt(self, o: Avx4) -> Avx4 {
            // SAFETY: as `via!`.
            Avx4(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn lt(self, o: Avx4) -> Avx4 {
            // SAFETY: as `via!`.
            Avx4(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn select(m: Avx4, a: Avx4, b: Avx4) -> Avx4 {
            // SAFETY: as `via!`.
            Avx4(unsafe { _mm256_blendv_pd(b.0, a.0, m.0) })
        }
        #[inline(always)]
        fn all(m: Avx4) -> bool {
            // SAFETY: as `via!`.
            unsafe { _mm256_movemask_pd(m.0) == 0b1111 }
        }
    }
}
