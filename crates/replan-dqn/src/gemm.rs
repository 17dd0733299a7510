//! The learner's f32 matrix product `C = A B (+ bias)`, with the summation order of candle's CPU
//! matmul (the `gemm` 0.19 crate as candle 0.11 builds it: AVX2 + FMA kernels, no AVX-512) so
//! that the host learner reproduces the candle learner bit for bit; vectorised over the columns
//! of `B` and `C` with the widest SIMD the CPU has (AVX-512, AVX2 + FMA or scalar, chosen at run
//! time through `pulp`, no `unsafe`).
//!
//! Two orders, both per element of `C` (SIMD lanes are independent columns, so the results do
//! not depend on the vector width):
//! - [`Sum::Chain`] (gemm's packed microkernel): `acc = 0`, then
//!   `acc = fma(a(m, k), B[k, j], acc)` for k = 0, 1, ... in order. Valid for inner sizes up to
//!   512 (gemm's smallest depth block; longer sums are split into blocks). Inner sizes 1 and 2
//!   go to gemm's `gevv`, without fma: `a0 b0`, or `a1 b1 + a0 b0` with both products rounded.
//! - [`Sum::Lanes8`] (gemm's "horizontal" dot-product kernel, which it takes when C has at most
//!   256 elements and A, B^T are row-major): eight partial fma chains, term k on chain k mod 8
//!   (a ragged last chunk adds +0 to the chains it does not reach), folded
//!   ((p0 + p4) + (p2 + p6)) + ((p1 + p5) + (p3 + p7)).
//!
//! The bias, if any, is added after the sum is rounded (candle: matmul, then broadcast_add).

use pulp::{Arch, Simd, WithSimd};

/// Column counts (`cols`, `ldb`, `ldc`) must be multiples of this (one AVX-512 vector).
pub(crate) const COL_MULTIPLE: usize = 16;
/// Longest inner size whose [`Sum::Chain`] is gemm's (one depth block).
pub(crate) const MAX_INNER: usize = 512;
/// Rows of A packed together (the register tile's height).
const MR: usize = 4;

/// Summation order of every element of C.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Sum {
    Chain,
    Lanes8,
}

/// `C[m, j] = sum_k a(m, k) B[k, j] (+ bias[m])` for m < rows, j < cols, where
/// `a(m, k) = a[m * a_rs + k * a_cs]`, `B[k, j] = b[k * ldb + j]`, `C[m, j] = c[m * ldc + j]`.
pub(crate) struct Product<'a> {
    pub rows: usize,
    pub inner: usize,
    pub cols: usize,
    pub a: &'a [f32],
    pub a_rs: usize,
    pub a_cs: usize,
    pub b: &'a [f32],
    pub ldb: usize,
    pub c: &'a mut [f32],
    pub ldc: usize,
    pub bias: Option<&'a [f32]>,
    pub sum: Sum,
}

/// The best instruction set of this CPU (detected once per process by std).
pub(crate) fn arch() -> Arch {
    Arch::new()
}

/// Runs `op` with that instruction set enabled.
pub(crate) fn dispatch<Op: WithSimd>(arch: Arch, op: Op) -> Op::Output {
    arch.dispatch(op)
}

/// The product on SIMD token `simd` (call inside [`dispatch`]).
#[inline(always)]
pub(crate) fn product<S: Simd>(simd: S, p: Product<'_>) {
    assert!(
        p.cols.is_multiple_of(COL_MULTIPLE)
            && p.inner >= 1
            && p.inner <= MAX_INNER
            && p.ldb >= p.cols
            && p.ldc >= p.cols
            && p.b.len() >= (p.inner - 1) * p.ldb + p.cols
            && (p.rows == 0 || p.c.len() >= (p.rows - 1) * p.ldc + p.cols)
            && (p.rows == 0 || p.a.len() > (p.rows - 1) * p.a_rs + (p.inner - 1) * p.a_cs)
            && p.bias.is_none_or(|b| b.len() >= p.rows),
        "gemm: inconsistent shapes"
    );
    match p.sum {
        Sum::Chain => chain(simd, p),
        Sum::Lanes8 => lanes8(simd, p),
    }
}

/// The read-only operands of a [`Sum::Chain`] tile.
#[derive(Clone, Copy)]
struct Src<'a> {
    inner: usize,
    b: &'a [f32],
    ldb: usize,
    ldc: usize,
    bias: Option<&'a [f32]>,
}

