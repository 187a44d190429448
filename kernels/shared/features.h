/* features.h: the scene's feature mask, one bit per feature that changes the
 * shape of the code (style.md pattern 3; Cycles' kernel feature masks). The
 * host computes the mask from the scene (host/scene) and builds each program
 * with -DQUASAR_FEATURES=<mask>; this header turns each bit into a QF_ macro
 * that is 0 or 1, so that `#if QF_MEDIA` removes code a scene does not use.
 * Values users tune (BDD, radius, g) are never features. Without
 * QUASAR_FEATURES (the host build of the shared maths) everything is on. */
#ifndef QUASAR_FEATURES_H
#define QUASAR_FEATURES_H

#define FEAT_CHECKER (1u << 0)
#define FEAT_TEXTURE_IMAGE (1u << 1)
#define FEAT_LOBE (1u << 2)
#define FEAT_MIRROR (1u << 3)
#define FEAT_DIELECTRIC (1u << 4)
#define FEAT_POINT_LIGHT (1u << 5)
#define FEAT_DIRECTIONAL_LIGHT (1u << 6)
#define FEAT_QS (1u << 7)    /* some material has a quasi-specular part */
#define FEAT_MEDIA (1u << 8) /* some object holds a participating medium */
#define FEAT_SENSORS (1u << 9) /* some mesh is a sensor: each photon record carries its triangle */
#define FEAT_MICROFACET (1u << 10) /* some material has a GGX lobe or a conductor's Fresnel */
#define FEAT_SPOT_LIGHT (1u << 11)
#define FEAT_ENVIRONMENT_LIGHT (1u << 12)
#define FEAT_ANALYTIC (1u << 13) /* exact spheres or disks (intersect.h, surface.h, lights.h) */
#define FEAT_ALL 0x3fffu

#ifndef QUASAR_FEATURES
#define QUASAR_FEATURES FEAT_ALL
#endif

/* The bits a program's code reads (QUASAR_PROGRAM_BITS, defined by the .cl
 * file before its first include; every bit where it defines none). The host
 * builds each program with the scene's mask ANDed with these bits, so that
 * scenes that differ only in bits a program never reads share its binary
 * (host/render/renderer.cpp). The path tracer's kernels read no bit of the
 * photon methods' camera and photon rules: lobe, mirror and dielectric parts
 * are the same code to them, and the quasi-specular split and the sensors'
 * photon records are not theirs. */
#define FEAT_PATH_TRACER_BITS (FEAT_ALL & ~(FEAT_LOBE | FEAT_MIRROR | FEAT_DIELECTRIC | FEAT_QS | FEAT_SENSORS))
#ifndef QUASAR_PROGRAM_BITS
#define QUASAR_PROGRAM_BITS FEAT_ALL
#endif

/* A QF_ macro of a bit outside QUASAR_PROGRAM_BITS expands to a call of an
 * undefined function-like macro: `#if QF_MIRROR` in such a program is a
 * preprocessor error, `if (QF_MIRROR)` an undeclared function, so a program
 * can never read a bit the host masked off (ProgramBits.AProgramCannotReadABitOutsideItsOwn). */
#if (QUASAR_PROGRAM_BITS) & FEAT_CHECKER
#define QF_CHECKER ((QUASAR_FEATURES & FEAT_CHECKER) != 0)
#else
#define QF_CHECKER QF_CHECKER_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_TEXTURE_IMAGE
#define QF_TEXTURE_IMAGE ((QUASAR_FEATURES & FEAT_TEXTURE_IMAGE) != 0)
#else
#define QF_TEXTURE_IMAGE QF_TEXTURE_IMAGE_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_LOBE
#define QF_LOBE ((QUASAR_FEATURES & FEAT_LOBE) != 0)
#else
#define QF_LOBE QF_LOBE_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_MIRROR
#define QF_MIRROR ((QUASAR_FEATURES & FEAT_MIRROR) != 0)
#else
#define QF_MIRROR QF_MIRROR_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_DIELECTRIC
#define QF_DIELECTRIC ((QUASAR_FEATURES & FEAT_DIELECTRIC) != 0)
#else
#define QF_DIELECTRIC QF_DIELECTRIC_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_POINT_LIGHT
#define QF_POINT_LIGHT ((QUASAR_FEATURES & FEAT_POINT_LIGHT) != 0)
#else
#define QF_POINT_LIGHT QF_POINT_LIGHT_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_DIRECTIONAL_LIGHT
#define QF_DIRECTIONAL_LIGHT ((QUASAR_FEATURES & FEAT_DIRECTIONAL_LIGHT) != 0)
#else
#define QF_DIRECTIONAL_LIGHT QF_DIRECTIONAL_LIGHT_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_QS
#define QF_QS ((QUASAR_FEATURES & FEAT_QS) != 0)
#else
#define QF_QS QF_QS_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_MEDIA
#define QF_MEDIA ((QUASAR_FEATURES & FEAT_MEDIA) != 0)
#else
#define QF_MEDIA QF_MEDIA_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_SENSORS
#define QF_SENSORS ((QUASAR_FEATURES & FEAT_SENSORS) != 0)
#else
#define QF_SENSORS QF_SENSORS_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_MICROFACET
#define QF_MICROFACET ((QUASAR_FEATURES & FEAT_MICROFACET) != 0)
#else
#define QF_MICROFACET QF_MICROFACET_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_SPOT_LIGHT
#define QF_SPOT_LIGHT ((QUASAR_FEATURES & FEAT_SPOT_LIGHT) != 0)
#else
#define QF_SPOT_LIGHT QF_SPOT_LIGHT_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_ENVIRONMENT_LIGHT
#define QF_ENVIRONMENT_LIGHT ((QUASAR_FEATURES & FEAT_ENVIRONMENT_LIGHT) != 0)
#else
#define QF_ENVIRONMENT_LIGHT QF_ENVIRONMENT_LIGHT_is_not_a_bit_of_this_program()
#endif
#if (QUASAR_PROGRAM_BITS) & FEAT_ANALYTIC
#define QF_ANALYTIC ((QUASAR_FEATURES & FEAT_ANALYTIC) != 0)
#else
#define QF_ANALYTIC QF_ANALYTIC_is_not_a_bit_of_this_program()
#endif

#endif
