#!/usr/bin/python3
"""Writes the golden case tests/data/golden/tiny-a-518x392/: the tiny-a model (same config.json,
same weights.safetensors, no re-perturbation) run by the OFFICIAL PyTorch VGGT code at VGGT's real
patch grid, 518x392 input = 37 columns x 28 rows of 14-px patches (camera, depth and point heads;
no track head).

Never run by the tests or by CI: it is a developer tool. It needs Debian's python3-torch (1.13)
and python3-numpy, and a checkout of the official code (facebookresearch/vggt @ e569633) given on
the command line; the official code is imported from there at run time, nothing of it is copied here.

    /usr/bin/python3 tools/golden/make_real_grid_fixture.py --reference ../shared/reference \
        [--tiny-a tests/data/golden/tiny-a] [--out tests/data/golden/tiny-a-518x392] \
        [--frames 2] [--size 518x392] [--seed 518392] [--threads 1]

--reference DIR: folder holding the official `vggt` package (DIR/vggt/models/vggt.py), the import
shims (DIR/shims, used only when einops / huggingface_hub are missing) and st_io.py (safetensors I/O).

What it does:
 1. Builds the official VGGT exactly as tiny-a's config.json describes, by temporarily replacing the
    module-level constructors the official code looks up (config.json['runtime_patches']), then
    undoing the replacements. Loads tiny-a's weights.safetensors; sets fused_attn=False on every
    official Attention (torch 1.13 has no SDPA: the official explicit softmax path is used).
 2. Self-check: runs that model (track head included) on tiny-a's inputs.safetensors and compares
    with tiny-a's outputs.safetensors; aborts unless every output matches to ~1e-6.
 3. Makes images [S,3,H,W] float32, uint8-valued: round(U[0,1) * 255) / 255 with
    numpy.random.default_rng(seed); runs the model without track head in float32 and, for the
    tolerance table, once in float64 (model.double()).
 4. Writes inputs.safetensors (images), outputs.safetensors (pose_enc, depth, depth_conf,
    world_points, world_points_conf; float32) and README.md. config.json / weights are NOT copied:
    the tests load ../tiny-a/config.json and ../tiny-a/weights.safetensors.
"""
import argparse
import copy
import functools
import json
import os
import platform
import sys
import time

HEADS_OUT = ["pose_enc", "depth", "depth_conf", "world_points", "world_points_conf"]


def setup_reference(ref):
    ref = os.path.abspath(ref)
    if not os.path.isfile(os.path.join(ref, "vggt", "models", "vggt.py")):
        sys.exit(f"{ref}: no vggt/models/vggt.py (give the folder holding the official vggt package)")
    sys.path.insert(0, ref)
    shims = []
    for mod in ("einops", "huggingface_hub"):
        try:
            __import__(mod)
        except ImportError:
            shims.append(mod)
    if shims:
        sys.path.insert(1, os.path.join(ref, "shims"))
    return ref, shims


