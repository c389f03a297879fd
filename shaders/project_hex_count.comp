// Hexahedra by class, the count pass (include/project_hex.h).
#version 450
#extension GL_GOOGLE_include_directive : require

#define CELLPROJ_HEX_COUNT
#include "project_hex.h"
