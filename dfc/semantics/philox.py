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
    q = rb >> 30 (the quadrant), x = float(int32(rb << 2)) (pi/2) 2^-32 in [-pi/4, pi/4) (the other 30 bits)
    (xi_a, xi_b) = rho (cos, sin)(q pi/2 + x)   (the angle q pi/2 + x is uniform on the circle)

in float32, with our own -2 log u (the exponent and a mantissa m in [sqrt(1/2), sqrt 2) from the bits, then
log m = 2 atanh((m - 1) / (m + 1)): one division and a three-term minimax polynomial) and Cephes' sinf/cosf
polynomials on [-pi/4, pi/4]; the quadrant's rotation swaps and negates by bits. No libm: NumPy and C execute
the same IEEE operations in the same order (C compiled without FMA contraction; division and sqrt are
correctly rounded in both; C's 4 m and u's 2^-31 are exponent adds, exact), so they give the same bits.
These are the numbers of ``VERSION`` 2 (2026-12-24, issue 16: ~20 % fewer ns a number in the kernels);
version 1 took log from Cephes' logf (nine terms) and the angle as (g 2^-30 - 1/2) pi/2. Accuracy against
float64 on the same words: docs/semantics.md (measured) and tests/runtime/test_philox_kernels.py.
"""

from __future__ import annotations

import numpy as np

M0, M1 = 0xD2511F53, 0xCD9E8D57  # Philox4x32 multipliers
W0, W1 = 0x9E3779B9, 0xBB67AE85  # key bumps (golden ratio, sqrt(3) - 1)
ROUNDS = 10
_MASK = 0xFFFFFFFF

VERSION = 2  # of the numbers (the transform): 1 = Cephes' logf form (until 2026-12-24), 2 = the atanh form below
# log m = 2 atanh(s), s = (m - 1) / (m + 1), m in [sqrt(1/2), sqrt 2) so |s| <= 0.1716 (w = s^2 <= 0.0295):
# atanh(s) = s + s w ATANH_POLY(w), minimax on that range (|error| <= 1.9e-9 of atanh with these float32 values)
ATANH_POLY = (0.14852562546730042, 0.1999293714761734, 0.33333340287208557)
MINUS_TWO_LN2 = -1.3862943649291992  # float32(-2 ln 2): 2.7e-9 off, so the exponent's term needs no split
# sin(x) = x + x z SIN_POLY(z), cos(x) = 1 + z COS_POLY(z), z = x^2, |x| <= pi/4 (Cephes sinf, cosf: cos's -1/2
# is COS_POLY's last coefficient, evaluated in the one Horner chain)
SIN_POLY = (-1.9515295891e-4, 8.3321608736e-3, -1.6666654611e-1)
COS_POLY = (2.443315711809948e-5, -1.388731625493765e-3, 4.166664568298827e-2, -0.5)
HALF_PI = 1.5707963267948966
ANGLE_SCALE = HALF_PI * 2.0**-32  # float32(pi/2) 2^-32 (exact in float32): a signed 32-bit integer to [-pi/4, pi/4)
SQRT_HALF_BITS = 0x3F3504F3  # float32 sqrt(1/2): mantissas m >= 2 of it are halved (exponent + 1), |s| <= 0.1716

_f = np.float32
# ATANH_POLY for w = 16 s^2, divided by 16 (powers of two: the same float32 digits): w p(w) = (16 s^2) ATANH_POLY(s^2) / 16
_SCALED_ATANH_POLY = tuple(c * 16.0 ** -(len(ATANH_POLY) - i) for i, c in enumerate(ATANH_POLY))
# v = float32(ra >> 1) + 1/2 (u = v 2^-31) to e, m: t = bits(v) + _LOG_OFFSET carries into the exponent exactly where
# the mantissa is >= 2 SQRT_HALF, e = t >> 23 (u's exponent: - 31 - 127 folded in), bits(m) = (t & 0x7fffff) + SQRT_HALF_BITS
_LOG_OFFSET = 0x3F800000 - SQRT_HALF_BITS - (158 << 23)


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


def minus_two_log(v: np.ndarray) -> np.ndarray:
    """-2 log(u) of u = v 2^-31 (v = float32(ra >> 1) + 1/2: Box-Muller's squared radius), as ``dfc_radius2`` in C:
    u = 2^e m by the bits, m in [sqrt(1/2), sqrt 2), -2 log u = -4 atanh(s) - 2 e ln 2, s = (m - 1) / (m + 1),
    computed as -4 s (so -4 atanh(s) = -4 s + (-4 s) (16 s^2) ATANH_POLY(s^2) / 16 needs no product by -4)."""
    bits = v.view(np.int32) + np.int32(_LOG_OFFSET)
    fe = (bits >> np.int32(23)).astype(np.float32)
    m = ((bits & np.int32(0x7FFFFF)) + np.int32(SQRT_HALF_BITS)).view(np.float32)
    s = (_f(4.0) - m * _f(4.0)) / (m + _f(1.0))  # -4 (m - 1) / (m + 1): the -4 of -4 atanh in s (exact)
    w = s * s  # 16 s^2: ATANH_POLY scaled to match
    t = s + (s * w) * _horner(_SCALED_ATANH_POLY, w)  # -4 atanh = -2 log m
    return t + fe * _f(MINUS_TWO_LN2)


def box_muller(ra: np.ndarray, rb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two independent N(0, 1) float32 arrays from two uint32 arrays, as ``dfc_box_muller`` in C."""
    rho = np.sqrt(minus_two_log((ra >> np.uint32(1)).astype(np.float32) + _f(0.5)))  # u = that 2^-31 in (2^-32, 1]
    x = (rb << np.uint32(2)).view(np.int32).astype(np.float32) * _f(ANGLE_SCALE)
    z = x * x
    sin = (x + (x * z) * _horner(SIN_POLY, z)).view(np.uint32)
    cos = (_horner(COS_POLY, z) * z + _f(1.0)).view(np.uint32)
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
    """The body of ``dfc_box_muller8``, each statement over the K vectors: the squared radius's chain, then the
    angle's, then the radius, the rotation and the products (the compiler's scheduler interleaves the
    independent chains; see ``_c_vector``): ``box_muller``'s operations in its order, 4 m as m's exponent + 2
    (exact). Measured, no faster: Estrin's scheme for the polynomials (a product more each), the quadrant's signs
    as -x and -rho (an operation fewer, on the chains), the vectors a few at a time, 4 or 8 of them (DFC_G 2, 4)."""
    atanh = _c_horner8("p", _SCALED_ATANH_POLY, "w")
    trig = _c_horner8("ps", SIN_POLY, "zx") + "\n" + _c_horner8("pc", COS_POLY, "zx")
    return f"""\
    const __m256 one = _mm256_set1_ps(1.0f);
    __m256 s[K], w[K], fe[K], r2[K], x[K], zx[K], sn[K], cs[K];
    DFC_EACH(k) {{  /* u = 2^e m by the bits (m in [sqrt 1/2, sqrt 2)), s = -4 (m - 1) / (m + 1) = (4 - 4 m) / (m + 1) */
        __m256 v = _mm256_add_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(ra[k], 1)), _mm256_set1_ps(0.5f));
        __m256i t = _mm256_add_epi32(_mm256_castps_si256(v), _mm256_set1_epi32({_LOG_OFFSET}));
        fe[k] = _mm256_cvtepi32_ps(_mm256_srai_epi32(t, 23));
        __m256i mb = _mm256_add_epi32(_mm256_and_si256(t, _mm256_set1_epi32(0x7fffff)), _mm256_set1_epi32({SQRT_HALF_BITS:#x}));
        __m256 m = _mm256_castsi256_ps(mb), m4 = _mm256_castsi256_ps(_mm256_add_epi32(mb, _mm256_set1_epi32(2 << 23)));
        s[k] = _mm256_div_ps(_mm256_sub_ps(_mm256_set1_ps(4.0f), m4), _mm256_add_ps(m, one));
    }}
    DFC_EACH(k) w[k] = _mm256_mul_ps(s[k], s[k]);
{atanh}
    DFC_EACH(k) r2[k] = _mm256_add_ps(s[k], _mm256_mul_ps(_mm256_mul_ps(s[k], w[k]), p[k]));
    DFC_EACH(k) r2[k] = _mm256_add_ps(r2[k], _mm256_mul_ps(fe[k], {_c_set(MINUS_TWO_LN2)}));
    DFC_EACH(k) x[k] = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_slli_epi32(rb[k], 2)), {_c_set(ANGLE_SCALE)});
    DFC_EACH(k) zx[k] = _mm256_mul_ps(x[k], x[k]);
{trig}
    DFC_EACH(k) sn[k] = _mm256_add_ps(x[k], _mm256_mul_ps(_mm256_mul_ps(x[k], zx[k]), ps[k]));
    DFC_EACH(k) cs[k] = _mm256_add_ps(_mm256_mul_ps(pc[k], zx[k]), one);
    DFC_EACH(k) {{
        __m256 rho = _mm256_sqrt_ps(r2[k]);
        /* q = rb >> 30: quadrants 1, 3 (bit 30) swap; a's sign flips by bit 31 ^ bit 30, b's by bit 31 */
        __m256 swap = _mm256_castsi256_ps(_mm256_slli_epi32(rb[k], 1)), sign = _mm256_castsi256_ps(_mm256_set1_epi32((int)0x80000000u));
        __m256 a = _mm256_blendv_ps(cs[k], sn[k], swap), b = _mm256_blendv_ps(sn[k], cs[k], swap);
        a = _mm256_xor_ps(a, _mm256_and_ps(_mm256_xor_ps(_mm256_castsi256_ps(rb[k]), swap), sign));
        b = _mm256_xor_ps(b, _mm256_and_ps(_mm256_castsi256_ps(rb[k]), sign));
        xa[k] = _mm256_mul_ps(a, rho); xb[k] = _mm256_mul_ps(b, rho);
    }}"""


def _c_vector() -> str:
    """The AVX2 pipeline, eight lanes: Philox of eight blocks (the same integer operations), ``dfc_radius2``
    and ``dfc_box_muller`` operation for operation (separate products and sums, the same conversions, the
    quadrant's swap and signs by the same bits), fused with the scale and the add into the destination.
    Each statement runs over DFC_G groups of eight blocks (K independent vectors) before the next, so the
    dependency chains of the vectors interleave; the main loop computes the next blocks' words before the
    normals of the current ones (independent work for the out-of-order core across the call), into the other of
    two buffers (no copy). GCC's first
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
/* the high and low words of eight 32 x 32 -> 64-bit products: the high ones from the even and odd lanes' full
   products by one shuffle, which leaves them in the order [0, 2, 1, 3] of the input's lanes within each 128-bit
   half (a shift and a blend would keep the order); the low ones in one instruction, in the input's order. The two
   orders alternate from round to round (c0, c2 the one, c1, c3 the other): Philox's xors only ever meet words in
   the same order, or a value common to every lane */
DFC_INLINE void dfc_mulhilo8(__m256i a, __m256i m, __m256i *hi, __m256i *lo) {{
    __m256 pe = _mm256_castsi256_ps(_mm256_mul_epu32(a, m)), po = _mm256_castsi256_ps(_mm256_mul_epu32(_mm256_srli_epi64(a, 32), m));
    *hi = _mm256_castps_si256(_mm256_shuffle_ps(pe, po, 0xdd)); *lo = _mm256_mullo_epi32(a, m);
}}
/* the four words of blocks j .. j + 8 DFC_G - 1 of step (t0, t1) as Box-Muller's pairs: ra, rb [g] lane l = words
   0, 1 of block j + 8 g + l, ra, rb [DFC_G + g] its words 2, 3
   (the key is xored into the other word while the product runs: the same xors, regrouped). Only c0 = j differs
   between the blocks of a step, so round 1's product M1 t1 and round 2's M0 c0 (c0 = hi(M1 t1) ^ t0 ^ k0 in
   every lane) are the same for all: scalars, once a call (two of the twenty vector products fewer) */
DFC_INLINE void dfc_philox8(uint32_t k0, uint32_t k1, uint32_t t0, uint32_t t1, long j, __m256i *ra, __m256i *rb) {{
    enum {{ K = DFC_G }};
    const __m256i m0 = _mm256_set1_epi32((int){M0:#x}u), m1 = _mm256_set1_epi32((int){M1:#x}u);
    const uint64_t p1 = (uint64_t)t1 * {M1:#x}u, p0 = (uint64_t)((uint32_t)(p1 >> 32) ^ t0 ^ k0) * {M0:#x}u;
    /* after round 1: c0 = hi(p1) ^ t0 ^ k0, c1 = lo(p1) (all lanes), c2 = hi(M0 j) ^ k1, c3 = lo(M0 j);
       after round 2: c0 = hi(M1 c2) ^ c1 ^ k0', c1 = lo(M1 c2), c2 = hi(p0) ^ c3 ^ k1', c3 = lo(p0) (all lanes) */
    const __m256i ka = _mm256_set1_epi32((int)((uint32_t)p1 ^ (k0 + {W0:#x}u))), kb = _mm256_set1_epi32((int)((uint32_t)(p0 >> 32) ^ (k1 + {W1:#x}u)));
    const __m256i k1v = _mm256_set1_epi32((int)k1), l0 = _mm256_set1_epi32((int)(uint32_t)p0);
    __m256i c0[K], c1[K], c2[K], c3[K];
    DFC_EACH(k) {{
        __m256i h, l, h1, l1;
        dfc_mulhilo8(_mm256_add_epi32(_mm256_set1_epi32((int)(j + 8 * k)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)), m0, &h, &l);
        dfc_mulhilo8(_mm256_xor_si256(h, k1v), m1, &h1, &l1);
        c0[k] = _mm256_xor_si256(h1, ka); c1[k] = l1; c2[k] = _mm256_xor_si256(l, kb); c3[k] = l0;
    }}
    uint32_t a = k0 + 2 * {W0:#x}u, b = k1 + 2 * {W1:#x}u;
    _Pragma("GCC unroll {ROUNDS - 2}") for (int r = 2; r < {ROUNDS}; r++) {{
        const __m256i ka = _mm256_set1_epi32((int)a), kb = _mm256_set1_epi32((int)b);
        DFC_EACH(k) {{
            __m256i h0, l0, h1, l1;
            dfc_mulhilo8(c0[k], m0, &h0, &l0); dfc_mulhilo8(c2[k], m1, &h1, &l1);
            c0[k] = _mm256_xor_si256(h1, _mm256_xor_si256(c1[k], ka)); c1[k] = l1;
            c2[k] = _mm256_xor_si256(h0, _mm256_xor_si256(c3[k], kb)); c3[k] = l0;
        }}
        a += {W0:#x}u; b += {W1:#x}u;
    }}
    /* after the ten rounds from c0 = j, c0 and c2 are in the counter's lane order, c1 and c3 in the other (lanes 1
       and 2 of each half swapped back by a shuffle) */
    DFC_EACH(k) {{ ra[k] = c0[k]; rb[k] = _mm256_shuffle_epi32(c1[k], 0xd8); ra[K + k] = c2[k]; rb[K + k] = _mm256_shuffle_epi32(c3[k], 0xd8); }}
}}
/* dfc_box_muller on K vectors of eight pairs each: xa[k], xb[k] from ra[k], rb[k] */
#define K (2 * DFC_G)
static __attribute__((noinline)) DFC_OPT void dfc_box_muller8(const __m256i *ra, const __m256i *rb, __m256 *xa, __m256 *xb) {{
{_c_box_muller8()}
}}
#undef K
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
    long wj = -1;  /* the blocks whose words ra[h], rb[h] hold (two buffers, h the current one) */ \\
    int h = 0; \\
    __m256i ra[2][2 * DFC_G], rb[2][2 * DFC_G]; \\
    __m256 za[2 * DFC_G], zb[2 * DFC_G]; \\
    for (; j + b <= m && 3 * m + j + b <= n; j += b, h ^= 1) {{ \\
        if (wj != j) dfc_philox8(c[0], c[1], c[2], c[3], j, ra[h], rb[h]); \\
        dfc_philox8(c[0], c[1], c[2], c[3], wj = j + b, ra[h ^ 1], rb[h ^ 1]); \\
        dfc_box_muller8(ra[h], rb[h], za, zb); \\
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
        if (wj != j) dfc_philox8(c[0], c[1], c[2], c[3], j, ra[h], rb[h]); \\
        dfc_box_muller8(ra[h], rb[h], za, zb); \\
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
static inline float dfc_radius2(float v) {{  /* -2 log u, u = v 2^-31: e and m by the bits */
    uint32_t bits; memcpy(&bits, &v, 4);
    int32_t eb = (int32_t)(bits + (uint32_t){_LOG_OFFSET});
    uint32_t mb = (uint32_t)(eb & 0x7fffff) + {SQRT_HALF_BITS:#x}u;
    float fe = (float)(eb >> 23), m;
    memcpy(&m, &mb, 4);
    float s = (4.0f - m * 4.0f) / (m + 1.0f), w = s * s;  /* -4 (m - 1) / (m + 1), 16 s^2 */
{_c_horner("p", _SCALED_ATANH_POLY, "w")}
    float t = s + (s * w) * p;
    return t + fe * {_c_float(MINUS_TWO_LN2)};
}}
static inline void dfc_box_muller(uint32_t ra, uint32_t rb, float *xa, float *xb) {{
    float rho = sqrtf(dfc_radius2((float)(int32_t)(ra >> 1) + 0.5f));
    float x = (float)(int32_t)(rb << 2) * {_c_float(ANGLE_SCALE)}, z = x * x;
{_c_horner("ps", SIN_POLY, "z")}
{_c_horner("pc", COS_POLY, "z")}
    float s = x + (x * z) * ps, c = pc * z + 1.0f;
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