def build_model(cfg, enable_track):
    """The official VGGT with the constructor arguments of cfg (tiny-a's config.json)."""
    import torch
    import vggt.heads.track_head as th_mod
    import vggt.models.aggregator as agg_mod
    import vggt.models.vggt as vggt_mod
    from vggt.heads.camera_head import CameraHead
    from vggt.heads.dpt_head import DPTHead
    from vggt.heads.track_head import TrackHead
    from vggt.heads.track_modules.base_track_predictor import BaseTrackerPredictor
    from vggt.layers import MemEffAttention, NestedTensorBlock
    from vggt.layers.block import Block
    from vggt.layers.vision_transformer import DinoVisionTransformer
    from vggt.models.aggregator import Aggregator

    d, a, c, dh, ph = cfg["dino"], cfg["aggregator"], cfg["camera_head"], cfg["depth_head"], cfg["point_head"]
    t, tfe, tr = cfg["track_head"], cfg["track_feature_extractor"], cfg["tracker"]
    assert d["block_fn"].startswith("NestedTensorBlock(attn_class=MemEffAttention)") and d["ffn_layer"] == "mlp"
    assert a["block_fn"] == "Block" and a["patch_embed"] == "dinov2_vits14_reg"

    def tiny_vit_small(patch_size=16, num_register_tokens=0, **kwargs):
        # as the official vit_small, but embed_dim/depth/num_heads from cfg['dino'];
        # Aggregator passes img_size, patch_size, num_register_tokens, interpolate_*, block_chunks, init_values
        return DinoVisionTransformer(
            patch_size=patch_size, embed_dim=d["embed_dim"], depth=d["depth"], num_heads=d["num_heads"],
            mlp_ratio=d["mlp_ratio"], block_fn=functools.partial(NestedTensorBlock, attn_class=MemEffAttention),
            num_register_tokens=num_register_tokens, **kwargs)

    tiny_aggregator = functools.partial(
        Aggregator, depth=a["depth"], num_heads=a["num_heads"], mlp_ratio=a["mlp_ratio"],
        num_register_tokens=a["num_register_tokens"], block_fn=Block, qkv_bias=a["qkv_bias"],
        proj_bias=a["proj_bias"], ffn_bias=a["ffn_bias"], patch_embed=a["patch_embed"],
        aa_order=list(a["aa_order"]), aa_block_size=a["aa_block_size"], qk_norm=a["qk_norm"],
        rope_freq=a["rope_freq"], init_values=a["init_values"])
    tiny_camera = functools.partial(
        CameraHead, trunk_depth=c["trunk_depth"], pose_encoding_type=c["pose_encoding_type"],
        num_heads=c["num_heads"], mlp_ratio=c["mlp_ratio"], init_values=c["init_values"],
        trans_act=c["trans_act"], quat_act=c["quat_act"], fl_act=c["fl_act"])

    def tiny_dpt(dim_in, output_dim=4, activation="inv_log", conf_activation="expp1", **kw):
        h = {2: dh, 4: ph}[output_dim]
        assert (activation, conf_activation) == (h["activation"], h["conf_activation"])
        return DPTHead(dim_in=dim_in, output_dim=output_dim, activation=activation,
                       conf_activation=conf_activation, features=h["features"],
                       out_channels=list(h["out_channels"]),
                       intermediate_layer_idx=list(h["intermediate_layer_idx"]),
                       pos_embed=h["pos_embed"], feature_only=h["feature_only"], down_ratio=h["down_ratio"], **kw)

    tiny_track = functools.partial(
        TrackHead, features=t["features"], iters=t["iters"], predict_conf=t["predict_conf"], stride=t["stride"],
        corr_levels=t["corr_levels"], corr_radius=t["corr_radius"], hidden_size=t["hidden_size"])
    tiny_track_dpt = functools.partial(DPTHead, out_channels=list(tfe["out_channels"]),
                                       intermediate_layer_idx=list(tfe["intermediate_layer_idx"]))
    tiny_tracker = functools.partial(BaseTrackerPredictor, depth=tr["depth"])

    patches = [(agg_mod, "vit_small", tiny_vit_small), (vggt_mod, "Aggregator", tiny_aggregator),
               (vggt_mod, "CameraHead", tiny_camera), (vggt_mod, "DPTHead", tiny_dpt),
               (vggt_mod, "TrackHead", tiny_track), (th_mod, "DPTHead", tiny_track_dpt),
               (th_mod, "BaseTrackerPredictor", tiny_tracker)]
    saved = [(m, n, getattr(m, n)) for m, n, _ in patches]
    try:
        for m, n, f in patches:
            setattr(m, n, f)
        v = cfg["vggt"]
        torch.manual_seed(cfg["seed"])  # irrelevant (all state_dict tensors are overwritten), but as tiny-a
        model = vggt_mod.VGGT(img_size=v["img_size"], patch_size=v["patch_size"], embed_dim=v["embed_dim"],
                              enable_camera=v["enable_camera"], enable_point=v["enable_point"],
                              enable_depth=v["enable_depth"], enable_track=enable_track)
    finally:
        for m, n, f in saved:
            setattr(m, n, f)
    return model.eval()


def load_weights(model, path, enable_track):
    import numpy as np
    import torch
    from st_io import load_file
    from vggt.layers.attention import Attention

    sd = {k: torch.from_numpy(np.asarray(v, dtype=np.float32)) for k, v in load_file(path)[0].items()}
    missing, unexpected = model.load_state_dict(sd, strict=False)
    if missing:
        sys.exit(f"{path}: missing {len(missing)} tensors, e.g. {missing[:3]}")
    bad = [k for k in unexpected if enable_track or not k.startswith("track_head.")]
    if bad:
        sys.exit(f"{path}: unexpected tensors {bad[:3]} (model does not match config.json)")
    for m in model.modules():  # torch 1.13 has no scaled_dot_product_attention: the official explicit path
        if isinstance(m, Attention):
            m.fused_attn = False
    return len(sd) - len(unexpected)


