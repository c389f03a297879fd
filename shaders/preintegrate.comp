// color = preintegrated: builds the table of preintegration.h, one
// invocation per entry, each the exact closed form of transfer_eval.h (the
// same code as pixel-exact's fragments). Run once per transfer function
// (the renderer's is fixed), before the first frame that reads it.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "transfer_table.h"

layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Transfer { TransferTable table; };
layout(std430, binding = 1) writeonly buffer Preintegrated { vec4 axesOut; vec4 entries[]; };

layout(push_constant) uniform Push { vec4 range; } push;  // PreintegrationAxes

int transferCount() { return table.count.x; }
vec4 transferNode(int node) { return table.nodes[node]; }
float transferScalar(int node) { return table.scalars[node / 4][node % 4]; }
#include "transfer_eval.h"
vec4 preintegratedEntry(int index) { return vec4(0.0); }  // the lookup's accessor; the builder does not read
#include "preintegration.h"

void main() {
  int index = int(gl_GlobalInvocationID.x);
  if (index == 0) axesOut = push.range;
  if (index >= kPreintegratedEntries) return;
  PreintegrationAxes axes;
  axes.range = push.range;
  entries[index] = preintegrateEntry(axes, index);
}
