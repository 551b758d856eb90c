#!/usr/bin/python3
"""Writes tests/data/preprocess/: small PNG inputs and the tensors the official
vggt.utils.load_fn.load_and_preprocess_images produces for them (its logic, with
PIL, reproduced below line for line; torch replaced by numpy). Needs Debian's
python3-pil and python3-numpy (Pillow 9.4, as the golden fixtures' machine).

    /usr/bin/python3 tools/make_preprocess_fixture.py SRC_PNG OUT_DIR
"""
import json
import struct
import sys

import numpy as np
from PIL import Image


def load_and_preprocess(paths, mode, target_size=518):
    images, shapes = [], set()
    for path in paths:
        img = Image.open(path)
        if img.mode == "RGBA":
            background = Image.new("RGBA", img.size, (255, 255, 255, 255))
            img = Image.alpha_composite(background, img)
        img = img.convert("RGB")
        width, height = img.size
        if mode == "pad":
            if width >= height:
                new_width = target_size
                new_height = round(height * (new_width / width) / 14) * 14
            else:
                new_height = target_size
                new_width = round(width * (new_height / height) / 14) * 14
        else:
            new_width = target_size
            new_height = round(height * (new_width / width) / 14) * 14
        img = img.resize((new_width, new_height), Image.Resampling.BICUBIC)
        arr = np.asarray(img, dtype=np.float32).transpose(2, 0, 1) / 255.0  # TF.ToTensor
        if mode == "crop" and new_height > target_size:
            start_y = (new_height - target_size) // 2
            arr = arr[:, start_y:start_y + target_size, :]
        if mode == "pad":
            h_padding = target_size - arr.shape[1]
            w_padding = target_size - arr.shape[2]
            if h_padding > 0 or w_padding > 0:
                pt, pl = h_padding // 2, w_padding // 2
                arr = np.pad(arr, ((0, 0), (pt, h_padding - pt), (pl, w_padding - pl)), constant_values=1.0)
        shapes.add((arr.shape[1], arr.shape[2]))
        images.append(arr)
    if len(shapes) > 1:
        mh = max(s[0] for s in shapes)
        mw = max(s[1] for s in shapes)
        padded = []
        for arr in images:
            hp, wp = mh - arr.shape[1], mw - arr.shape[2]
            pt, pl = hp // 2, wp // 2
            padded.append(np.pad(arr, ((0, 0), (pt, hp - pt), (pl, wp - pl)), constant_values=1.0))
        images = padded
    return np.stack(images).astype(np.float32)


def write_safetensors(path, tensors):
    """Stored as U8 = round(value * 255): every preprocessed value is k/255 (padding 1.0 = 255)."""
    header, offset, blobs = {}, 0, []
    for name, arr in tensors.items():
        q = np.rint(arr * 255.0)
        assert np.array_equal(q / 255.0, arr.astype(np.float64).round(7)) or np.abs(q / 255.0 - arr).max() < 1e-7
        b = np.ascontiguousarray(q, dtype=np.uint8).tobytes()
        header[name] = {"dtype": "U8", "shape": list(arr.shape), "data_offsets": [offset, offset + len(b)]}
        offset += len(b)
        blobs.append(b)
    h = json.dumps(header).encode()
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(h)))
        f.write(h)
        for b in blobs:
            f.write(b)


def main():
    src, out = sys.argv[1], sys.argv[2]
    im = Image.open(src).convert("RGB")
    im.resize((200, 150), Image.Resampling.BICUBIC).save(f"{out}/landscape_200x150.png")
    im.crop((100, 0, 420, 480)).resize((90, 130), Image.Resampling.BICUBIC).save(f"{out}/portrait_90x130.png")
    rgba = im.resize((64, 48), Image.Resampling.BICUBIC).convert("RGBA")
    a = np.asarray(rgba).copy()
    a[..., 3] = np.linspace(0, 255, 64, dtype=np.uint8)[None, :]
    Image.fromarray(a, "RGBA").save(f"{out}/alpha_64x48.png")
    paths = [f"{out}/landscape_200x150.png", f"{out}/portrait_90x130.png"]
    write_safetensors(f"{out}/expected.safetensors", {
        "crop_landscape": load_and_preprocess(paths[:1], "crop"),
        "pad_portrait": load_and_preprocess(paths[1:], "pad"),
        "crop_mixed": load_and_preprocess(paths, "crop"),
        "crop_alpha": load_and_preprocess([f"{out}/alpha_64x48.png"], "crop"),
    })


if __name__ == "__main__":
    main()