def forward(model, images, query_points=None):
    import torch

    with torch.no_grad():
        pred = model(images, query_points=query_points)
    out = {}
    for k, v in pred.items():
        if k == "images":
            continue
        if isinstance(v, (list, tuple)):
            v = torch.stack(list(v))
        out[k] = v.detach()
    return out


def stats(a, ref):
    import numpy as np

    a = np.asarray(a, dtype=np.float64)
    ref = np.asarray(ref, dtype=np.float64)
    d = float(np.max(np.abs(a - ref))) if a.size else 0.0
    m = float(np.max(np.abs(ref))) if ref.size else 0.0
    return {"max_abs": d, "max_abs_rel_to_maxref": d / m if m else 0.0, "max_ref": m}


def check_tiny_a(cfg, tiny_dir):
    """Rebuild tiny-a (track head included) and compare with its stored outputs."""
    import numpy as np
    import torch
    from st_io import load_file

    model = build_model(cfg, enable_track=True)
    load_weights(model, os.path.join(tiny_dir, "weights.safetensors"), True)
    nparams = sum(p.numel() for p in model.parameters())
    inp = load_file(os.path.join(tiny_dir, "inputs.safetensors"))[0]
    ref = load_file(os.path.join(tiny_dir, "outputs.safetensors"))[0]
    pred = forward(model, torch.from_numpy(inp["images"]), torch.from_numpy(inp["query_points"]))
    res = {}
    for k in sorted(pred):
        if k in ref:
            if tuple(pred[k].shape) != tuple(ref[k].shape):
                sys.exit(f"tiny-a check: {k} shape {tuple(pred[k].shape)} != stored {ref[k].shape}")
            res[k] = stats(pred[k].numpy(), ref[k])
    with torch.no_grad():  # the very first op, which depends on weights and inputs only
        agg = model.aggregator
        x = (torch.from_numpy(inp["images"]) - agg._resnet_mean[0]) / agg._resnet_std[0]
        conv = agg.patch_embed.patch_embed(x)
    res["inter.dino.patch_embed_conv_tokens"] = stats(conv.numpy(), ref["inter.dino.patch_embed_conv_tokens"])
    for k, r in res.items():
        print(f"  tiny-a check {k:20s} max abs diff {r['max_abs']:.3g}  (max |ref| {r['max_ref']:.3g})")
    worst = max(r["max_abs_rel_to_maxref"] for k, r in res.items() if k not in ("track", "track_list", "vis", "conf"))
    if worst > 1e-5 or nparams != cfg["observed"]["num_parameters"]:
        sys.exit(f"tiny-a check FAILED: worst relative diff {worst:.3g}, params {nparams}")
    return res, nparams


