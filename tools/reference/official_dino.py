"""Time the official DINOv2-L of VGGT (PyTorch, fp32, CPU) on frames, for `vggt-edge bench embed --reference`.

The yardstick of the selection embedding's speed: the same network VGGT's Aggregator builds as its
patch embed (`dinov2_vitl14_reg`: DinoVisionTransformer vit_large, patch 14, 4 registers), with the
`aggregator.patch_embed.*` weights of a VGGT checkpoint, on S frames at RES x RES (random pixels
when no --images are given: the cost does not depend on them). It imports the official code from
--reference (a folder holding the `vggt` package, e.g. the team's ../shared/reference); nothing of
that code is part of this project. Not for tests or CI.

  /usr/bin/python3 tools/reference/official_dino.py --reference ../shared/reference \
      --weights model.safetensors --frames 17 --res 224 --threads 2 --batch 8 --json

Prints the forward's wall time (median of --repeat; construction and weight loading excluded).
Batches of --batch frames, as vggt-edge embeds them.
"""
import argparse, json, os, statistics, sys, time


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reference", required=True, help="folder holding the official `vggt` package (and st_io.py)")
    ap.add_argument("--weights", required=True, help="VGGT checkpoint (.safetensors, official tensor names)")
    ap.add_argument("--frames", type=int, default=17)
    ap.add_argument("--res", type=int, default=224)
    ap.add_argument("--batch", type=int, default=8)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    ref = os.path.abspath(a.reference)
    if not os.path.isdir(os.path.join(ref, "vggt")):
        sys.exit(f"{ref}: no official `vggt` package there")
    sys.path.insert(0, ref)
    for mod in ("einops", "huggingface_hub"):
        try:
            __import__(mod)
        except ImportError:
            sys.path.insert(1, os.path.join(ref, "shims"))
            break

    import numpy as np
    import torch
    from st_io import load_file
    from vggt.layers.attention import Attention
    from vggt.layers.vision_transformer import vit_large

    torch.set_num_threads(a.threads)
    # The arguments Aggregator.__build_patch_embed__ passes for "dinov2_vitl14_reg" (img_size 518).
    model = vit_large(img_size=518, patch_size=14, num_register_tokens=4, interpolate_antialias=True,
                      interpolate_offset=0.0, block_chunks=0, init_values=1.0).eval()
    prefix = "aggregator.patch_embed."
    tensors = load_file(a.weights)[0]
    sd = {k[len(prefix):]: torch.from_numpy(np.asarray(v, dtype=np.float32)) for k, v in tensors.items()
          if k.startswith(prefix)}
    if not sd:
        sys.exit(f"{a.weights}: no {prefix}* tensors")
    missing, _ = model.load_state_dict(sd, strict=False)
    missing = [m for m in missing if m != "mask_token"]
    if missing:
        sys.exit(f"{a.weights}: missing {len(missing)} DINOv2 tensors, e.g. {missing[:3]}")

    if not hasattr(torch.nn.functional, "scaled_dot_product_attention"):  # torch < 2: the official explicit path
        for m in model.modules():
            if isinstance(m, Attention):
                m.fused_attn = False

    rng = np.random.default_rng(0)
    images = torch.from_numpy(rng.random((a.frames, 3, a.res, a.res)).astype(np.float32))
    walls = []
    with torch.no_grad():
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            for b in range(0, a.frames, a.batch):
                model.forward_features(images[b:b + a.batch])["x_norm_clstoken"]
            walls.append(time.perf_counter() - t0)
    info = {"wall_s": statistics.median(walls), "walls_s": walls, "frames": a.frames, "res": a.res,
            "batch": a.batch, "threads": a.threads, "torch": torch.__version__,
            "ms_per_frame": statistics.median(walls) / a.frames * 1e3}
    print(json.dumps(info) if a.json else f"official DINOv2-L: {info['wall_s']:.2f} s for {a.frames} frames ({info})")


if __name__ == "__main__":
    main()
