/* types.h: every struct that crosses the host/device boundary, defined once.
 *
 * Compiled as C++17 by the host and as OpenCL C 1.2 by every device program.
 * Rules (../shared/style.md, pattern 1): plain 32-bit scalars and fixed arrays,
 * no float3/bool/size_t/enum/pointer/bit-field, no #ifdef inside a struct,
 * every struct a whole number of 16-byte rows. Sizes and offsets are asserted
 * here on both sides (QSTATIC_ASSERT) and reported by kernels/probe.cl to
 * tests/device/test_layout.cpp, which compares them with the host's offsetof. */
#ifndef QUASAR_TYPES_H
#define QUASAR_TYPES_H
#include "qcompat.h"

/* ---- BVH (host/bvh flattens Embree's tree into these) ------------------- */

/* A node of the 4-wide BVH, 128 bytes (two cache lines). It holds the boxes
 * of up to four children in lanes, one row of four floats per box plane:
 * box[2 a][c] is the lower bound of child c on axis a, box[2 a + 1][c] the
 * upper one, so that traversal tests all four boxes with float4 arithmetic
 * and picks each axis's near plane row by the sign of the ray direction.
 * Lane c: count[c] > 0 is a leaf of count[c] triangles starting at child[c]
 * in the reordered triangle array; count[c] == 0 an inner node, child[c] its
 * index in the node array; an empty lane has count 0 and an inverted box
 * (lower BVH_EMPTY_LO, upper BVH_EMPTY_HI) that no ray enters.
 * Node 0 is the root. */
typedef struct {
  float box[6][4];
  int child[4];
  int count[4];
} BvhNode;

/* Deepest node (edges from the root) build_bvh allows: the traversal stack
 * of intersect.h holds 3 BVH_MAX_DEPTH + 4 entries. */
#define BVH_MAX_DEPTH 21
/* A node of the 8-wide compressed BVH (BVH8), 96 bytes: the boxes of up to
 * eight children quantised to 8 bits relative to the node's own box, as in
 * compressed wide BVHs for GPUs (Ylitie, Karras and Laine, "Efficient
 * Incoherent Ray Traversal on GPUs Through Compressed Wide BVHs", HPG 2017).
 * Child c's plane on axis a is org[a] + q * 2^e[a], q an unsigned byte,
 * computed exactly in float (host/bvh/bvh_build.cpp chooses org and e so that
 * it is; intersect.h, "Compressed boxes"). Bytes are addressed as bytes
 * (uchar pointers on both sides), so the layout does not depend on the
 * byte order of a 32-bit word.
 *  - exps: byte a (a = 0, 1, 2) is e[a] + 127, the scale's float exponent
 *    field; byte 3 is 0.
 *  - q: row r = 2 a (lower planes) or 2 a + 1 (upper) is bytes 8 r .. 8 r + 7,
 *    one per slot, as BvhNode.box.
 *  - lane: bytes 0-7 `first` and 8-15 `count` of each slot. count 1..32: a
 *    leaf of count triangles from tri_base + first (the range format of the
 *    4-wide tree); count 0: an inner child, node child_base + first (inner
 *    children are contiguous, in slot order); count 255: an empty slot (its
 *    q rows are 255 below and 0 above, an inverted box).
 *  - Slots are ordered by direction (octant order): slot s holds the child
 *    nearest along the diagonal direction whose sign bits are s (bit a set:
 *    negative on axis a), so that a ray of octant s visits slots in the order
 *    s, s ^ 1, ..., s ^ 7 front to back (approximately).
 * Node 0 is the root. */
typedef struct {
  float org[3];
  uint exps;
  int child_base; /* node index of the first inner child */
  int tri_base;   /* first triangle of the leaf children, contiguous in slot order */
  int pad[2];
  uint lane[4];   /* first[8], count[8] as bytes */
  uint q[12];     /* 6 rows of 8 bytes */
} BvhNode8;
#define BVH8_COUNT_INNER 0
#define BVH8_COUNT_EMPTY 255
/* Deepest node of the 8-wide tree: its traversal stack holds
 * 7 BVH8_MAX_DEPTH + 8 entries (intersect.h). */
#define BVH8_MAX_DEPTH 12

/* Box of an empty lane: inverted on every axis, so that for every ray the
 * near plane's distance exceeds the far one's, and finite (its products with
 * RAY_INV_BIG stay below FLT_MAX) for builds with finite-only maths. */
