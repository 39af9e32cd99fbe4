#version 460
// The lighting resolve for frames where no light has soft shadows: the PCSS blocker search is
// compiled out, since llvmpipe runs a branch's body for a group of pixels whenever it is in the
// code (measured on the demo at 640x360: lighting 68-78 ms with it, 53-57 ms without).
#define PIAZZA_NO_SOFT_SHADOWS
#include "common/lighting_resolve.glsl"
