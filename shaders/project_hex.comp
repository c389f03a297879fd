// Hexahedra by class, the write pass (include/project_hex.h).
#version 450
#extension GL_GOOGLE_include_directive : require

#include "project_hex.h"
