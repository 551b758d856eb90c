#version 450
// Bilinear sampling of an NHWC feature map at P points, align_corners=True convention
// (pixel centres at integer coordinates), zero or border padding.
// Reproduces: track_modules/utils.py sample_features4d → bilinear_sampler → F.grid_sample
// (padding_mode="border" for the query features; "zeros" is the grid_sample default).
//
// Point p reads frame p % frames.
// Bindings:   0 map [frames, H, W, C] fp32 (the op binds only the frames read)   1 points [P, 2] (x, y) fp32   2 out [P, C] fp32
// Push:       SamplePointsPush { uint P; uint frames; uint H; uint W; uint C; uint border; float sx; float sy; }
//             sx, sy: (size-1)/max(size-1,1), grid_sample's unnormalisation of bilinear_sampler's coordinates.
// Spec:       0 local_size_x
// Dispatch:   x = ceil(P*C / local_size_x), grid-stride loop.
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Map { float map[]; };
layout(std430, binding = 1) readonly buffer Points { vec2 points[]; };
layout(std430, binding = 2) writeonly buffer Out { float outv[]; };

layout(push_constant) uniform Push {
  uint P, frames, H, W, C, border;
  float sx, sy;
} pc;

float fetch(uint f, int yy, int xx, uint c) {
  if (xx < 0 || yy < 0 || xx >= int(pc.W) || yy >= int(pc.H)) return 0.0;
  return map[((f * pc.H + uint(yy)) * pc.W + uint(xx)) * pc.C + c];
}

void main() {
  const uint total = pc.P * pc.C;
  const uint step = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint i = gl_GlobalInvocationID.x; i < total; i += step) {
    const uint p = i / pc.C, c = i % pc.C;
    float ix = points[p].x * pc.sx, iy = points[p].y * pc.sy;
    if (pc.border != 0u) {  // grid_sample clip_coordinates
      ix = clamp(ix, 0.0, float(pc.W - 1u));
      iy = clamp(iy, 0.0, float(pc.H - 1u));
    }
    const float x0 = floor(ix), y0 = floor(iy);
    const float x1 = x0 + 1.0, y1 = y0 + 1.0;
    // grid_sample's corner weights: nw, ne, sw, se.
    const float nw = (x1 - ix) * (y1 - iy), ne = (ix - x0) * (y1 - iy);
    const float sw = (x1 - ix) * (iy - y0), se = (ix - x0) * (iy - y0);
    const uint f = p % pc.frames;
    const int xi = int(x0), yi = int(y0);
    outv[i] = fetch(f, yi, xi, c) * nw + fetch(f, yi, xi + 1, c) * ne + fetch(f, yi + 1, xi, c) * sw +
              fetch(f, yi + 1, xi + 1, c) * se;
  }
}