#define BVH_EMPTY_LO 1.0e18f
#define BVH_EMPTY_HI (-1.0e18f)

/* A primitive as traversal reads it, 48 bytes, in BVH leaf order: a triangle
 * (kind PRIM_TRIANGLE = 0, vertices p0, p1, p2), or with FEAT_ANALYTIC an
 * analytic shape in the same array and the same leaves, told apart by `kind`:
 *   PRIM_SPHERE  centre p0, radius p1[0] (p1[1], p1[2], p2 unused, 0)
 *   PRIM_DISK    centre p0, unit normal p1 (its front), radius p2[0]
 * (intersect.h, prim_intersect; host/device/device_scene.cpp writes them). */
typedef struct {
  float p0[3];
  int prim; /* index into the scene's triangle list (TriShade) */
  float p1[3];
  int kind; /* PRIM_TRIANGLE, PRIM_SPHERE, PRIM_DISK */
  float p2[3];
  int pad1;
} TriVerts;

#define PRIM_TRIANGLE 0
#define PRIM_SPHERE 1
#define PRIM_DISK 2

/* Shading data of a scene triangle, indexed by TriVerts.prim. 80 bytes. */
typedef struct {
  float n0[3];
  int material;
  float n1[3];
  int light; /* emitter index in Light[], or -1 */
  float n2[3];
  int flags; /* TRI_HAS_NORMALS | TRI_HAS_UV */
  float uv[6];
  float area;
  int medium; /* index in Medium[] of the medium inside this triangle's closed
                 mesh (the side against ng), or -1: not a medium boundary */
} TriShade;

#define TRI_HAS_NORMALS 1
#define TRI_HAS_UV 2
#define TRI_SENSOR 4 /* part of a mesh flagged "sensor": records every photon, direct ones included */
/* An analytic primitive (FEAT_ANALYTIC): its TriShade holds the shape in
 * world space, n0 = centre, n1 = unit normal (disk), uv[0] = radius; a
 * sphere's n1, n2 = its object's x and y axes and uv[1] = +1, or -1 where
 * they are mirrored (its z axis uv[1] (x cross y)); normals and texture
 * coordinates are computed at the hit (surface.h). */
#define TRI_SPHERE 8
#define TRI_DISK 16

/* ---- Materials ---------------------------------------------------------- */

/* One struct for every material: a mixture of parts, each a separate BSDF term
 * so the quasi-specular split can address it (method.md eq. 6):
 *   diffuse  Lambert, albedo kd (constant, checkerboard or image texture)
 *   lobe     energy-normalised Phong around the mirror direction, albedo ks,
 *            exponent phong_n:  f = ks (n+2)/(2 pi) cos^n(alpha)
 *   specular purely specular part: mirror (albedo km), smooth dielectric (ior)
 *            or thin dielectric sheet (ior)
 * qs_mask says which non-specular parts are quasi-specular (Fs); the rest is Fd.
 * Microfacet materials (mf_kind != MF_NONE, bsdf.h, microfacet.h) reuse the
 * parts: a rough conductor's GGX lobe is the lobe part (albedo ks = its
 * "specular" multiplier, roughness alpha_u/alpha_v, Fresnel from mf_eta/mf_k),
 * a smooth conductor the mirror (km) with the conductor's Fresnel; a plastic
 * is a diffuse part (kd) under a dielectric coat of index ior: the coat is the
 * lobe part (rough, GGX) or the mirror (smooth), see bsdf.h; a rough dielectric
 * (spec_kind SPEC_DIELECTRIC, mf_kind MF_DIELECTRIC, index ior) is the lobe
 * part alone, reflecting and transmitting, and has no specular part. */