#[inline(always)]
fn chain<S: Simd>(simd: S, p: Product<'_>) {
    let nv = p.cols / S::F32_LANES;
    let src = Src {
        inner: p.inner,
        b: p.b,
        ldb: p.ldb,
        ldc: p.ldc,
        bias: p.bias,
    };
    let c = p.c;
    // A packed per block of MR rows, k-major, so the inner loop reads it without strides
    let mut panel = [0f32; MR * MAX_INNER];
    let mut m0 = 0;
    while m0 < p.rows {
        let mr = MR.min(p.rows - m0);
        for k in 0..p.inner {
            for r in 0..MR {
                let m = m0 + r.min(mr - 1);
                panel[k * MR + r] = p.a[m * p.a_rs + k * p.a_cs];
            }
        }
        let panel = &panel[..p.inner * MR];
        // 4 rows x 4 vectors = 16 accumulators fit AVX-512's 32 registers; AVX2 has 16, so 4 x 2
        let mut v0 = 0;
        if S::F32_LANES >= 16 {
            while v0 + 4 <= nv {
                tile::<S, 4>(simd, panel, src, c, m0, mr, v0);
                v0 += 4;
            }
        }
        while v0 + 2 <= nv {
            tile::<S, 2>(simd, panel, src, c, m0, mr, v0);
            v0 += 2;
        }
        while v0 < nv {
            tile::<S, 1>(simd, panel, src, c, m0, mr, v0);
            v0 += 1;
        }
        m0 += mr;
    }
}

#[inline(always)]
fn tile<S: Simd, const NV: usize>(
    simd: S,
    panel: &[f32],
    p: Src<'_>,
    c: &mut [f32],
    m0: usize,
    mr: usize,
    v0: usize,
) {
    let lanes = S::F32_LANES;
    let col = v0 * lanes;
    let width = NV * lanes;
    let load = |k: usize| -> [S::f32s; NV] {
        let (bv, _) = S::as_simd_f32s(&p.b[k * p.ldb + col..k * p.ldb + col + width]);
        core::array::from_fn(|j| bv[j])
    };
    let mut acc = [[simd.splat_f32s(0.0); NV]; MR];
    if p.inner <= 2 {
        // gemm's gevv: products rounded, then added (no fma)
        for k in 0..p.inner {
            let bv = load(k);
            for (r, row) in acc.iter_mut().enumerate() {
                let x = simd.splat_f32s(panel[k * MR + r]);
                for j in 0..NV {
                    let t = simd.mul_f32s(x, bv[j]);
                    row[j] = if k == 0 { t } else { simd.add_f32s(t, row[j]) };
                }
            }
        }
    }
    for k in (if p.inner <= 2 { p.inner } else { 0 })..p.inner {
        let bv = load(k);
        let a = &panel[k * MR..k * MR + MR];
        for (r, row) in acc.iter_mut().enumerate() {
            let x = simd.splat_f32s(a[r]);
            for j in 0..NV {
                row[j] = simd.mul_add_f32s(x, bv[j], row[j]);
            }
        }
    }
    for (r, row) in acc.iter().enumerate().take(mr) {
        let m = m0 + r;
        let start = m * p.ldc + col;
        let (cv, _) = S::as_mut_simd_f32s(&mut c[start..start + width]);
        match p.bias {
            Some(bias) => {
                let bm = simd.splat_f32s(bias[m]);
                for j in 0..NV {
                    cv[j] = simd.add_f32s(row[j], bm);
                }
            }
            None => cv.copy_from_slice(row),
        }
    }
}

#[inline(always)]
fn lanes8<S: Simd>(simd: S, p: Product<'_>) {
    let nv = p.cols / S::F32_LANES;
    let lanes = S::F32_LANES;
    let ragged = p.inner % 8;
    for m in 0..p.rows {
        for v in 0..nv {
            let col = v * lanes;
            let mut part = [simd.splat_f32s(0.0); 8];
            for k in 0..p.inner {
                let (bv, _) = S::as_simd_f32s(&p.b[k * p.ldb + col..k * p.ldb + col + lanes]);
                let x = simd.splat_f32s(p.a[m * p.a_rs + k * p.a_cs]);
                part[k % 8] = simd.mul_add_f32s(x, bv[0], part[k % 8]);
            }
            if ragged != 0 {
                // the masked lanes of gemm's last partial load: fma(0, 0, acc) = acc + 0
                for q in part.iter_mut().skip(ragged) {
                    *q = simd.add_f32s(*q, simd.splat_f32s(0.0));
                }
            }
            let s0 = simd.add_f32s(part[0], part[4]);
            let s1 = simd.add_f32s(part[1], part[5]);
            let s2 = simd.add_f32s(part[2], part[6]);
            let s3 = simd.add_f32s(part[3], part[7]);
            let mut out = simd.add_f32s(simd.add_f32s(s0, s2), simd.add_f32s(s1, s3));
            if let Some(bias) = p.bias {
                out = simd.add_f32s(out, simd.splat_f32s(bias[m]));
            }
            let start = m * p.ldc + col;
            let (cv, _) = S::as_mut_simd_f32s(&mut p.c[start..start + lanes]);
            cv[0] = out;
        }
    }
}

