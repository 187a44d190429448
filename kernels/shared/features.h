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

#define QF_CHECKER ((QUASAR_FEATURES & FEAT_CHECKER) != 0)
#define QF_TEXTURE_IMAGE ((QUASAR_FEATURES & FEAT_TEXTURE_IMAGE) != 0)
#define QF_LOBE ((QUASAR_FEATURES & FEAT_LOBE) != 0)
#define QF_MIRROR ((QUASAR_FEATURES & FEAT_MIRROR) != 0)
#define QF_DIELECTRIC ((QUASAR_FEATURES & FEAT_DIELECTRIC) != 0)
#define QF_POINT_LIGHT ((QUASAR_FEATURES & FEAT_POINT_LIGHT) != 0)
#define QF_DIRECTIONAL_LIGHT ((QUASAR_FEATURES & FEAT_DIRECTIONAL_LIGHT) != 0)
#define QF_QS ((QUASAR_FEATURES & FEAT_QS) != 0)
#define QF_MEDIA ((QUASAR_FEATURES & FEAT_MEDIA) != 0)
#define QF_SENSORS ((QUASAR_FEATURES & FEAT_SENSORS) != 0)
#define QF_MICROFACET ((QUASAR_FEATURES & FEAT_MICROFACET) != 0)
#define QF_SPOT_LIGHT ((QUASAR_FEATURES & FEAT_SPOT_LIGHT) != 0)
#define QF_ENVIRONMENT_LIGHT ((QUASAR_FEATURES & FEAT_ENVIRONMENT_LIGHT) != 0)
#define QF_ANALYTIC ((QUASAR_FEATURES & FEAT_ANALYTIC) != 0)

#endif
