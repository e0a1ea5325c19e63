"""Counter-based normals: Philox4x32-10 and a Box-Muller transform, the same arithmetic in NumPy and C.

The number at (stream, step t, cell i) of a stream with n cells is a pure function of the stream's key
(k0, k1) and its counter:

    m = ceil(n / 4);  j = i mod m;  w = i div m
    (r0, r1, r2, r3) = Philox4x32-10(key = (k0, k1), counter = (j, t mod 2^32, t div 2^32, 0))
    xi = normal(r_w)

so the four words of one Philox block land in four contiguous quarters of the cells (the C loop over j
then stores four contiguous runs, and vectorises). Philox4x32-10 is Salmon et al. (SC '11, Random123):
ten rounds of two 32 x 32 -> 64-bit products, keys bumped by the Weyl constants; ``philox4x32`` meets
Random123's published known-answer vectors (tests/runtime/test_noise_stats.py).

Box-Muller turns each pair of words (r0, r1), (r2, r3) into two independent normals:

    u = (float(ra >> 1) + 0.5) 2^-31, in (2^-32, 1];  radius rho = sqrt(-2 log u)  (tails to 6.66)
    q = rb >> 30 (the quadrant), g = float(rb & (2^30 - 1)) 2^-30 - 1/2, phi = g pi/2 in [-pi/4, pi/4)
    (xi_a, xi_b) = rho (cos, sin)(q pi/2 + phi)   (the angle q pi/2 + phi is uniform on the circle)

in float32, with our own ``log`` (the exponent from the bits, Cephes' logf polynomial for the mantissa) and
Cephes' sinf/cosf polynomials on [-pi/4, pi/4]; the quadrant's rotation swaps and negates by bits. No libm:
NumPy and C execute the same IEEE operations in the same order (C compiled without FMA contraction; sqrt
is correctly rounded in both; C's angle is one product fewer, exactly: ``_c_box_muller8``), so they give
the same bits. Accuracy: docs/semantics.md (measured).
"""

from __future__ import annotations

import numpy as np

M0, M1 = 0xD2511F53, 0xCD9E8D57  # Philox4x32 multipliers
W0, W1 = 0x9E3779B9, 0xBB67AE85  # key bumps (golden ratio, sqrt(3) - 1)
ROUNDS = 10
_MASK = 0xFFFFFFFF

# log(1 + f), f in [sqrt(1/2) - 1, sqrt(2) - 1]: f - f^2/2 + f^3 * LOG_POLY(f) (Cephes logf)
LOG_POLY = (7.0376836292e-2, -1.1514610310e-1, 1.1676998740e-1, -1.2420140846e-1, 1.4249322787e-1,
            -1.6668057665e-1, 2.0000714765e-1, -2.4999993993e-1, 3.3333331174e-1)
LN2_HI, LN2_LO = 0.693359375, -2.12194440e-4
# sin(x) = x + x z SIN_POLY(z), cos(x) = 1 - z/2 + z^2 COS_POLY(z), z = x^2, |x| <= pi/4 (Cephes sinf, cosf)
SIN_POLY = (-1.9515295891e-4, 8.3321608736e-3, -1.6666654611e-1)
COS_POLY = (2.443315711809948e-5, -1.388731625493765e-3, 4.166664568298827e-2)
HALF_PI = 1.5707963267948966
SQRT_HALF_UP = 1.41421356  # mantissas above this are halved (exponent + 1): f stays within +-0.42

_f = np.float32
_SQRT2_BITS = int(np.float32(SQRT_HALF_UP).view(np.uint32))