/// candle's f32 `sum_all` on x86 with AVX2 (`candle_core::cpu::avx::vec_sum`): 32 accumulators
/// (term i on accumulator i mod 32) over the largest multiple of 32 terms, folded
/// ((a_l + a_8+l) + (a_16+l + a_24+l)) = s_l, t_l = s_l + s_l+4, (t0 + t1) + (t2 + t3); then the
/// remaining terms added one by one.
pub(crate) fn candle_sum(x: &[f32]) -> f32 {
    let np = x.len() / 32 * 32;
    let mut acc = [0f32; 32];
    for chunk in x[..np].chunks_exact(32) {
        for (a, v) in acc.iter_mut().zip(chunk) {
            *a += v;
        }
    }
    let s: [f32; 8] = core::array::from_fn(|l| (acc[l] + acc[8 + l]) + (acc[16 + l] + acc[24 + l]));
    let t: [f32; 4] = core::array::from_fn(|l| s[l] + s[l + 4]);
    let mut r = (t[0] + t[1]) + (t[2] + t[3]);
    for v in &x[np..] {
        r += v;
    }
    r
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
        b: &[f32],
        bias: &[f32],
        sum: Sum,
    ) -> Vec<f32> {
        let mut c = vec![0f32; rows * n];
        for m in 0..rows {
            for j in 0..n {
                let t = |k: usize| (a[m * inner + k], b[k * n + j]);
                let s = match sum {
                    Sum::Chain if inner <= 2 => {
                        let (x, y) = t(0);
                        let mut acc = x * y;
                        if inner == 2 {
                            let (x, y) = t(1);
                            acc += x * y;
                        }
                        acc
                    }
                    Sum::Chain => (0..inner).fold(0.0, |acc, k| {
                        let (x, y) = t(k);
                        x.mul_add(y, acc)
                    }),
                    Sum::Lanes8 => {
                        let mut p = [0f32; 8];
                        for k in 0..inner {
                            let (x, y) = t(k);
                            p[k % 8] = x.mul_add(y, p[k % 8]);
                        }
                        ((p[0] + p[4]) + (p[2] + p[6])) + ((p[1] + p[5]) + (p[3] + p[7]))
                    }
                };
                c[m * n + j] = s + bias[m];
            }
        }
        c
    }

    #[test]
    fn simd_paths_equal_the_scalar_definition_bit_for_bit() {
        for &(rows, inner, n) in &[
            (7usize, 13usize, 80usize),
            (4, 1, 16),
            (5, 2, 32),
            (2, 128, 128),
            (128, 62, 128),
            (3, 9, 48),
        ] {
            let a: Vec<f32> = (0..rows * inner).map(|i| (0.37 * i as f32).sin()).collect();
            let b: Vec<f32> = (0..inner * n)
                .map(|i| (0.11 * i as f32).cos() * 3.0)
                .collect();
            let bias: Vec<f32> = (0..rows).map(|i| i as f32 * 0.25 - 1.0).collect();
            // A also read transposed from a column-major copy
            let mut at = vec![0f32; rows * inner];
            for m in 0..rows {
                for k in 0..inner {
                    at[k * rows + m] = a[m * inner + k];
                }
            }
            for sum in [Sum::Chain, Sum::Lanes8] {
                let expect = reference(rows, inner, n, &a, &b, &bias, sum);
                let run = |simd: Option<pulp::Scalar>, a: &[f32], rs: usize, cs: usize| {
                    let mut c = vec![f32::NAN; rows * n];
                    let p = Product {
                        rows,
                        inner,
                        cols: n,
                        a,
                        a_rs: rs,
                        a_cs: cs,
                        b: &b,
                        ldb: n,
                        c: &mut c,
                        ldc: n,
                        bias: Some(&bias),
                        sum,
                    };
                    match simd {
                        Some(s) => Run(p).with_simd(s),
                        None => dispatch(arch(), Run(p)),
                    }
                    c
                };
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                let wide = run(None, &a, inner, 1);
                assert_eq!(bits(&wide), bits(&expect), "{rows}x{inner}x{n} {sum:?}");
                assert_eq!(bits(&run(None, &at, 1, rows)), bits(&expect));
                assert_eq!(bits(&run(Some(pulp::Scalar), &a, inner, 1)), bits(&expect));
            }
        }
    }

    #[test]
    fn candle_sum_order() {
        let x: Vec<f32> = (0..77)
            .map(|i| 1.0 + (i as f32 * 0.731).sin() * 1e3)
            .collect();
        let mut acc = [0f32; 32];
        for (i, v) in x[..64].iter().enumerate() {
            acc[i % 32] += v;
        }
        let s: Vec<f32> = (0..8)
            .map(|l| (acc[l] + acc[8 + l]) + (acc[16 + l] + acc[24 + l]))
            .collect();
        let t: Vec<f32> = (0..4).map(|l| s[l] + s[l + 4]).collect();
        let mut r = (t[0] + t[1]) + (t[2] + t[3]);
        for v in &x[64..] {
            r += v;
        }
        assert_eq!(candle_sum(&x).to_bits(), r.to_bits());
        assert_eq!(candle_sum(&[]), 0.0);
        assert_eq!(candle_sum(&[2.5, 1.0]), 3.5);
    }
}

