#pragma once
// Public: the engine's version.
#define VGGT_EDGE_VERSION_MAJOR 0
#define VGGT_EDGE_VERSION_MINOR 1
#define VGGT_EDGE_VERSION_PATCH 0
#define VGGT_EDGE_VERSION_STRING "0.1.0"
