// plastic_tables.h: what a plastic's coat precomputes on the host, as
// Mitsuba 3's plastic and roughplastic do in their constructors
// (kernels/shared/bsdf.h, "Plastic").
#ifndef QUASAR_SCENE_PLASTIC_TABLES_H
#define QUASAR_SCENE_PLASTIC_TABLES_H

#include "kernels/shared/types.h"

namespace quasar {

// Mitsuba's fresnel_diffuse_reflectance: the diffuse Fresnel reflectance Fdr
// of a smooth boundary of relative index eta, by the fit of Egan and
// Hilgeman (1973) for eta < 1 and of d'Eon and Irving (2011) for eta >= 1.
double fresnel_diffuse_reflectance_fit(double eta);

// Directional albedo of a rough dielectric boundary's reflection (GGX,
// roughness alpha, relative index eta seen from the side of wi) for wi at
// cos theta = mu: E[F(wi.m) G1(wo, m)] over the visible normals m of wi,
// wo = reflect(wi, m) (Mitsuba's eval_reflectance), by the midpoint rule on
// an n x n grid of the sampler's unit square (microfacet.h).
double rough_reflectance(double alpha, double eta, double mu, int n);

// Directional transmittance of the same boundary from wi: E[(1 - F(wi.m))
// G1(wt, m)], wt the refracted direction (Mitsuba's eval_transmittance).
double rough_transmittance(double alpha, double eta, double mu, int n);

// A rough coat: t[i] = rough_transmittance(alpha, eta, mu_i) at
// mu_i = max(1e-6, i / (RES - 1)) (roughplastic's external transmittance) and
// its internal diffuse reflectance 2 mean_i(rough_reflectance(alpha, 1/eta,
// mu_i) mu_i), both as Mitsuba's roughplastic defines them.
void rough_plastic_tables(double alpha, double eta, float t[PLASTIC_TABLE_RES], float* fdr_int);

}  // namespace quasar

#endif
