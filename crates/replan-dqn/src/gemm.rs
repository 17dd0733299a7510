//! A small f32 matrix product for the learner: `C = init + A B` with fused multiply-adds,
//! vectorised over the columns of `B` and `C` with the widest SIMD the CPU has (AVX-512, AVX2 + FMA,
//! or scalar), chosen at run time through `pulp` (no `unsafe` here).
//!
//! Every element of `C` is computed the same way on every path: `acc = init`, then
//! `acc = fma(a(m, k), B[k, n], acc)` for k = 0, 1, ... in order. The SIMD lanes are independent
//! columns, so results are bit-identical whatever the vector width; only the speed differs.
//! (Without hardware FMA, `f32::mul_add` is exact in software: same results, much slower.)

use pulp::{Arch, Simd, WithSimd};

/// Column counts (`n`, `ldb`, `ldc`) must be multiples of this (16 lanes = one AVX-512 vector).
pub const COL_MULTIPLE: usize = 16;

/// Initial value of each element of `C`.
#[derive(Debug, Clone, Copy)]
pub enum Init<'a> {
    /// 0.
    Zero,
    /// `bias[m]` for every column of row m.
    RowBias(&'a [f32]),
}

/// `C[m, 0..n] = init + sum_k a(m, k) B[k, 0..n]` for m in 0..rows, where
/// `a(m, k) = a[m * a_rs + k * a_cs]`, `B[k, j] = b[k * ldb + j]`, `C[m, j] = c[m * ldc + j]`.
pub struct Product<'a> {
    pub rows: usize,
    pub inner: usize,
    pub n: usize,
    pub a: &'a [f32],
    pub a_rs: usize,
    pub a_cs: usize,
    pub b: &'a [f32],
    pub ldb: usize,
    pub c: &'a mut [f32],
    pub ldc: usize,
    pub init: Init<'a>,
}

/// Runs `op` with the best SIMD instruction set of this CPU enabled (detected once).
pub fn dispatch<Op: WithSimd>(op: Op) -> Op::Output {
    Arch::new().dispatch(op)
}

/// The product on SIMD token `simd` (call inside [`dispatch`]).
#[inline(always)]
pub fn product<S: Simd>(simd: S, p: Product<'_>) {
    assert!(
        p.n.is_multiple_of(COL_MULTIPLE)
            && p.ldb >= p.n
            && p.ldc >= p.n
            && (p.inner == 0 || p.b.len() >= (p.inner - 1) * p.ldb + p.n)
            && (p.rows == 0 || p.c.len() >= (p.rows - 1) * p.ldc + p.n),
        "gemm: inconsistent shapes"
    );
    let nv = p.n / S::F32_LANES;
    let a = AView {
        inner: p.inner,
        a: p.a,
        a_rs: p.a_rs,
        a_cs: p.a_cs,
        init: p.init,
    };
    let mut m0 = 0;
    while m0 + 4 <= p.rows {
        row_block::<S, 4>(simd, &a, p.b, p.ldb, p.c, p.ldc, m0, nv);
        m0 += 4;
    }
    while m0 < p.rows {
        row_block::<S, 1>(simd, &a, p.b, p.ldb, p.c, p.ldc, m0, nv);
        m0 += 1;
    }
}

/// The A operand and the initial values.
struct AView<'a> {
    inner: usize,
    a: &'a [f32],
    a_rs: usize,
    a_cs: usize,
    init: Init<'a>,
}

#[inline(always)]
fn row_block<S: Simd, const MR: usize>(
    simd: S,
    a: &AView<'_>,
    b: &[f32],
    ldb: usize,
    c: &mut [f32],
    ldc: usize,
    m0: usize,
    nv: usize,
) {
    // 4 rows x 4 vectors = 16 accumulators fit AVX-512's 32 registers; AVX2 has 16, so 4 x 2
    let wide = S::F32_LANES >= 16;
    let mut v0 = 0;
    if wide {
        while v0 + 4 <= nv {
            tile::<S, MR, 4>(simd, a, b, ldb, c, ldc, m0, v0);
            v0 += 4;
        }
    }
    while v0 + 2 <= nv {
        tile::<S, MR, 2>(simd, a, b, ldb, c, ldc, m0, v0);
        v0 += 2;
    }
    while v0 < nv {
        tile::<S, MR, 1>(simd, a, b, ldb, c, ldc, m0, v0);
        v0 += 1;
    }
}