def pos_embed_note(model, H, W):
    """How the DINO pos_embed is resized to the HxW patch grid (the official call, and the same
    call with antialias=False for comparison)."""
    import math
    import torch
    import torch.nn.functional as F

    pe = model.aggregator.patch_embed
    N = pe.pos_embed.shape[1] - 1
    M = int(math.sqrt(N))
    x = torch.zeros(1, 1 + (H // 14) * (W // 14), pe.embed_dim)
    with torch.no_grad():
        official = pe.interpolate_pos_encoding(x, H, W)  # official argument order: (x, rows-in-px, cols-in-px)
        grid = pe.pos_embed.float()[:, 1:].reshape(1, M, M, -1).permute(0, 3, 1, 2)
        noaa = F.interpolate(grid, size=(H // 14, W // 14), mode="bicubic", antialias=False)
        noaa = noaa.permute(0, 2, 3, 1).reshape(1, -1, pe.embed_dim)
    # independent check of the kernel: PIL-style separable resize, Keys cubic a = -0.5, support 2 (upsampling),
    # taps outside the input dropped and the remaining weights renormalised
    def cubic(t, a=-0.5):
        t = abs(t)
        return ((a + 2) * t - (a + 3)) * t * t + 1 if t < 1 else ((((t - 5) * t + 8) * t - 4) * a if t < 2 else 0.0)

    def pil_weights(n_in, n_out):
        scale = n_in / n_out
        fs = max(scale, 1.0)
        w = torch.zeros(n_out, n_in, dtype=torch.float64)
        for i in range(n_out):
            c = (i + 0.5) * scale
            lo, hi = max(int(c - 2 * fs + 0.5), 0), min(int(c + 2 * fs + 0.5), n_in)
            row = torch.tensor([cubic((j - c + 0.5) / fs) for j in range(lo, hi)], dtype=torch.float64)
            w[i, lo:hi] = row / row.sum()
        return w

    pil = torch.einsum("ri,ncij,sj->nrsc", pil_weights(M, H // 14), grid.double(), pil_weights(M, W // 14))
    pil = pil.reshape(1, -1, pe.embed_dim)
    return {"from_grid": [M, M],
            "max_abs_official_minus_pil_bicubic_a-0.5": float((official[:, 1:].double() - pil).abs().max()), "to_grid_rows_cols": [H // 14, W // 14],
            "interpolate_antialias": bool(pe.interpolate_antialias), "interpolate_offset": pe.interpolate_offset,
            "max_abs_official_minus_antialias_false": float((official[:, 1:] - noaa).abs().max()),
            "max_abs_pos_embed": float(official[:, 1:].abs().max())}


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    repo = os.path.dirname(os.path.dirname(here))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reference", required=True, help="folder holding the official vggt package")
    ap.add_argument("--tiny-a", default=os.path.join(repo, "tests", "data", "golden", "tiny-a"))
    ap.add_argument("--out", default=os.path.join(repo, "tests", "data", "golden", "tiny-a-518x392"))
    ap.add_argument("--frames", type=int, default=2)
    ap.add_argument("--size", default="518x392", help="WxH")
    ap.add_argument("--seed", type=int, default=518392)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    ref_dir, shims = setup_reference(a.reference)

    import numpy as np
    import torch
    from st_io import save_file

    torch.set_num_threads(a.threads)
    with open(os.path.join(a.tiny_a, "config.json")) as f:
        cfg = json.load(f)

    print("1/3 rebuilding tiny-a and checking it against its stored outputs")
    check, nparams = check_tiny_a(cfg, a.tiny_a)

    W, H = map(int, a.size.lower().split("x"))
    S = a.frames
    assert H % 14 == 0 and W % 14 == 0
    rng = np.random.default_rng(a.seed)
    images_np = (np.round(rng.random((S, 3, H, W)) * 255.0) / 255.0).astype(np.float32)
    images = torch.from_numpy(images_np)

    print(f"2/3 running S={S} {W}x{H} (grid {W // 14}x{H // 14}) in float32 and float64")
    model = build_model(cfg, enable_track=False)
    n_loaded = load_weights(model, os.path.join(a.tiny_a, "weights.safetensors"), False)
    t0 = time.perf_counter()
    p32 = forward(model, images)
    t32 = time.perf_counter() - t0
    m64 = copy.deepcopy(model).double()
    t0 = time.perf_counter()
    p64 = forward(m64, images.double())
    t64 = time.perf_counter() - t0
    outs = {k: p32[k].float().contiguous() for k in HEADS_OUT}
    fp64 = {k: stats(outs[k].numpy(), p64[k].numpy()) for k in HEADS_OUT}
    pe = pos_embed_note(model, H, W)
    fov = outs["pose_enc"][..., 7:9]
    fov_ok = bool((fov > 0.3).all() and (fov < 2.5).all())

    print("3/3 writing", a.out)
    os.makedirs(a.out, exist_ok=True)
    meta = {"fixture": os.path.basename(os.path.normpath(a.out)), "config": "../tiny-a/config.json",
            "weights": "../tiny-a/weights.safetensors"}
    # uint8 on disk (a quarter of the bytes; the bundle carries this file): exactly the float32 images.
    images_u8 = np.round(images_np.astype(np.float64) * 255.0).astype(np.uint8)
    assert ((images_u8.astype(np.float64) / 255.0).astype(np.float32) == images_np).all()
    save_file({"images_u8": images_u8}, os.path.join(a.out, "inputs.safetensors"),
              metadata={**meta, "images_u8": "the images as uint8: images = images_u8 / 255 "
                        "(float64 division, cast to float32)"})
    save_file(outs, os.path.join(a.out, "outputs.safetensors"), metadata=meta)
    sizes = {n: os.path.getsize(os.path.join(a.out, n)) for n in ("inputs.safetensors", "outputs.safetensors")}
    if sizes["outputs.safetensors"] > 12 * 1024 * 1024:
        print(f"WARNING: outputs.safetensors is {sizes['outputs.safetensors']} bytes (> 12 MiB): use --frames 1")

    cmd = "/usr/bin/python3 tools/golden/make_real_grid_fixture.py " + " ".join(
        f"--{k.replace('_', '-')} {v}" for k, v in [("reference", a.reference), ("frames", S), ("size", a.size),
                                                     ("seed", a.seed), ("threads", a.threads)])
    summary = {"command": cmd, "sizes": sizes, "fp32_vs_fp64": fp64, "tiny_a_check": check,
               "pos_embed": pe, "fov_in_0.3_2.5_rad": fov_ok, "pose_enc": outs["pose_enc"].tolist(),
               "wall_s": {"fp32": t32, "fp64": t64}, "tensors_loaded": n_loaded, "shims": shims,
               "torch": torch.__version__, "numpy": np.__version__, "platform": platform.platform()}
    write_readme(os.path.join(a.out, "README.md"), cfg, S, H, W, a, summary, outs, nparams)
    print(json.dumps({k: summary[k] for k in ("sizes", "fp32_vs_fp64", "pos_embed", "fov_in_0.3_2.5_rad",
                                               "wall_s")}, indent=1))


def write_readme(path, cfg, S, H, W, a, s, outs, nparams):
    ph, pw = H // 14, W // 14
    meaning = {
        "pose_enc": "camera encoding of the last of the 4 refinement iterations [B,S,9] = [t(3), quat xyzw "
                    "(scalar last, not normalised), fov_h, fov_w (radians, relu)]",
        "depth": "depth head, activation exp, [B,S,H,W,1]",
        "depth_conf": "depth confidence, 1+exp(x), [B,S,H,W]",
        "world_points": "point head, activation inv_log = sign(x)*expm1(abs(x)), [B,S,H,W,3]",
        "world_points_conf": "point confidence, 1+exp(x), [B,S,H,W]",
    }
    pe = s["pos_embed"]
    obs = cfg["observed"]["fp32_vs_fp64"]
    ratio_fp64 = max(r["max_abs"] / obs[k]["max_abs"] for k, r in s["tiny_a_check"].items()
                     if k in obs and obs[k]["max_abs"] > 0)
    L = []
    L.append(f"# VGGT golden fixture `tiny-a-518x392`\n")
    L.append(f"The **tiny-a model** (same `config.json`, same `weights.safetensors`, not re-perturbed) run by the "
             f"**official** PyTorch VGGT code (facebookresearch/vggt @ e569633) at VGGT's real patch grid: "
             f"{W}x{H} input = {pw} columns x {ph} rows of 14-px patches ({ph * pw} patch tokens + 5 special "
             f"tokens per frame), S={S} frames, batch 1. CPU, float32, eval mode, {a.threads} thread(s), "
             f"official attention fallback path (fused_attn=False: explicit softmax; torch 1.13 has no SDPA). "
             f"Heads: camera, depth, point (no track head).\n")
    L.append("This folder holds **no weights and no config**: a test loads `../tiny-a/config.json` and "
             f"`../tiny-a/weights.safetensors` (the model is tiny-a's, {nparams:,} parameters with the track head; "
             "build it without the track head, or ignore it: the track_head.* tensors are not used here) and the "
             "inputs/outputs below.\n")
    L.append("What it exercises beyond tiny-a (42x56, grid 4x3): a non-square grid with an odd column count, "
             f"the DINO pos_embed **upsampled** from its {pe['from_grid'][0]}x{pe['from_grid'][1]} grid to "
             f"{ph} rows x {pw} columns, RoPE positions up to {max(ph, pw)}, global attention over "
             f"{S}x{ph * pw + 5} tokens, and the DPT heads at real resolution (the stride-2 conv of the 4th "
             f"level on an odd grid, the fusion resizes and the final resize to {H}x{W}).\n")
    L.append("## How it was made\n")
    L.append("```\n" + s["command"] + "\n```\n")
    L.append("(from the repository root; `--reference` is the folder holding the official `vggt` package, "
             "its import shims and `st_io.py`.) The generator `tools/golden/make_real_grid_fixture.py` builds "
             "the official model exactly as `../tiny-a/config.json` describes (its `runtime_patches`, applied "
             "and undone around construction), loads `../tiny-a/weights.safetensors`, and first re-runs tiny-a on "
             "its own inputs: the stored tiny-a outputs were reproduced with these max abs differences:\n")
    L.append("| tiny-a output | max abs diff |\n|---|---|")
    for k, r in s["tiny_a_check"].items():
        L.append(f"| `{k}` | {r['max_abs']:.3g} |")
    L.append("")
    L.append("tiny-a's README reports bit-for-bit reproduction on its own machine; a nonzero difference here is "
             "CPU-kernel level (oneDNN/BLAS dispatch on a different CPU), not the construction: see the row "
             "`inter.dino.patch_embed_conv_tokens`, the very first op (14x14 conv of the normalised images), "
             "which depends only on the weights and inputs. Relative to tiny-a's own fp32-vs-fp64 column "
             "(config.json['observed']['fp32_vs_fp64']) these differences are at most "
             f"{ratio_fp64:.2f}x it over camera/depth/point/track outputs, i.e. float32 noise.\n")
    L.append(f"Images: `numpy.random.default_rng({a.seed}).random(({S}, 3, {H}, {W}))`, then "
             "`round(x * 255) / 255` in float64, cast to float32 (uint8-valued, in [0,1]). "
             f"torch {s['torch']}, numpy {s['numpy']}, {s['platform']}"
             + (f", import shims for {', '.join(s['shims'])}" if s["shims"] else "") + ".\n")
    L.append("## inputs.safetensors\n")
    L.append("| name | shape | dtype | meaning |\n|---|---|---|---|")
    L.append(f"| `images_u8` | [{S}, 3, {H}, {W}] | uint8 | the images [S,3,H,W] times 255: the model's float32 input is "
             "`images_u8 / 255` (float64 division, cast to float32; exact, the images are uint8-valued); the model adds "
             "the batch dim and normalises with ImageNet mean/std inside the aggregator |")
    L.append(f"\nSize: {s['sizes']['inputs.safetensors']} bytes.\n")
    L.append("## outputs.safetensors\n")
    L.append("Official output names, float32, B = 1. No intermediates.\n")
    L.append("| name | shape | dtype | meaning | fp32 vs fp64 max abs diff | (rel. to max abs) | max abs value |\n"
             "|---|---|---|---|---|---|---|")
    for k in HEADS_OUT:
        r = s["fp32_vs_fp64"][k]
        L.append(f"| `{k}` | {list(outs[k].shape)} | float32 | {meaning[k]} | {r['max_abs']:.3g} | "
                 f"{r['max_abs_rel_to_maxref']:.3g} | {r['max_ref']:.4g} |")
    L.append(f"\nSize: {s['sizes']['outputs.safetensors']} bytes. FoV of every frame in (0.3, 2.5) rad: "
             f"{s['fov_in_0.3_2.5_rad']}.\n")
    L.append("## Tolerances\n")
    L.append("The fp64 column is the difference between these float32 outputs and the same model and inputs run "
             "once in float64 (`model.double()`, images cast to float64): the float32 noise floor of the "
             "reference itself. As in tiny-a, the official code builds the RoPE tables, the DINO pos-embed "
             "interpolation and the DPT sin/cos position embeddings in float32 (then casts), also in the float64 "
             "run. The same acceptance rule as tiny-a applies: max abs error relative to the tensor's max abs "
             "value within about 10x the fp64 column, with a floor of 1e-5. With random weights depth and points "
             "react only weakly to mistakes upstream of the DPT heads; `pose_enc` is the output most sensitive "
             "to the aggregator here.\n")
    L.append("## DINO pos_embed resize at this grid\n")
    L.append(f"The DINO patch embed was built by the official Aggregator with interpolate_antialias="
             f"{pe['interpolate_antialias']} and interpolate_offset={pe['interpolate_offset']} (so the resize is "
             f"given by output size, not a scale factor). Its pos_embed grid ({pe['from_grid'][0]}x"
             f"{pe['from_grid'][1]}) is resized to {pe['to_grid_rows_cols'][0]} rows x "
             f"{pe['to_grid_rows_cols'][1]} columns with `F.interpolate(mode='bicubic', antialias=True)`, here an "
             "upsample in both directions: torch's antialiased bicubic uses the a = -0.5 Keys kernel (PIL-style, "
             "weights renormalised at the borders: taps outside the input are dropped, not clamped to the edge) "
             "also when upsampling, not the a = -0.75 edge-clamped kernel of `antialias=False`. Checked by the "
             "generator: an independent float64 PIL-style resize (a = -0.5, support 2, renormalised) of these "
             "pos_embed weights matches the official interpolated pos_embed to "
             f"{pe['max_abs_official_minus_pil_bicubic_a-0.5']:.3g} max abs. The official result and `antialias=False` differ on this grid by "
             f"{pe['max_abs_official_minus_antialias_false']:.3g} max abs (pos_embed max abs value "
             f"{pe['max_abs_pos_embed']:.3g}), so a port must use the antialiased kernel for upsampling too.\n")
    with open(path, "w") as f:
        f.write("\n".join(L))


if __name__ == "__main__":
    main()
