// The transfer function as specialization constants (GLSL only): blend.frag
// reads it through transfer_eval.h's accessors from here, not from a
// buffer. GpuRenderer passes them after blend.frag's own constants 0 and 1,
// at the ids transfer_table.h names.
//
// Why: lavapipe turns every buffer read into one load per lane, and the
// pixel-exact fragment reads the table a few dozen times. With constants
// the node loops unroll to the frame's node count and a node picked per
// pixel is a short select chain (measured on the default shell, tets +
// pixel-exact: raster 455 -> 363 ms). A renderer's transfer function is
// fixed, so its pipelines are made once.
#ifndef CELLPROJ_TRANSFER_CONSTANTS_H
#define CELLPROJ_TRANSFER_CONSTANTS_H

#include "transfer_table.h"

layout(constant_id = kTransferCountConstant) const int kTransferCount = 1;

// X(1) ... X(31): the nodes after the first.
#define CELLPROJ_LATER_NODES(X)                                                                            \
  X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10) X(11) X(12) X(13) X(14) X(15) X(16) X(17) X(18) X(19) \
  X(20) X(21) X(22) X(23) X(24) X(25) X(26) X(27) X(28) X(29) X(30) X(31)

#define CELLPROJ_TRANSFER_NODE(i)                                                                   \
  layout(constant_id = kTransferNodeConstants + 4 * i) const float kTransferR##i = 0.0;             \
  layout(constant_id = kTransferNodeConstants + 4 * i + 1) const float kTransferG##i = 0.0;         \
  layout(constant_id = kTransferNodeConstants + 4 * i + 2) const float kTransferB##i = 0.0;         \
  layout(constant_id = kTransferNodeConstants + 4 * i + 3) const float kTransferTau##i = 0.0;       \
  layout(constant_id = kTransferScalarConstants + i) const float kTransferS##i = 0.0;
CELLPROJ_TRANSFER_NODE(0)
CELLPROJ_LATER_NODES(CELLPROJ_TRANSFER_NODE)
#undef CELLPROJ_TRANSFER_NODE

// Each chain's links past the node count fold away when the pipeline is
// made (a constant condition), so a chain is as long as the count.
#define CELLPROJ_TRANSFER_PICK(i, value) \
  if (i < kTransferCount && node == i) picked = value;

int transferCount() { return kTransferCount; }

float transferScalar(int node) {
  float picked = kTransferS0;
#define CELLPROJ_S(i) CELLPROJ_TRANSFER_PICK(i, kTransferS##i)
  CELLPROJ_LATER_NODES(CELLPROJ_S)
#undef CELLPROJ_S
  return picked;
}

vec4 transferNode(int node) {
  vec4 picked = vec4(kTransferR0, kTransferG0, kTransferB0, kTransferTau0);
#define CELLPROJ_N(i) CELLPROJ_TRANSFER_PICK(i, vec4(kTransferR##i, kTransferG##i, kTransferB##i, kTransferTau##i))
  CELLPROJ_LATER_NODES(CELLPROJ_N)
#undef CELLPROJ_N
  return picked;
}

#undef CELLPROJ_LATER_NODES
#undef CELLPROJ_TRANSFER_PICK

#endif  // CELLPROJ_TRANSFER_CONSTANTS_H
