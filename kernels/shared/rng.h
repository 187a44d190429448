/* rng.h: counter-based random numbers, identical on host and device.
 *
 * Random123's Philox4x32-10 (Salmon et al., SC'11) maps (counter, key) to four
 * 32-bit words with no state to carry between work-items. A stream is named by
 * (seed, pass, index): key = (seed, pass), counter = (index, domain, n, 0) where
 * n counts blocks of four words drawn so far. Distinct indices, passes, seeds or
 * domains (camera, photon, test...) never share a counter. The same header
 * compiled by g++ is the host reference the device tests compare against.
 *
 * Quasi-Monte Carlo for camera samples (rng_qmc_start, called by camera.h's
 * camera_sample_dir for the path tracer and the photon methods): the
 * first RNG_QMC_DIMS numbers of sample k of a pixel's pass are dimension
 * pairs of the Sobol (0,2)-sequence, each pair with its own shuffle of the
 * sample index and its own nested uniform scramble (Owen scrambling by the
 * Laine-Karras hash; Burley, "Practical Hash-based Owen Scrambling", JCGT
 * 2020), seeded per (seed, pass, pixel, domain); the rest from Philox. The k samples
 * of a pass are then a scrambled net, while passes stay independent (their
 * variance is the error budget's). Each point is uniform in [0, 1)^d: the
 * estimate is unbiased. Streams that never call rng_qmc_start (photons,
 * tests) are Philox alone. */
#ifndef QUASAR_RNG_H
#define QUASAR_RNG_H
#include "qcompat.h"
#include <Random123/philox.h>

/* Domains keep camera paths, photon paths and lens/pixel jitter apart. */
#define RNG_DOMAIN_CAMERA 1u
#define RNG_DOMAIN_PHOTON 2u
#define RNG_DOMAIN_TEST 3u
/* The photon methods' camera paths: apart from the path tracer's at the
 * same seed, so that a comparison of the two is not of correlated noise. */
#define RNG_DOMAIN_PHOTON_CAMERA 4u

typedef struct {
  philox4x32_key_t key;
  philox4x32_ctr_t ctr;
  philox4x32_ctr_t out;
  int used; /* words of `out` consumed; 4 = draw a new block */
  uint qmc_seed;  /* the pixel's pass's scramble */
  uint qmc_index_rev; /* the sample's index in the pass, bits reversed */
  uint qmc_shuffled; /* the index as the current dimension pair shuffles it */
  uint qmc_odd_seed; /* the current pair's second component's scramble */
  int qmc_dim;    /* the next dimension; -1: Philox only */
} Rng;

/* Dimensions of a camera sample drawn by QMC (rng_qmc_start): the pixel's
 * two, then per vertex the light choice, the light point (a pair), the BSDF
 * part and direction (a pair), pairs aligned by rng_2d: the first three
 * events' numbers. 0: Philox only. */
#ifndef RNG_QMC_DIMS
#define RNG_QMC_DIMS 24
#endif

QFN Rng rng_make(uint seed, uint pass, uint index, uint domain) {
  Rng r;
  r.key.v[0] = seed;
  r.key.v[1] = pass;
  r.ctr.v[0] = index;
  r.ctr.v[1] = domain;
  r.ctr.v[2] = 0u;
  r.ctr.v[3] = 0u;
  r.out = r.ctr;
  r.used = 4;
  r.qmc_seed = 0u;
  r.qmc_index_rev = 0u;
  r.qmc_shuffled = 0u;
  r.qmc_odd_seed = 0u;
  r.qmc_dim = -1;
  return r;
}

