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

float transferScalar(int node) {
  float picked = kTransferS0;
#define CELLPROJ_S(i) CELLPROJ_TRANSFER_PICK(i, kTransferS##i)
  CELLPROJ_S(1) CELLPROJ_S(2) CELLPROJ_S(3) CELLPROJ_S(4) CELLPROJ_S(5) CELLPROJ_S(6) CELLPROJ_S(7)
  CELLPROJ_S(8) CELLPROJ_S(9) CELLPROJ_S(10) CELLPROJ_S(11) CELLPROJ_S(12) CELLPROJ_S(13) CELLPROJ_S(14)
  CELLPROJ_S(15) CELLPROJ_S(16) CELLPROJ_S(17) CELLPROJ_S(18) CELLPROJ_S(19) CELLPROJ_S(20) CELLPROJ_S(21)
  CELLPROJ_S(22) CELLPROJ_S(23) CELLPROJ_S(24) CELLPROJ_S(25) CELLPROJ_S(26) CELLPROJ_S(27) CELLPROJ_S(28)
  CELLPROJ_S(29) CELLPROJ_S(30) CELLPROJ_S(31)
#undef CELLPROJ_S
  return picked;
}

vec4 transferNode(int node) {
  vec4 picked = vec4(kTransferR0, kTransferG0, kTransferB0, kTransferTau0);
#define CELLPROJ_N(i) \
  CELLPROJ_TRANSFER_PICK(i, vec4(kTransferR##i, kTransferG##i, kTransferB##i, kTransferTau##i))
  CELLPROJ_N(1) CELLPROJ_N(2) CELLPROJ_N(3) CELLPROJ_N(4) CELLPROJ_N(5) CELLPROJ_N(6) CELLPROJ_N(7)
  CELLPROJ_N(8) CELLPROJ_N(9) CELLPROJ_N(10) CELLPROJ_N(11) CELLPROJ_N(12) CELLPROJ_N(13) CELLPROJ_N(14)
  CELLPROJ_N(15) CELLPROJ_N(16) CELLPROJ_N(17) CELLPROJ_N(18) CELLPROJ_N(19) CELLPROJ_N(20) CELLPROJ_N(21)
  CELLPROJ_N(22) CELLPROJ_N(23) CELLPROJ_N(24) CELLPROJ_N(25) CELLPROJ_N(26) CELLPROJ_N(27) CELLPROJ_N(28)
  CELLPROJ_N(29) CELLPROJ_N(30) CELLPROJ_N(31)
#undef CELLPROJ_N
  return picked;
}

#undef CELLPROJ_TRANSFER_PICK

#endif  // CELLPROJ_TRANSFER_CONSTANTS_H
