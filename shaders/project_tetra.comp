// Tetrahedra, the thick-vertex colour methods' overlay (include/project_tetra.h).
#version 450
#extension GL_GOOGLE_include_directive : require

#define CELLPROJ_TRANSFER_CONSTANTS
#include "project_tetra.h"
