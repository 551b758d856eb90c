#version 450
// One pyramid level of the tracker's correlation lookup, fused: for every track point p
// (feature f_p, frame s_p, coordinate c_p at level 0) the (2r+1)² correlations
//   out[p, off + i*(2r+1) + j] = bilinear(corr_p)(c_p * level_scale + (i - r, j - r))   (x gets i, y gets j)
// with corr_p(y, x) = <f_p, fmap[s_p, y, x, :]> / sqrt(C) and zero padding outside the map.
// All samples of a point share one fractional offset, so the (2r+2)² integer corners under
// them are correlated once and blended; the full [H, W] correlation volume is never built.
// Reproduces: track_modules/blocks.py CorrBlock.corr_sample for one level: compute_corr_level
// then bilinear_sampler(corrs, centroid / 2**i + delta, padding_mode="zeros", align_corners=True);
// its delta grid is meshgrid(dy, dx, indexing="ij") added to (x, y), hence x varies with i.
//
// Points are track-major (p = n*S + s: the frame of point p is p % frames).
// Bindings:   0 fmap [S, H, W, C] fp32   1 feats [P, C] fp32   2 coords [P, 2] (x, y) fp32
//             3 out [P, out_stride] fp32
// Push:       CorrSamplePush { uint P; uint frames; uint H; uint W; uint C; uint radius; uint out_stride; uint out_offset;
//                              float level_scale; float inv_sqrt_c; uint fmap_first; uint frame0; uint nframes; }
//             One dispatch per chunk of frames (ops/row_chunks.h): binding 0 holds frames [frame0, frame0 +
//             nframes) from float fmap_first; points of other frames are skipped (each point is written once).
// Spec:       0 local_size_x
// Dispatch:   x = ceil(P / local_size_x), grid-stride loop; radius ≤ 5 (kMaxWindow); H, W ≥ 2 (the op
//             checks: for a size of 1 align_corners maps every coordinate to 0, a case we do not carry).
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Fmap { float fmap[]; };
layout(std430, binding = 1) readonly buffer Feats { float feats[]; };
layout(std430, binding = 2) readonly buffer Coords { vec2 coords[]; };
layout(std430, binding = 3) writeonly buffer Out { float outv[]; };

layout(push_constant) uniform Push {
  uint P, frames, H, W, C, radius, out_stride, out_offset;
  float level_scale, inv_sqrt_c;
  uint fmap_first, frame0, nframes;
} pc;

const uint kMaxWindow = 12u;  // 2r+2 corners per axis for r ≤ 5

void main() {
  const uint step = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  const uint win = 2u * pc.radius + 2u, side = 2u * pc.radius + 1u;
  float corner[kMaxWindow * kMaxWindow];
  for (uint p = gl_GlobalInvocationID.x; p < pc.P; p += step) {
    const uint frame = p % pc.frames;
    if (frame < pc.frame0 || frame >= pc.frame0 + pc.nframes) continue;
    const uint s = frame - pc.frame0;
    const float cx = coords[p].x * pc.level_scale, cy = coords[p].y * pc.level_scale;
    const float bx = floor(cx), by = floor(cy);
    const int x_first = int(bx) - int(pc.radius), y_first = int(by) - int(pc.radius);
    // corner[a * win + b]: correlation at (x_first + a, y_first + b), 0 outside the map.
    // A 1-pixel side: bilinear_sampler scales by 2 / max(size - 1, 1) and grid_sample then maps
    // every coordinate to pixel 0 (in bounds, weight 1): all corners along it read index 0.
    for (uint a = 0u; a < win; ++a) {
      const int xx = pc.W == 1u ? 0 : x_first + int(a);
      for (uint b = 0u; b < win; ++b) {
        const int yy = pc.H == 1u ? 0 : y_first + int(b);
        float acc = 0.0;
        if (xx >= 0 && yy >= 0 && xx < int(pc.W) && yy < int(pc.H)) {
          const uint m = pc.fmap_first + ((s * pc.H + uint(yy)) * pc.W + uint(xx)) * pc.C, q = p * pc.C;
          for (uint c = 0u; c < pc.C; ++c) acc += feats[q + c] * fmap[m + c];
        }
        corner[a * win + b] = acc * pc.inv_sqrt_c;
      }
    }
    const float lx = cx - bx, ly = cy - by;
    const float nw = (1.0 - lx) * (1.0 - ly), ne = lx * (1.0 - ly), sw = (1.0 - lx) * ly, se = lx * ly;
    const uint o = p * pc.out_stride + pc.out_offset;
    for (uint i = 0u; i < side; ++i)
      for (uint j = 0u; j < side; ++j)
        outv[o + i * side + j] = corner[i * win + j] * nw + corner[(i + 1u) * win + j] * ne +
                                 corner[i * win + j + 1u] * sw + corner[(i + 1u) * win + j + 1u] * se;
  }
}