#[cfg(test)]
mod vs_candle {
    use super::*;
    use candle_core::{Device, Tensor};

    /// C = A B for A [m, k], B [k, n] given as candle saw them in the learner, against ours.
    fn check(m: usize, k: usize, n: usize, a_t: bool, b_t: bool, sum: Sum) {
        let dev = Device::Cpu;
        let a: Vec<f32> = (0..m * k).map(|i| (0.37 * i as f32 + 0.1).sin()).collect();
        let b: Vec<f32> = (0..k * n)
            .map(|i| (0.11 * i as f32 + 0.3).cos() * 3.0)
            .collect();
        // a_t: A is the transpose of a stored [k, m]; b_t: B is the transpose of a stored [n, k]
        let ta = if a_t {
            Tensor::from_slice(&a, (k, m), &dev).unwrap().t().unwrap()
        } else {
            Tensor::from_slice(&a, (m, k), &dev).unwrap()
        };
        let tb = if b_t {
            Tensor::from_slice(&b, (n, k), &dev).unwrap().t().unwrap()
        } else {
            Tensor::from_slice(&b, (k, n), &dev).unwrap()
        };
        let c = ta.matmul(&tb).unwrap().to_vec2::<f32>().unwrap();
        // ours computes C^T [n, m] = B^T A^T with columns = m (padded)
        let mp = m.div_ceil(16) * 16;
        let mut at = vec![0f32; k * mp]; // A^T [k, mp]
        for i in 0..m {
            for kk in 0..k {
                at[kk * mp + i] = if a_t { a[kk * m + i] } else { a[i * k + kk] };
            }
        }
        let (rs, cs) = if b_t { (k, 1) } else { (1, n) };
        let mut out = vec![0f32; n * mp];
        struct Run<'a>(Product<'a>);
        impl WithSimd for Run<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, simd: S) {
                product(simd, self.0);
            }
        }
        dispatch(
            arch(),
            Run(Product {
                rows: n,
                inner: k,
                cols: mp,
                a: &b,
                a_rs: rs,
                a_cs: cs,
                b: &at,
                ldb: mp,
                c: &mut out,
                ldc: mp,
                bias: None,
                sum,
            }),
        );
        let mut bad = 0;
        for i in 0..m {
            for j in 0..n {
                if c[i][j].to_bits() != out[j * mp + i].to_bits() {
                    bad += 1;
                }
            }
        }
        assert_eq!(bad, 0, "m {m} k {k} n {n} a_t {a_t} b_t {b_t} {sum:?}");
    }

    #[test]
    fn products_equal_candle() {
        // forward (A row-major, B = W^T)
        check(128, 62, 128, false, true, Sum::Chain);
        check(128, 128, 2, false, true, Sum::Lanes8);
        check(2, 32, 32, false, true, Sum::Lanes8);
        // input gradient (A = delta, B = W)
        check(128, 128, 128, false, false, Sum::Chain);
        check(128, 2, 128, false, false, Sum::Chain);
        check(2, 2, 32, false, false, Sum::Chain);
        // weight gradient (A = h^T, B = delta)
        check(128, 128, 128, true, false, Sum::Chain);
        check(32, 2, 2, true, false, Sum::Chain);
        check(32, 2, 32, true, false, Sum::Chain);
        check(8, 2, 32, true, false, Sum::Chain);
    }
}
