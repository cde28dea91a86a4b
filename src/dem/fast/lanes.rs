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

#[cfg(test)]
mod tests {
    //! Every lane operation is its one IEEE operation: on `f64` by hand (signed zeros, NaN
    //! and the `maxpd` rule included), and on [`Avx4`] bit for bit the `f64` one in every
    //! lane, on random values and the special ones. Catches a lane operation swapped, a
    //! comparison of the wrong sense or NaN rule, a sign mask lost, and a lane mixed up; the
    //! pair law's bit-equality across builds rests on these.
    use super::*;

    #[test]
    fn the_f64_lane_by_hand() {
        assert_eq!(
            (3.0.add(2.0), 3.0.sub(2.0), 3.0.mul(2.0), 3.0.div(2.0)),
            (5.0, 1.0, 6.0, 1.5)
        );
        // Called as `Lane::…`: f64's own max, sqrt and abs would shadow the lane's.
        assert_eq!(
            (Lane::sqrt(9.0f64), 2.0.neg(), Lane::abs(-2.0f64)),
            (3.0, -2.0, 2.0)
        );
        assert!(0.0.neg().is_sign_negative() && Lane::abs(-0.0f64).is_sign_positive());
        // maxpd: the second operand where either is NaN or they are equal.
        assert_eq!((Lane::max(3.0f64, 2.0), Lane::max(2.0f64, 3.0)), (3.0, 3.0));
        assert_eq!(Lane::max(f64::NAN, 1.0), 1.0);
        assert!(Lane::max(1.0f64, f64::NAN).is_nan());
        assert!(Lane::max(0.0f64, -0.0).is_sign_negative());
        assert!(1.0.le(1.0) && !2.0.le(1.0) && !f64::NAN.le(1.0));
        assert!(2.0.gt(1.0) && !1.0.gt(1.0) && !f64::NAN.gt(1.0));
        assert!(1.0.lt(2.0) && !1.0.lt(1.0) && !1.0.lt(f64::NAN));
        assert_eq!(
            (f64::select(true, 1.0, 2.0), f64::select(false, 1.0, 2.0)),
            (1.0, 2.0)
        );
        assert!(f64::all(true) && !f64::all(false));
        // (1·4 + 2·5) + 3·6 and the compaction's two tests.
        assert_eq!(dot([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]), 32.0);
        assert_eq!(closeness([1.0, 2.0, 2.0], 9.5, 9.0), (true, false));
        assert_eq!(closeness([1.0, 2.0, 2.0], 9.0, 10.0), (false, true));
    }

    #[cfg(target_arch = "x86_64")]
    mod avx {
        use super::super::*;
        use proptest::prelude::*;
        use std::arch::x86_64::*;

        fn lanes(v: Avx4) -> [f64; 4] {
            let mut out = [0.0; 4];
            // SAFETY: an `Avx4` exists only where the CPU has AVX2; the store is unaligned.
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v.get()) };
            out
        }

        /// An operation's name, its result on the lanes, and the `f64` operation it must equal.
        type Case<T> = (&'static str, Avx4, fn(f64, f64) -> T);

        fn same(a: f64, b: f64) -> bool {
            a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
        }

        fn value() -> impl Strategy<Value = f64> {
            prop_oneof![
                -1e3f64..1e3,
                prop::sample::select(vec![0.0, -0.0, 1.0, -1.0, f64::NAN, f64::INFINITY, 1e-310]),
            ]
        }

        proptest! {
            #[test]
            fn every_avx4_lane_is_the_f64_operation(
                a in prop::array::uniform4(value()),
                b in prop::array::uniform4(value()),
            ) {
                if !std::arch::is_x86_feature_detected!("avx2") {
                    return Ok(());
                }
                // SAFETY: the CPU has AVX2 (checked above).
                let (x, y) = unsafe {
                    (Avx4::new(_mm256_loadu_pd(a.as_ptr())), Avx4::new(_mm256_loadu_pd(b.as_ptr())))
                };
                // SAFETY: as above.
                let one = |v: f64| unsafe { Avx4::new(_mm256_set1_pd(v)) };
                let mask = |m: Avx4| lanes(Avx4::select(m, one(1.0), one(0.0)));
                let ops: [Case<f64>; 9] = [
                    ("add", x.add(y), |a, b| a.add(b)),
                    ("sub", x.sub(y), |a, b| a.sub(b)),
                    ("mul", x.mul(y), |a, b| a.mul(b)),
                    ("div", x.div(y), |a, b| a.div(b)),
                    ("max", x.max(y), |a, b| Lane::max(a, b)),
                    ("sqrt", x.sqrt(), |a, _| Lane::sqrt(a)),
                    ("neg", x.neg(), |a, _| a.neg()),
                    ("abs", x.abs(), |a, _| Lane::abs(a)),
                    ("select", Avx4::select(x.lt(y), x, y), |a, b| f64::select(a.lt(b), a, b)),
                ];
                for (name, v, f) in ops {
                    let got = lanes(v);
                    for l in 0..4 {
                        prop_assert!(same(got[l], f(a[l], b[l])), "{} lane {}: {} {} -> {}", name, l, a[l], b[l], got[l]);
                    }
                }
                let tests: [Case<bool>; 3] = [
                    ("le", x.le(y), |a, b| a.le(b)),
                    ("gt", x.gt(y), |a, b| a.gt(b)),
                    ("lt", x.lt(y), |a, b| a.lt(b)),
                ];
                for (name, m, f) in tests {
                    let got = mask(m);
                    for l in 0..4 {
                        prop_assert_eq!(got[l] == 1.0, f(a[l], b[l]), "{} lane {}: {} {}", name, l, a[l], b[l]);
                    }
                    prop_assert_eq!(Avx4::all(m), (0..4).all(|l| f(a[l], b[l])), "all({})", name);
                }
            }
        }
    }
}