def round_keys(k0: np.ndarray, k1: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """The ten round keys (k0 + r W0, k1 + r W1) mod 2^32, as uint64 arrays."""
    k0, k1 = np.asarray(k0, np.uint64), np.asarray(k1, np.uint64)
    mask = np.uint64(_MASK)
    return [((k0 + np.uint64(r * W0)) & mask, (k1 + np.uint64(r * W1)) & mask) for r in range(ROUNDS)]


def philox4x32(counter: tuple, keys: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, ...]:
    """Philox4x32-10 of counters (c0, c1, c2, c3) (arrays or ints, broadcast) under ``round_keys``; four
    uint32 arrays. Vectorised: one NumPy call per operation over all blocks."""
    mask, shift = np.uint64(_MASK), np.uint64(32)
    c0, c1, c2, c3 = (np.asarray(c, np.uint64) for c in counter)
    m0, m1 = np.uint64(M0), np.uint64(M1)
    for k0, k1 in keys:
        p0 = c0 * m0
        p1 = c2 * m1
        c0 = np.bitwise_xor(np.bitwise_xor(p1 >> shift, c1), k0)
        c2 = np.bitwise_xor(np.bitwise_xor(p0 >> shift, c3), k1)
        c1 = p1 & mask
        c3 = p0 & mask
    return tuple(c.astype(np.uint32) for c in (c0, c1, c2, c3))


def _horner(coefficients: tuple, x: np.ndarray) -> np.ndarray:
    p = np.full_like(x, _f(coefficients[0]))
    for c in coefficients[1:]:
        np.multiply(p, x, out=p)
        np.add(p, _f(c), out=p)
    return p


def _log(u: np.ndarray) -> np.ndarray:
    """log(u) for normal float32 u > 0, as ``dfc_log`` in C: u = 2^e m with m in [1, 2) (halved above
    sqrt 2), log = e ln2 + log(1 + f), f = m - 1, ln2 split in two for an exact e * LN2_HI."""
    bits = u.view(np.uint32)
    e = (bits >> np.uint32(23)).astype(np.int32) - np.int32(127)
    mb = (bits & np.uint32(0x7FFFFF)) | np.uint32(0x3F800000)
    big = (mb > np.uint32(_SQRT2_BITS)).astype(np.uint32)  # m > sqrt 2: halve it (exponent - 1), e + 1
    m = (mb - (big << np.uint32(23))).view(np.float32)
    e = e + big.astype(np.int32)
    f = m - _f(1.0)
    z = f * f
    y = (f * z) * _horner(LOG_POLY, f)
    fe = e.astype(np.float32)
    y = y + fe * _f(LN2_LO)
    y = y + z * _f(-0.5)
    r = f + y
    return r + fe * _f(LN2_HI)


def box_muller(ra: np.ndarray, rb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two independent N(0, 1) float32 arrays from two uint32 arrays, as ``dfc_box_muller`` in C."""
    u = ((ra >> np.uint32(1)).astype(np.float32) + _f(0.5)) * _f(2.0**-31)
    rho = np.sqrt(_log(u) * _f(-2.0))
    g = (rb & np.uint32(0x3FFFFFFF)).astype(np.float32) * _f(2.0**-30) - _f(0.5)
    x = g * _f(HALF_PI)
    z = x * x
    sin = ((_horner(SIN_POLY, z) * z) * x + x).view(np.uint32)
    cos = (((_horner(COS_POLY, z) * z) * z - z * _f(0.5)) + _f(1.0)).view(np.uint32)
    q = rb >> np.uint32(30)
    swap = np.uint32(0) - (q & np.uint32(1))  # quadrants 1 and 3: (cos, sin) -> (sin, cos), then the signs
    a = (cos & ~swap) | (sin & swap)
    b = (sin & ~swap) | (cos & swap)
    a ^= ((q ^ (q >> np.uint32(1))) & np.uint32(1)) << np.uint32(31)
    b ^= (q >> np.uint32(1)) << np.uint32(31)
    return a.view(np.float32) * rho, b.view(np.float32) * rho


def blocks(n: int) -> int:
    """Philox blocks per step of a stream of n cells (four numbers each)."""
    return max(1, -(-n // 4))


def field_normals(keys: list, step: int, n: int) -> np.ndarray:
    """The n numbers of one step of a stream (float32): cell i from word i // m of block i % m."""
    m = blocks(n)
    r0, r1, r2, r3 = philox4x32((np.arange(m, dtype=np.uint64), step & _MASK, step >> 32, 0), keys)
    return np.concatenate(box_muller(r0, r1) + box_muller(r2, r3))[:n]


def step_normals(keys: list, first: int, steps: int) -> np.ndarray:
    """Cell 0 of a one-cell stream over ``steps`` steps from ``first`` (a 0-D element's block)."""
    t = np.arange(first, first + steps, dtype=np.uint64)
    r0, r1, _, _ = philox4x32((0, t & np.uint64(_MASK), t >> np.uint64(32), 0), keys)
    return box_muller(r0, r1)[0]


def _c_float(value: float) -> str:
    return f"{float(np.float32(value)).hex()}f"  # exact: hex float literals of the float32 values


def _c_horner(name: str, coefficients: tuple, x: str) -> str:
    lines = [f"    float {name} = {_c_float(coefficients[0])};"]
    lines += [f"    {name} = {name} * {x} + {_c_float(c)};" for c in coefficients[1:]]
    return "\n".join(lines)


def _c_rounds() -> str:
    """The ten rounds unrolled (a loop inside the loop over blocks would keep GCC from vectorising it)."""
    lines = []
    for r in range(ROUNDS):
        k0, k1 = f"(k0 + {(r * W0) & _MASK:#x}u)", f"(k1 + {(r * W1) & _MASK:#x}u)"
        lines.append(f"    p0 = (uint64_t)c0 * {M0:#x}u; p1 = (uint64_t)c2 * {M1:#x}u;")
        lines.append(f"    c0 = (uint32_t)(p1 >> 32) ^ c1 ^ {k0}; c1 = (uint32_t)p1; c2 = (uint32_t)(p0 >> 32) ^ c3 ^ {k1}; c3 = (uint32_t)p0;")
    return "\n".join(lines)


def _c_set(value: float) -> str:
    return f"_mm256_set1_ps({_c_float(value)})"


def _c_horner8(name: str, coefficients: tuple, x: str) -> str:
    lines = [f"    __m256 {name}[K]; DFC_EACH(k) {name}[k] = {_c_set(coefficients[0])};"]
    lines += [f"    DFC_EACH(k) {name}[k] = _mm256_add_ps(_mm256_mul_ps({name}[k], {x}[k]), {_c_set(c)});" for c in coefficients[1:]]
    return "\n".join(lines)


def _c_box_muller8() -> str:
    """The body of ``dfc_box_muller8``, each statement over the K vectors: the logarithm's chain to y, then the
    angle's, then the radius, the rotation and the products (the compiler's scheduler interleaves the
    independent chains; see ``_c_vector``). One operation differs from ``box_muller``'s, with the same bits
    (in ``dfc_box_muller`` too): x = (g 2^-30 - 1/2) pi/2 is (g - 2^29) (2^-30 pi/2), the same two roundings
    scaled by 2^-30 (|x| >= 2^-30 pi/2 or 0: normal; every g in tests/runtime/test_philox_kernels.py), one
    product fewer. (u = v 2^-31 as v's exponent bits minus 31, also exact, measured no faster.)"""
    log = _c_horner8("p", LOG_POLY, "f")
    trig = _c_horner8("ps", SIN_POLY, "zx") + "\n" + _c_horner8("pc", COS_POLY, "zx")
    return f"""\
    const __m256 half = _mm256_set1_ps(0.5f), one = _mm256_set1_ps(1.0f);
    __m256 f[K], z[K], fe[K], y[K], x[K], zx[K], s[K], c[K];
    DFC_EACH(k) {{  /* u and dfc_log(u): the exponent and mantissa by bits */
        __m256 u = _mm256_mul_ps(_mm256_add_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(ra[k], 1)), half), _mm256_set1_ps(0x1p-31f));
        __m256i bits = _mm256_castps_si256(u);
        __m256i mb = _mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi32(0x7fffff)), _mm256_set1_epi32(0x3f800000));
        __m256i big = _mm256_cmpgt_epi32(mb, _mm256_set1_epi32({_SQRT2_BITS:#x}));  /* all ones where m > sqrt 2 */
        mb = _mm256_sub_epi32(mb, _mm256_and_si256(big, _mm256_set1_epi32(1 << 23)));
        fe[k] = _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_sub_epi32(bits, mb), 23));  /* e = (bits - mb) >> 23 */
        f[k] = _mm256_sub_ps(_mm256_castsi256_ps(mb), one);
    }}
    DFC_EACH(k) z[k] = _mm256_mul_ps(f[k], f[k]);
{log}
    DFC_EACH(k) y[k] = _mm256_mul_ps(_mm256_mul_ps(f[k], z[k]), p[k]);
    DFC_EACH(k) y[k] = _mm256_add_ps(y[k], _mm256_mul_ps(fe[k], {_c_set(LN2_LO)}));
    DFC_EACH(k) y[k] = _mm256_add_ps(y[k], _mm256_mul_ps(z[k], _mm256_set1_ps(-0.5f)));
    DFC_EACH(k) y[k] = _mm256_add_ps(_mm256_add_ps(f[k], y[k]), _mm256_mul_ps(fe[k], {_c_set(LN2_HI)}));
    DFC_EACH(k) {{
        __m256 g = _mm256_cvtepi32_ps(_mm256_and_si256(rb[k], _mm256_set1_epi32(0x3fffffff)));
        x[k] = _mm256_mul_ps(_mm256_sub_ps(g, _mm256_set1_ps(0x1p29f)), {_c_set(np.float32(HALF_PI) * 2.0**-30)});
    }}
    DFC_EACH(k) zx[k] = _mm256_mul_ps(x[k], x[k]);
{trig}
    DFC_EACH(k) s[k] = _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(ps[k], zx[k]), x[k]), x[k]);
    DFC_EACH(k) c[k] = _mm256_add_ps(_mm256_sub_ps(_mm256_mul_ps(_mm256_mul_ps(pc[k], zx[k]), zx[k]), _mm256_mul_ps(zx[k], half)), one);
    DFC_EACH(k) {{
        __m256 rho = _mm256_sqrt_ps(_mm256_mul_ps(y[k], _mm256_set1_ps(-2.0f)));
        /* q = rb >> 30: quadrants 1, 3 (bit 30) swap; a's sign flips by bit 31 ^ bit 30, b's by bit 31 */
        __m256 swap = _mm256_castsi256_ps(_mm256_slli_epi32(rb[k], 1)), sign = _mm256_castsi256_ps(_mm256_set1_epi32((int)0x80000000u));
        __m256 a = _mm256_blendv_ps(c[k], s[k], swap), b = _mm256_blendv_ps(s[k], c[k], swap);
        a = _mm256_xor_ps(a, _mm256_and_ps(_mm256_xor_ps(_mm256_castsi256_ps(rb[k]), swap), sign));
        b = _mm256_xor_ps(b, _mm256_and_ps(_mm256_castsi256_ps(rb[k]), sign));
        xa[k] = _mm256_mul_ps(a, rho); xb[k] = _mm256_mul_ps(b, rho);
    }}"""


def _c_vector() -> str:
    """The AVX2 pipeline, eight lanes: Philox of eight blocks (the same integer operations), ``dfc_log``
    and ``dfc_box_muller`` operation for operation (separate products and sums, the same conversions, the
    quadrant's swap and signs by the same bits), fused with the scale and the add into the destination.
    Each statement runs over DFC_G groups of eight blocks (K independent vectors) before the next, so the
    dependency chains of the vectors interleave; the main loop computes the next blocks' words before the
    normals of the current ones (independent work for the out-of-order core across the call). GCC's first
    scheduling pass with register pressure (DFC_OPT; off at -O3 on x86) reorders the long polynomial chains:
    about 5 % fewer ns a number here (Zen 3); the inlining is fixed (DFC_INLINE) because the attribute changes
    GCC's inlining choices (Philox outlined from the loop, or Box-Muller inlined into it, costs a third more).
    At most DFC_FEW blocks left (a stream of at most 16 cells; a 0-D element's one) run through the scalar
    functions, which give the same bits, instead of eight DFC_G blocks of vectors."""
    return f"""\
#define DFC_G 3  /* groups of eight blocks a step of the loop */
#define DFC_FEW 4  /* at most this many blocks left: the scalar functions, block by block (fewer ns below 5) */
#define DFC_EACH(k) _Pragma("GCC unroll 16") for (int k = 0; k < K; k++)
#if defined(__GNUC__) && !defined(__clang__)
#define DFC_OPT __attribute__((optimize("schedule-insns", "sched-pressure")))
#else
#define DFC_OPT
#endif
#define DFC_INLINE static inline __attribute__((always_inline)) DFC_OPT
/* the high and low words of eight 32 x 32 -> 64-bit products: the high ones from the even and odd lanes'
   full products, the low ones in one instruction (a shift and a blend fewer) */
DFC_INLINE void dfc_mulhilo8(__m256i a, __m256i m, __m256i *hi, __m256i *lo) {{
    __m256i pe = _mm256_mul_epu32(a, m), po = _mm256_mul_epu32(_mm256_srli_epi64(a, 32), m);
    *lo = _mm256_mullo_epi32(a, m);
    *hi = _mm256_blend_epi32(_mm256_srli_epi64(pe, 32), po, 0xAA);
}}
/* the four words of blocks j .. j + 8 DFC_G - 1 of step (t0, t1): w[q][g] lane l = word q of block j + 8 g + l
   (the key is xored into the other word while the product runs: the same xors, regrouped) */
DFC_INLINE void dfc_philox8(uint32_t k0, uint32_t k1, uint32_t t0, uint32_t t1, long j, __m256i w[4][DFC_G]) {{
    enum {{ K = DFC_G }};
    const __m256i m0 = _mm256_set1_epi32((int){M0:#x}u), m1 = _mm256_set1_epi32((int){M1:#x}u);
    __m256i c0[K], c1[K], c2[K], c3[K];
    DFC_EACH(k) {{
        c0[k] = _mm256_add_epi32(_mm256_set1_epi32((int)(j + 8 * k)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
        c1[k] = _mm256_set1_epi32((int)t0); c2[k] = _mm256_set1_epi32((int)t1); c3[k] = _mm256_setzero_si256();
    }}
    uint32_t a = k0, b = k1;
    _Pragma("GCC unroll {ROUNDS}") for (int r = 0; r < {ROUNDS}; r++) {{
        const __m256i ka = _mm256_set1_epi32((int)a), kb = _mm256_set1_epi32((int)b);
        DFC_EACH(k) {{
            __m256i h0, l0, h1, l1;
            dfc_mulhilo8(c0[k], m0, &h0, &l0); dfc_mulhilo8(c2[k], m1, &h1, &l1);
            c0[k] = _mm256_xor_si256(h1, _mm256_xor_si256(c1[k], ka)); c1[k] = l1;
            c2[k] = _mm256_xor_si256(h0, _mm256_xor_si256(c3[k], kb)); c3[k] = l0;
        }}
        a += {W0:#x}u; b += {W1:#x}u;
    }}
    DFC_EACH(k) {{ w[0][k] = c0[k]; w[1][k] = c1[k]; w[2][k] = c2[k]; w[3][k] = c3[k]; }}
}}
/* dfc_box_muller on K vectors of eight pairs each: xa[k], xb[k] from ra[k], rb[k] */
#define K (2 * DFC_G)
static __attribute__((noinline)) DFC_OPT void dfc_box_muller8(const __m256i *ra, const __m256i *rb, __m256 *xa, __m256 *xb) {{
{_c_box_muller8()}
}}
#undef K
/* the words w of blocks j .. j + 8 DFC_G - 1 as Box-Muller's pairs: ra, rb [g] from words 0, 1 of group g,
   [DFC_G + g] from words 2, 3 */
DFC_INLINE void dfc_pairs8(__m256i w[4][DFC_G], __m256i *ra, __m256i *rb) {{
    for (int g = 0; g < DFC_G; g++) {{ ra[g] = w[0][g]; rb[g] = w[1][g]; ra[DFC_G + g] = w[2][g]; rb[DFC_G + g] = w[3][g]; }}
}}
DFC_INLINE void dfc_add8_float(float *d, __m256 z, float scale) {{
    _mm256_storeu_ps(d, _mm256_add_ps(_mm256_loadu_ps(d), _mm256_mul_ps(z, _mm256_set1_ps(scale))));
}}
DFC_INLINE void dfc_add8_double(double *d, __m256 z, double scale) {{
    const __m256d s = _mm256_set1_pd(scale);
    _mm256_storeu_pd(d, _mm256_add_pd(_mm256_loadu_pd(d), _mm256_mul_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(z)), s)));
    _mm256_storeu_pd(d + 4, _mm256_add_pd(_mm256_loadu_pd(d + 4), _mm256_mul_pd(_mm256_cvtps_pd(_mm256_extractf128_ps(z, 1)), s)));
}}
/* dst[i] = dst[i] + (T)xi_i * scale for the n cells of one stream's step (NumPy: tmp = xi * scale; dst += tmp),
   8 DFC_G blocks (32 DFC_G cells, 8 DFC_G in each quarter) at a time, the words of the next blocks computed
   before this ones' normals (past the last too, harmless: Philox is a function of the counter alone); the
   last blocks through a buffer, keeping the lanes that are cells; then the stream's step count (c[2], c[3]) + 1.
   za, zb [g] lane l = the number of cell j + 8 g + l in quarters 0, 1; [DFC_G + g] in quarters 2, 3 */
#define DFC_NOISE(NAME, T) \\
static __attribute__((noinline)) DFC_OPT void NAME(uint32_t *restrict c, T *restrict dst, long n, T scale) {{ \\
    const long m = (n + 3) / 4, b = 8 * DFC_G; \\
    long j = 0; \\
    long wj = -1;  /* the blocks whose words w holds */ \\
    __m256i w[4][DFC_G], ra[2 * DFC_G], rb[2 * DFC_G]; \\
    __m256 za[2 * DFC_G], zb[2 * DFC_G]; \\
    for (; j + b <= m && 3 * m + j + b <= n; j += b) {{ \\
        if (wj != j) dfc_philox8(c[0], c[1], c[2], c[3], j, w); \\
        dfc_pairs8(w, ra, rb); \\
        dfc_philox8(c[0], c[1], c[2], c[3], wj = j + b, w); \\
        dfc_box_muller8(ra, rb, za, zb); \\
        for (int g = 0; g < DFC_G; g++) {{ \\
            dfc_add8_##T(dst + j + 8 * g, za[g], scale); dfc_add8_##T(dst + m + j + 8 * g, zb[g], scale); \\
            dfc_add8_##T(dst + 2 * m + j + 8 * g, za[DFC_G + g], scale); dfc_add8_##T(dst + 3 * m + j + 8 * g, zb[DFC_G + g], scale); \\
        }} \\
    }} \\
    if (m - j <= DFC_FEW) {{  /* a few blocks left (a 0-D element: one): block by block, scalar */ \\
        for (; j < m; j++) {{ \\
            uint32_t r[4]; float x[4]; \\
            dfc_philox(c[0], c[1], (uint32_t)j, c[2], c[3], 0u, r); \\
            dfc_box_muller(r[0], r[1], x, x + 1); dfc_box_muller(r[2], r[3], x + 2, x + 3); \\
            for (int q = 0; q < 4 && q * m + j < n; q++) dst[q * m + j] = dst[q * m + j] + (T)x[q] * scale; \\
        }} \\
    }} \\
    for (; j < m; j += b) {{ \\
        float r[4][8 * DFC_G]; \\
        if (wj != j) dfc_philox8(c[0], c[1], c[2], c[3], j, w); \\
        dfc_pairs8(w, ra, rb); \\
        dfc_box_muller8(ra, rb, za, zb); \\
        for (int g = 0; g < DFC_G; g++) {{ \\
            _mm256_storeu_ps(r[0] + 8 * g, za[g]); _mm256_storeu_ps(r[1] + 8 * g, zb[g]); \\
            _mm256_storeu_ps(r[2] + 8 * g, za[DFC_G + g]); _mm256_storeu_ps(r[3] + 8 * g, zb[DFC_G + g]); \\
        }} \\
        for (int q = 0; q < 4; q++) \\
            for (long l = 0; l < b && j + l < m && q * m + j + l < n; l++) dst[q * m + j + l] = dst[q * m + j + l] + (T)r[q][l] * scale; \\
    }} \\
    c[2] += 1u; c[3] += c[2] == 0u; \\
}}"""


def c_source() -> str:
    """``dfc_noise_f`` and ``dfc_noise_d`` (one stream's step: dst += scale * xi) for the native kernels, on
    ``dfc_philox`` and ``dfc_box_muller``: the operations of the NumPy functions above, in the same order (the
    kernels compile with -ffp-contract=off, so no product fuses into an add). With AVX2 (and without
    ``DFC_SCALAR``) the whole pipeline runs eight lanes wide (``_c_vector``); otherwise the scalar path."""
    return f"""\
#include <math.h>
#include <stdint.h>
#include <string.h>
/* Philox4x32-10 (Salmon et al., SC '11) and the Box-Muller normals of dfc/semantics/philox.py: the same
   float32 operations in the same order as its NumPy version, so both give the same bits */
static inline void dfc_philox(uint32_t k0, uint32_t k1, uint32_t c0, uint32_t c1, uint32_t c2, uint32_t c3, uint32_t *r) {{
    uint64_t p0, p1;
{_c_rounds()}
    r[0] = c0; r[1] = c1; r[2] = c2; r[3] = c3;
}}
static inline float dfc_log(float u) {{
    uint32_t bits; memcpy(&bits, &u, 4);
    int32_t e = (int32_t)(bits >> 23) - 127;
    uint32_t mb = (bits & 0x7fffffu) | 0x3f800000u;
    uint32_t big = mb > {_SQRT2_BITS:#x}u;  /* m > sqrt 2: halve it (exponent - 1), e + 1 */
    mb -= big << 23; e += (int32_t)big;
    float m; memcpy(&m, &mb, 4);
    float f = m - 1.0f, z = f * f;
{_c_horner("p", LOG_POLY, "f")}
    float y = (f * z) * p, fe = (float)e;
    y = y + fe * {_c_float(LN2_LO)};
    y = y + z * -0.5f;
    float r = f + y;
    return r + fe * {_c_float(LN2_HI)};
}}
static inline void dfc_box_muller(uint32_t ra, uint32_t rb, float *xa, float *xb) {{
    float u = ((float)(int32_t)(ra >> 1) + 0.5f) * 0x1p-31f;
    float rho = sqrtf(dfc_log(u) * -2.0f);
    /* x = (g 2^-30 - 1/2) pi/2 as (g - 2^29) (2^-30 pi/2): the same bits, one product fewer (_c_box_muller8) */
    float x = ((float)(int32_t)(rb & 0x3fffffffu) - 0x1p29f) * {_c_float(np.float32(HALF_PI) * 2.0**-30)}, z = x * x;
{_c_horner("ps", SIN_POLY, "z")}
{_c_horner("pc", COS_POLY, "z")}
    float s = (ps * z) * x + x, c = ((pc * z) * z - z * 0.5f) + 1.0f;
    uint32_t sb, cb, q = rb >> 30, swap = 0u - (q & 1u);  /* quadrants 1, 3: swap; then the signs, by bits */
    memcpy(&sb, &s, 4); memcpy(&cb, &c, 4);
    uint32_t a = (cb & ~swap) | (sb & swap), b = (sb & ~swap) | (cb & swap);
    a ^= ((q ^ (q >> 1)) & 1u) << 31; b ^= (q >> 1) << 31;
    memcpy(xa, &a, 4); memcpy(xb, &b, 4);
    *xa = *xa * rho; *xb = *xb * rho;
}}
#if defined(__AVX2__) && !defined(DFC_SCALAR)
#define DFC_AVX2 1
#include <immintrin.h>
{_c_vector()}
#else
#define DFC_CHUNK 256
/* the words of blocks [s, e) of one step, into w[q * DFC_CHUNK + j - s] (word q of block j) */
static void dfc_philox_words(uint32_t k0, uint32_t k1, uint32_t t0, uint32_t t1, long s, long e, uint32_t *restrict w) {{
    for (long j = s; j < e; j++) {{
        uint32_t r[4];
        dfc_philox(k0, k1, (uint32_t)j, t0, t1, 0u, r);
        for (int q = 0; q < 4; q++) w[q * DFC_CHUNK + j - s] = r[q];
    }}
}}
/* dst[i] = dst[i] + (T)xi_i * scale for the n cells of one stream's step (NumPy: tmp = xi * scale; dst += tmp),
   then the stream's step count (c[2], c[3]) + 1 */
#define DFC_NOISE(NAME, T) \
static __attribute__((noinline)) void NAME(uint32_t *restrict c, T *restrict dst, long n, T scale) {{ \
    const uint32_t t0 = c[2], t1 = c[3]; \
    long m = (n + 3) / 4; \
    uint32_t w[4 * DFC_CHUNK]; float z[4 * DFC_CHUNK]; \
    for (long s = 0; s < m; s += DFC_CHUNK) {{ \
        long e = s + DFC_CHUNK < m ? s + DFC_CHUNK : m; \
        dfc_philox_words(c[0], c[1], t0, t1, s, e, w); \
        for (long j = 0; j < e - s; j++) {{ \
            dfc_box_muller(w[j], w[DFC_CHUNK + j], &z[j], &z[DFC_CHUNK + j]); \
            dfc_box_muller(w[2 * DFC_CHUNK + j], w[3 * DFC_CHUNK + j], &z[2 * DFC_CHUNK + j], &z[3 * DFC_CHUNK + j]); \
        }} \
        for (long q = 0; q < 4; q++) {{ \
            long lo = s + q * m, hi = e + q * m < n ? e + q * m : n; \
            const float *zq = z + q * DFC_CHUNK - lo; \
            for (long i = lo; i < hi; i++) dst[i] = dst[i] + (T)zq[i] * scale; \
        }} \
    }} \
    c[2] = t0 + 1u; c[3] = t1 + (t0 == 0xffffffffu); \
}}
#endif
DFC_NOISE(dfc_noise_f, float)
DFC_NOISE(dfc_noise_d, double)
"""


def probe_source(vector: bool = True) -> str:
    """``c_source`` with exported entry points, for tests and benchmarks that call the C generator directly
    (ctypes): the words of one block, Box-Muller over arrays (scalar, and eight lanes at a time where AVX2 is
    compiled in), the noise add of one stream's step, and ``dfc_vector`` (1 if the AVX2 path is compiled in).
    ``vector=False`` compiles the scalar path even on an AVX2 CPU (``DFC_SCALAR``)."""
    return ("" if vector else "#define DFC_SCALAR 1\n") + c_source() + """
void dfc_philox_block(const uint32_t *c, const uint32_t *k, uint32_t *r) { dfc_philox(k[0], k[1], c[0], c[1], c[2], c[3], r); }
void dfc_box_muller_n(const uint32_t *ra, const uint32_t *rb, float *za, float *zb, long n) {
    for (long i = 0; i < n; i++) dfc_box_muller(ra[i], rb[i], za + i, zb + i);
}
void dfc_box_muller8_n(const uint32_t *ra, const uint32_t *rb, float *za, float *zb, long n) {
    long i = 0;
#ifdef DFC_AVX2
    for (; i + 16 * DFC_G <= n; i += 16 * DFC_G) {
        __m256i a[2 * DFC_G], b[2 * DFC_G];
        __m256 xa[2 * DFC_G], xb[2 * DFC_G];
        for (int k = 0; k < 2 * DFC_G; k++) {
            a[k] = _mm256_loadu_si256((const __m256i *)(ra + i + 8 * k)); b[k] = _mm256_loadu_si256((const __m256i *)(rb + i + 8 * k));
        }
        dfc_box_muller8(a, b, xa, xb);
        for (int k = 0; k < 2 * DFC_G; k++) { _mm256_storeu_ps(za + i + 8 * k, xa[k]); _mm256_storeu_ps(zb + i + 8 * k, xb[k]); }
    }
#endif
    for (; i < n; i++) dfc_box_muller(ra[i], rb[i], za + i, zb + i);
}
int dfc_vector(void) {
#ifdef DFC_AVX2
    return 1;
#else
    return 0;
#endif
}
void dfc_noise_f_n(uint32_t *c, float *dst, long n, float scale) { dfc_noise_f(c, dst, n, scale); }
void dfc_noise_d_n(uint32_t *c, double *dst, long n, double scale) { dfc_noise_d(c, dst, n, scale); }
"""