#[inline(always)]
fn tile<S: Simd, const MR: usize, const NV: usize>(
    simd: S,
    a: &AView<'_>,
    b: &[f32],
    ldb: usize,
    c: &mut [f32],
    ldc: usize,
    m0: usize,
    v0: usize,
) {
    let lanes = S::F32_LANES;
    let col = v0 * lanes;
    let mut acc = [[simd.splat_f32s(0.0); NV]; MR];
    if let Init::RowBias(bias) = a.init {
        for (r, row) in acc.iter_mut().enumerate() {
            *row = [simd.splat_f32s(bias[m0 + r]); NV];
        }
    }
    for k in 0..a.inner {
        let (bv, _) = S::as_simd_f32s(&b[k * ldb + col..k * ldb + col + NV * lanes]);
        let bvals: [S::f32s; NV] = core::array::from_fn(|j| bv[j]);
        for (r, row) in acc.iter_mut().enumerate() {
            let x = simd.splat_f32s(a.a[(m0 + r) * a.a_rs + k * a.a_cs]);
            for j in 0..NV {
                row[j] = simd.mul_add_f32s(x, bvals[j], row[j]);
            }
        }
    }
    for (r, row) in acc.iter().enumerate() {
        let start = (m0 + r) * ldc + col;
        let (cv, _) = S::as_mut_simd_f32s(&mut c[start..start + NV * lanes]);
        cv.copy_from_slice(row);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Run<'a>(Product<'a>);

    impl WithSimd for Run<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) {
            product(simd, self.0);
        }
    }

    fn reference(
        rows: usize,
        inner: usize,
        n: usize,
        a: &[f32],
        a_rs: usize,
        a_cs: usize,
        b: &[f32],
        bias: Option<&[f32]>,
    ) -> Vec<f32> {
        let mut c = vec![0f32; rows * n];
        for m in 0..rows {
            for j in 0..n {
                let mut acc = bias.map_or(0.0, |b| b[m]);
                for k in 0..inner {
                    acc = a[m * a_rs + k * a_cs].mul_add(b[k * n + j], acc);
                }
                c[m * n + j] = acc;
            }
        }
        c
    }

    #[test]
    fn equals_the_scalar_fma_loop_bit_for_bit() {
        // shapes with row and vector tails: 7 rows, 80 columns (5 AVX-512 or 10 AVX2 vectors)
        for &(rows, inner, n) in &[
            (7usize, 13usize, 80usize),
            (4, 1, 16),
            (2, 128, 128),
            (128, 62, 128),
        ] {
            let a: Vec<f32> = (0..rows * inner).map(|i| (0.37 * i as f32).sin()).collect();
            let b: Vec<f32> = (0..inner * n)
                .map(|i| (0.11 * i as f32).cos() * 3.0)
                .collect();
            let bias: Vec<f32> = (0..rows).map(|i| i as f32 * 0.25 - 1.0).collect();
            // A row-major, and A read transposed from a column-major copy
            let mut at = vec![0f32; rows * inner];
            for m in 0..rows {
                for k in 0..inner {
                    at[k * rows + m] = a[m * inner + k];
                }
            }
            let expect = reference(rows, inner, n, &a, inner, 1, &b, Some(&bias));
            let mut c = vec![f32::NAN; rows * n];
            dispatch(Run(Product {
                rows,
                inner,
                n,
                a: &a,
                a_rs: inner,
                a_cs: 1,
                b: &b,
                ldb: n,
                c: &mut c,
                ldc: n,
                init: Init::RowBias(&bias),
            }));
            assert!(
                c.iter()
                    .zip(&expect)
                    .all(|(x, y)| x.to_bits() == y.to_bits())
            );
            let mut c2 = vec![f32::NAN; rows * n];
            dispatch(Run(Product {
                rows,
                inner,
                n,
                a: &at,
                a_rs: 1,
                a_cs: rows,
                b: &b,
                ldb: n,
                c: &mut c2,
                ldc: n,
                init: Init::RowBias(&bias),
            }));
            assert_eq!(c, c2);
            // the scalar fallback (no SIMD) gives the same bits
            let mut c3 = vec![f32::NAN; rows * n];
            Run(Product {
                rows,
                inner,
                n,
                a: &a,
                a_rs: inner,
                a_cs: 1,
                b: &b,
                ldb: n,
                c: &mut c3,
                ldc: n,
                init: Init::RowBias(&bias),
            })
            .with_simd(pulp::Scalar);
            assert_eq!(c, c3);
            let zero = reference(rows, inner, n, &a, inner, 1, &b, None);
            dispatch(Run(Product {
                rows,
                inner,
                n,
                a: &a,
                a_rs: inner,
                a_cs: 1,
                b: &b,
                ldb: n,
                c: &mut c2,
                ldc: n,
                init: Init::Zero,
            }));
            assert!(
                c2.iter()
                    .zip(&zero)
                    .all(|(x, y)| x.to_bits() == y.to_bits())
            );
        }
    }
}
