// Tetrahedra, the per-pixel colour methods' front faces (include/project_tetra.h).
#version 450
#extension GL_GOOGLE_include_directive : require

#define CELLPROJ_FRONT_FACES
#include "project_tetra.h"