typedef struct {
  float kd[3];
  int spec_kind; /* SPEC_NONE, SPEC_MIRROR, SPEC_DIELECTRIC, SPEC_NULL, SPEC_THIN_DIELECTRIC */
  float ks[3];
  float phong_n;
  float km[3];
  float ior;
  float kd2[3];      /* second checker albedo */
  float tex_scale;   /* checker square size (world units) */
  int tex_kind;      /* TEX_CONST, TEX_CHECKER, TEX_IMAGE */
  int tex_index;     /* image texture index, -1 none */
  int two_sided;
  int qs_mask;       /* QS_DIFFUSE | QS_LOBE: parts declared quasi-specular */
  float mf_eta[3];   /* MF_CONDUCTOR: real part of the relative index; MF_CONDUCTOR_F0: f0 */
  int mf_kind;       /* MF_NONE, MF_CONDUCTOR, MF_CONDUCTOR_F0, MF_PLASTIC, MF_DIELECTRIC */
  float mf_k[3];     /* MF_CONDUCTOR: imaginary part (extinction) of the index */
  float alpha_u;     /* GGX roughness along the shading frame's tangent (0: smooth) */
  float alpha_v;     /* ... along the bitangent */
  float mf_fdr;      /* MF_PLASTIC: internal diffuse Fresnel reflectance Fdr_int of the coat */
  int mf_table;      /* MF_PLASTIC, rough: offset in the texel buffer of the coat's external
                        transmittance t(cos), PLASTIC_TABLE_RES floats at cos = i / (RES - 1); -1 smooth */
  int mf_nonlinear;  /* MF_PLASTIC: Mitsuba's "nonlinear" (internal scattering shifts the colour) */
  float mf_dsel;     /* MF_PLASTIC: the diffuse part's selection factor (1 - w) / w, w Mitsuba's
                        specular_sampling_weight */
  float pad_mf[3];
} Material;

#define SPEC_NONE 0
#define SPEC_MIRROR 1
#define SPEC_DIELECTRIC 2
#define SPEC_NULL 3 /* index-matched medium boundary: invisible to light (FEAT_MEDIA only) */
#define SPEC_THIN_DIELECTRIC 4 /* a thin sheet of index ior: reflects, or passes straight through (bsdf.h) */
#define TEX_CONST 0
#define TEX_CHECKER 1
#define TEX_IMAGE 2
#define QS_DIFFUSE 1
#define QS_LOBE 2
#define MF_NONE 0
#define MF_CONDUCTOR 1    /* complex index eta + i k, exact Fresnel (fresnel.h) */
#define MF_CONDUCTOR_F0 2 /* normal-incidence reflectance f0, Schlick's Fresnel */
#define MF_PLASTIC 3      /* Mitsuba's plastic (smooth coat) / roughplastic (GGX coat) */
#define MF_DIELECTRIC 4   /* with SPEC_DIELECTRIC: Mitsuba's roughdielectric, a GGX lobe that reflects and
                             transmits (the lobe part, both sides; bsdf.h "Rough dielectric") */
#define PLASTIC_TABLE_RES 64

/* An image texture: a window into the flat float RGB texel buffer. */
typedef struct {
  int offset; /* first float of the texture in the texel buffer */
  int width;
  int height;
  int pad;
} TextureInfo;

/* ---- Participating media (method.md section 5) ------------------------------ */

/* A homogeneous medium filling the inside of a closed mesh, coefficients in
 * 1/m per channel, Henyey-Greenstein phase function with mean cosine g
 * (hg.h). sigma_t = sigma_s + sigma_a is stored so that kernels need not add.
 * phase: MEDIUM_PHASE_DIFFUSE, volume scattering is truly diffuse (Fd); or
 * MEDIUM_PHASE_QS, the whole phase function is quasi-specular (Fs). */
typedef struct {
  float sigma_s[3];
  float g;
  float sigma_a[3];
  int phase;
  float sigma_t[3];
  int pad;
} Medium;

#define MEDIUM_PHASE_DIFFUSE 0
#define MEDIUM_PHASE_QS 1

/* ---- Lights ------------------------------------------------------------- */

/* LIGHT_AREA: triangles [first_tri, first_tri + tri_count) of EmitTri[], each
 * emitting radiance `value` from its front side (or both, LIGHT_TWO_SIDED).
 * LIGHT_POINT: intensity `value` (W/sr) at `pos`.
 * LIGHT_DIRECTIONAL: irradiance `value` (W/m^2) travelling along `pos`
 * (a unit vector); photons start on a disc covering the scene bounds.
 * LIGHT_SPOT: intensity `value` (W/sr) on the axis `dir` (unit) at `pos`,
 * times Mitsuba 3's linear falloff clamp((cutoff - theta) * inv_transition,
 * 0, 1), zero outside the cone cos theta > cos_cutoff (lights.h).
 * LIGHT_ENVIRONMENT: constant radiance `value` arriving from every
 * direction (rays that leave the scene); at most one, always the last light.
 * LIGHT_SPHERE, LIGHT_DISK (FEAT_ANALYTIC): an exact sphere or disk emitting
 * radiance `value` (front side, or both with LIGHT_TWO_SIDED; a sphere's
 * front is its outside), centre `pos`, `radius`, disk normal `dir`, surface
 * `area`; sampled by the cone of directions (sphere) or by area (disk). */
