// Compiled by glslangValidator in ctest (optics_glsl_compiles): proves that
// the shared optics headers are valid GLSL 450. One invocation per piece:
// the piece's integral, the piece composited behind itself, and the special
// functions at tauFront (so that every shared function is compiled).
#version 450
#extension GL_GOOGLE_include_directive : require

#include "optics_piece.h"

layout(local_size_x = 64) in;

struct PieceInput {
  vec4 colorFront;  // rgb, not premultiplied; w unused
  vec4 colorBack;
  float tauFront;   // per world unit
  float tauBack;
  float pieceLength;  // world units
  float unused;
};

layout(std430, binding = 0) readonly buffer Inputs { PieceInput inputs[]; };
layout(std430, binding = 1) writeonly buffer Outputs { vec4 outputs[]; };

void main() {
  uint index = gl_GlobalInvocationID.x;
  if (index >= uint(inputs.length())) return;
  PieceInput p = inputs[index];
  SegmentOptics piece = integrateLinearPiece(p.tauFront, p.tauBack, p.colorFront.rgb, p.colorBack.rgb,
                                             p.pieceLength);
  SegmentOptics twice = compositeFrontToBack(piece, piece);
  PieceWeights w = linearPieceWeights(p.tauFront, p.tauBack);
  outputs[3u * index] = vec4(piece.rgb, piece.alpha);
  outputs[3u * index + 1u] = vec4(twice.rgb, twice.transmittance);
  outputs[3u * index + 2u] = vec4(w.front, w.back, erfcxApprox(p.tauFront), dawsonApprox(p.tauBack));
}