/* A 32-bit integer hash (a multiply-xorshift finaliser; for scramble seeds only). */
QFN uint rng_hash(uint x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

QFN uint rng_reverse_bits(uint x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
  return (x >> 16) | (x << 16);
}

/* The Sobol sequence's second dimension of the index's low 16 bits, bits
 * reversed (its directions reversed are w_0 = 1, w_{j+1} = w_j ^ w_j << 1,
 * Pascal's triangle mod 2: bit k of the result is the parity of the index's
 * bits j with k a subset of j, a superset transform in four steps). */
QFN uint rng_sobol_dim1_reversed(uint i) {
  uint x = i & 0xFFFFu;
  x ^= (x >> 1) & 0x5555u;
  x ^= (x >> 2) & 0x3333u;
  x ^= (x >> 4) & 0x0F0Fu;
  x ^= (x >> 8) & 0x00FFu;
  return x;
}

/* The Laine-Karras hash: bit k of the result depends on bits 0..k of x
 * alone, a bijection (Burley's constants); on the reversed word, a nested
 * uniform (Owen) scramble. */
QFN uint rng_laine_karras(uint x, uint seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

/* The next QMC number of the sample (dimension r->qmc_dim). An even
 * dimension starts a pair: the sample's index shuffled by the pair's own
 * nested scramble (indices 0 .. 2^m - 1 map onto an aligned block of 2^m; its
 * low 16 bits keep that for passes of up to 65 536 samples, the high bits
 * being a digital shift that the scramble after it absorbs), kept for the
 * odd one. Component 0 is the shuffled index's bits reversed, component 1
 * the Sobol second dimension, each nested-scrambled with its own seed:
 * owen(v) = reverse(laine_karras(reverse(v))), so owen(reverse(i)) =
 * reverse(laine_karras(i)). The even dimension keeps what the odd one
 * needs (the shuffled index, the second component's scramble), and the
 * reversed index is taken once a sample (rng_qmc_start). */
QFN uint rng_qmc_next(Rng* r) {
  uint d = (uint)r->qmc_dim;
  r->qmc_dim += 1;
  if (d & 1u)
    return rng_reverse_bits(rng_laine_karras(rng_sobol_dim1_reversed(r->qmc_shuffled), r->qmc_odd_seed));
  uint pair_seed = rng_hash(r->qmc_seed ^ rng_hash(d >> 1));
  r->qmc_odd_seed = rng_hash(pair_seed ^ 0x63d83595u);
  r->qmc_shuffled = rng_reverse_bits(rng_laine_karras(r->qmc_index_rev, pair_seed)) & 0xFFFFu;
  return rng_reverse_bits(rng_laine_karras(r->qmc_shuffled, rng_hash(pair_seed ^ 0xa511e9b3u)));
}

/* The scramble of a pixel's pass (seed, pass, pixel) in a domain. The path
 * tracer's (RNG_DOMAIN_CAMERA) is the hash of the first three alone, as it
 * was before other domains drew QMC numbers. */
QFN uint rng_qmc_seed(uint seed, uint pass, uint pixel, uint domain) {
  uint h = rng_hash(seed ^ rng_hash(pass ^ rng_hash(pixel)));
  return domain == RNG_DOMAIN_CAMERA ? h : rng_hash(h ^ domain);
}

/* Sample `index` of the pass begins: its first RNG_QMC_DIMS numbers by QMC. */
QFN void rng_qmc_start(Rng* r, uint index, uint seed) {
  r->qmc_seed = seed;
  r->qmc_index_rev = rng_reverse_bits(index);
  r->qmc_dim = RNG_QMC_DIMS > 0 ? 0 : -1;
}

QFN uint rng_u32(Rng* r) {
  if (r->used == 4) {
    r->out = philox4x32(r->ctr, r->key);
    r->ctr.v[2] += 1u;
    r->used = 0;
  }
  uint v = r->out.v[r->used];
  r->used += 1;
  return v;
}

/* Uniform in [0, 1): the top 24 bits, so the result is exact in float and
 * never rounds up to 1.0f. The largest value is 1 - 2^-24. */
QFN float rng_u01(Rng* r) {
  uint v;
  if (r->qmc_dim >= 0 && r->qmc_dim < RNG_QMC_DIMS) {
    v = rng_qmc_next(r);
  } else {
    v = rng_u32(r);
  }
  return (float)(v >> 8) * (1.0f / 16777216.0f);
}

/* The two numbers of one 2D sample (a light point, a direction, a pixel
 * position): under QMC one dimension pair (an odd dimension is skipped);
 * otherwise the next two numbers, as two rng_u01 calls. */
QFN void rng_2d(Rng* r, float* a, float* b) {
  if (r->qmc_dim >= 0 && (r->qmc_dim & 1)) r->qmc_dim += 1;
  *a = rng_u01(r);
  *b = rng_u01(r);
}

#endif