typedef struct {
  int kind;
  int first_tri;
  int tri_count;
  int flags;    /* LIGHT_TWO_SIDED | LIGHT_INVISIBLE */
  float value[3];
  float power;  /* total emitted power (luminance-weighted), for selection */
  float pos[3];
  float area;
  float select_pdf; /* selection probability, power / total (light_select draws by the alias table below) */
  float cos_cutoff;     /* spot: cosine of the cutoff angle */
  float cutoff;         /* spot: cutoff angle (radians) */
  float dir[3];         /* spot: unit axis */
  float inv_transition; /* spot: 1 / (cutoff - beam width), 1e30 when they are equal */
  float radius;         /* sphere, disk: radius */
  int prim;             /* sphere, disk: its scene primitive (TriShade index before the BVH order), -1 invisible */
  float alias_q;        /* Vose alias table (host/scene/lights.cpp): slot i keeps light i with */
  int alias;            /* probability alias_q, else gives light `alias` (lights.h, light_select) */
} Light;

#define LIGHT_AREA 0
#define LIGHT_POINT 1
#define LIGHT_DIRECTIONAL 2
#define LIGHT_SPOT 3
#define LIGHT_ENVIRONMENT 4
#define LIGHT_SPHERE 5 /* FEAT_ANALYTIC: an exact sphere, centre pos, radius, area 4 pi r^2 */
#define LIGHT_DISK 6   /* FEAT_ANALYTIC: an exact disk, centre pos, unit normal dir (front), radius */
#define LIGHT_TWO_SIDED 1
#define LIGHT_INVISIBLE 2
#define LIGHT_QUAD 4 /* area light of one rectangle, emit[first_tri] = p0 p1 p2, emit[first_tri + 1] = p0 p2 p3 */

/* A triangle of an area light, with its cumulative area within the light. */
typedef struct {
  float p0[3];
  int light;
  float e1[3]; /* p1 - p0 */
  float cdf;   /* cumulative area fraction within its light, last = 1 */
  float e2[3]; /* p2 - p0 */
  float area;
} EmitTri;

/* ---- Camera and per-render parameters ------------------------------------ */

/* Values users tune live here and never force a recompile (style.md, pattern 3). */
typedef struct {
  float cam_pos[3];
  int width;
  float cam_dir[3];   /* unit view direction */
  int height;
  float cam_right[3]; /* scaled so that x in [-1, 1] spans the image width */
  int seed;
  float cam_up[3];    /* scaled so that y in [-1, 1] spans the image height */
  int pass;
  int method;       /* METHOD_* */
  int bdd;          /* backward diffuse depth N (method.md eq. 5) */
  int variant;      /* VARIANT_MAIN, VARIANT_ALT */
  int max_depth;    /* user cap on scattering events, 0 = none (path_depth.h) */
  int light_count;
  int emit_tri_count;
  int photon_count;   /* photons in the kd-tree this pass */
  int knn;            /* 0: fixed radius */
  float radius;       /* gather radius (world units) */
  float photon_scale; /* 1 / photons emitted this pass */
  float scene_radius; /* radius of the scene's bounding sphere */
  float ray_eps;      /* spawn-offset scale min(1, scene radius), see intersect.h */
  float scene_center[3];
  int flags;          /* PARAM_* */
  int spp;            /* samples per pixel in this pass */
  int max_photons;    /* capacity of the photon buffer */
  float cut_probe;    /* share of capped camera paths that go on for the meter (path_depth.h) */
  int gather_kernel;  /* KD_KERNEL_* (kdtree.h) */
  int tile_offset;    /* first pixel of this launch (launches are split in tiles) */
  int tile_count;     /* pixels in this launch */
  int camera_medium;  /* medium the camera is in (Medium index), -1 none */
  int pad2;
  /* One kd-tree per illumination component: photons of tag t are
   * [tag_start[t], tag_start[t + 1]) of the photon buffer, each range its own
   * left-balanced tree, tag_start[3] = photon_count; or tag_start[0] = -1:
   * one tree holds every tag (chosen at BDD 0). bench/bench_tags.cpp: a
   * vertex before BDD (E0 + Eqc only) gathers 9.6x faster in per-component
   * trees, a vertex that needs all components 15 % faster in one tree. */
  int tag_start[4];
} RenderParams;

