// The transfer function as specialization constants (GLSL only): blend.frag
// reads it through transfer_eval.h's accessors from here, not from a
// buffer. GpuRenderer passes them (transferConstants) after blend.frag's
// own constants 0 and 1: constant 2 is the node count, 3 + 4 i .. 6 + 4 i
// node i's (r, g, b, tau), 3 + 4 kMaxTransferNodes + i its scalar.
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

layout(constant_id = 2) const int kTransferCount = 1;

#define CELLPROJ_TRANSFER_NODE(i)                                                  \
  layout(constant_id = 3 + 4 * i) const float kTransferR##i = 0.0;                 \
  layout(constant_id = 4 + 4 * i) const float kTransferG##i = 0.0;                 \
  layout(constant_id = 5 + 4 * i) const float kTransferB##i = 0.0;                 \
  layout(constant_id = 6 + 4 * i) const float kTransferTau##i = 0.0;               \
  layout(constant_id = 3 + 4 * kMaxTransferNodes + i) const float kTransferS##i = 0.0;
CELLPROJ_TRANSFER_NODE(0)
CELLPROJ_TRANSFER_NODE(1)
CELLPROJ_TRANSFER_NODE(2)
CELLPROJ_TRANSFER_NODE(3)
CELLPROJ_TRANSFER_NODE(4)
CELLPROJ_TRANSFER_NODE(5)
CELLPROJ_TRANSFER_NODE(6)
CELLPROJ_TRANSFER_NODE(7)
CELLPROJ_TRANSFER_NODE(8)
CELLPROJ_TRANSFER_NODE(9)
CELLPROJ_TRANSFER_NODE(10)
CELLPROJ_TRANSFER_NODE(11)
CELLPROJ_TRANSFER_NODE(12)
CELLPROJ_TRANSFER_NODE(13)
CELLPROJ_TRANSFER_NODE(14)
CELLPROJ_TRANSFER_NODE(15)
CELLPROJ_TRANSFER_NODE(16)
CELLPROJ_TRANSFER_NODE(17)
CELLPROJ_TRANSFER_NODE(18)
CELLPROJ_TRANSFER_NODE(19)
CELLPROJ_TRANSFER_NODE(20)
CELLPROJ_TRANSFER_NODE(21)
CELLPROJ_TRANSFER_NODE(22)
CELLPROJ_TRANSFER_NODE(23)
CELLPROJ_TRANSFER_NODE(24)
CELLPROJ_TRANSFER_NODE(25)
CELLPROJ_TRANSFER_NODE(26)
CELLPROJ_TRANSFER_NODE(27)
CELLPROJ_TRANSFER_NODE(28)
CELLPROJ_TRANSFER_NODE(29)
CELLPROJ_TRANSFER_NODE(30)
CELLPROJ_TRANSFER_NODE(31)
#undef CELLPROJ_TRANSFER_NODE

// Each chain's links past the node count fold away when the pipeline is
// made (a constant condition), so a chain is as long as the count.
#define CELLPROJ_TRANSFER_PICK(i, value) \
  if (i < kTransferCount && node == i) picked = value;

int transferCount() { return kTransferCount; }

// X(1) ... X(31): the nodes after the first.
#define CELLPROJ_LATER_NODES(X)                                                                            \
  X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10) X(11) X(12) X(13) X(14) X(15) X(16) X(17) X(18) X(19) \
  X(20) X(21) X(22) X(23) X(24) X(25) X(26) X(27) X(28) X(29) X(30) X(31)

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
