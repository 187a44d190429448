/* scene_view.h: the scene as every kernel sees it, a private struct of
 * pointers into the device buffers (never crosses the host boundary). The
 * host build of the shared maths points it at std::vector data instead. */
#ifndef QUASAR_SCENE_VIEW_H
#define QUASAR_SCENE_VIEW_H
#include "types.h"
#include "bvh_width.h"

typedef struct {
  QG const BvhTreeNode* nodes; /* the QUASAR_BVH_WIDTH tree (bvh_width.h) */
  QG const TriVerts* tris;
  QG const TriShade* shade;
  QG const Material* mats;
  QG const Light* lights;
  QG const EmitTri* emit;
  QG const TextureInfo* tex;
  QG const float* texels;
  QG const Medium* media; /* NULL when the scene has none (no storage is allocated) */
  QC const RenderParams* p;
} SceneView;

/* The kernel argument list that fills a SceneView, the same in every camera
 * and photon kernel so the host sets them by one function (host/render). */
#define SCENE_VIEW_ARGS                                                                           \
  QC const RenderParams *params, QG const BvhTreeNode *nodes, QG const TriVerts *tris,                \
      QG const TriShade *shade, QG const Material *mats, QG const Light *lights,                  \
      QG const EmitTri *emit, QG const TextureInfo *tex, QG const float *texels, QG const Medium *media

QFN SceneView scene_view_make(QC const RenderParams* params, QG const BvhTreeNode* nodes, QG const TriVerts* tris,
                              QG const TriShade* shade, QG const Material* mats, QG const Light* lights,
                              QG const EmitTri* emit, QG const TextureInfo* tex, QG const float* texels,
                              QG const Medium* media) {
  SceneView s;
  s.nodes = nodes;
  s.tris = tris;
  s.shade = shade;
  s.mats = mats;
  s.lights = lights;
  s.emit = emit;
  s.tex = tex;
  s.texels = texels;
  s.media = media;
  s.p = params;
  return s;
}
#define SCENE_VIEW_FROM_ARGS() scene_view_make(params, nodes, tris, shade, mats, lights, emit, tex, texels, media)

#endif