#define METHOD_PT 1
#define METHOD_STANDARD 2
#define METHOD_QS 3
#define VARIANT_MAIN 0
#define VARIANT_ALT 1
#define PARAM_PHOTON_DIRECT 1 /* estimate direct light from photons, not NEE */
#define PARAM_SENSORS 2       /* the scene has sensor meshes (illuminance maps) */

/* ---- Photons ------------------------------------------------------------ */

/* A deposited photon, 48 bytes. After the kd-tree build (host/photon) the
 * array is a left-balanced implicit tree: node i has children 2i+1, 2i+2 and
 * splits on axis `flags & PHOTON_AXIS_MASK`. */
typedef struct {
  float pos[3];
  int tag;      /* TAG_E0, TAG_EQC, TAG_ED (method.md section 4) */
  float power[3];
  int flags;    /* kd-tree split axis in the low two bits */
  float wi[3];  /* unit direction toward where the photon came from */
  int nrm;      /* surface normal, octahedral 2 x 16 bits (photon_nrm_*) */
} Photon;

#define PHOTON_AXIS_MASK 3 /* Photon.flags after the kd-tree build: split axis 0, 1 or 2 */
#define TAG_E0 0
#define TAG_EQC 1
#define TAG_ED 2
/* As written by the photon kernel, before the host restores the canonical
 * order: tag | (event number << PHOTON_EVENT_SHIFT), flags = path index. */
#define PHOTON_EVENT_SHIFT 4
#define PHOTON_TAG_MASK 15

/* The photon kernel's counters (one uint each, reset before every launch of
 * at most 2^22 photons): deposits written, photon paths a user max_depth
 * ended, their power (max channel over the emitted one, at most
 * PHOTON_CUT_POWER_CLAMP, in units of 1 / PHOTON_CUT_POWER_UNITS: 2^22 x 512
 * fits a uint), and paths that reached the safety bound (path_depth.h). */
#define PHOTON_STAT_STORED 0
#define PHOTON_STAT_CUT 1
#define PHOTON_STAT_CUT_POWER 2
#define PHOTON_STAT_SAFETY 3
#define PHOTON_STAT_COUNT 4
#define PHOTON_CUT_POWER_UNITS 128
#define PHOTON_CUT_POWER_CLAMP 4

/* Per-pixel output of one camera pass; the host accumulates in double. */
#define LAYER_BEAUTY 0
#define LAYER_EMIT 1   /* emission seen directly or through specular chains */
#define LAYER_DIRECT 2 /* next-event estimation (the direct part of E0) */
#define LAYER_E0 3     /* caustic photons */
#define LAYER_EQC 4
#define LAYER_ED 5
/* Layers 1 .. LAYER_SUMMED - 1 sum to the beauty layer; the others do not. */
#define LAYER_SUMMED 6
#define LAYER_CUT 6  /* light past a user max_depth, the meter's estimate (path_depth.h) */
#define LAYER_BIAS 7 /* photon methods: gathers at radius r minus the same at r / 2 (bias indicator) */
#define LAYER_COUNT 8

/* ---- Layout checks, same numbers on both sides ---------------------------- */
QSTATIC_ASSERT(bvhnode_size, sizeof(BvhNode) == 128);
QSTATIC_ASSERT(bvhnode8_size, sizeof(BvhNode8) == 96);
QSTATIC_ASSERT(triverts_size, sizeof(TriVerts) == 48);
QSTATIC_ASSERT(trishade_size, sizeof(TriShade) == 80);
QSTATIC_ASSERT(material_size, sizeof(Material) == 144);
QSTATIC_ASSERT(texinfo_size, sizeof(TextureInfo) == 16);
QSTATIC_ASSERT(medium_size, sizeof(Medium) == 48);
QSTATIC_ASSERT(light_size, sizeof(Light) == 92);
QSTATIC_ASSERT(emittri_size, sizeof(EmitTri) == 48);
QSTATIC_ASSERT(params_size, sizeof(RenderParams) == 176);
QSTATIC_ASSERT(photon_size, sizeof(Photon) == 48);

#endif
