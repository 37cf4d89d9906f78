"""ROS ``map_server`` map files: ``STEM.pgm`` (binary P5) + ``STEM.yaml``.

Writing follows ``map_saver``: free (0..25) -> 254, occupied (>= 65) -> 0, everything else
(unknown and uncertain) -> 205; image row 0 is the top of the map (largest y), i.e. the
grid flipped vertically. Reading follows ``map_server`` (``negate``, ``occupied_thresh``,
``free_thresh``, modes ``trinary`` / ``scale`` / ``raw``), so a trinary grid round-trips
to identical cells.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .grid import OccupancyGrid

PGM_FREE, PGM_OCCUPIED, PGM_UNKNOWN = 254, 0, 205
OCCUPIED_THRESH, FREE_THRESH = 0.65, 0.196


def save_map(grid: OccupancyGrid, stem_path) -> tuple[Path, Path]:
    """Write ``stem.pgm`` and ``stem.yaml``; returns both paths."""
    stem = Path(stem_path)
    if stem.suffix in (".pgm", ".yaml", ".yml"):
        stem = stem.with_suffix("")
    stem.parent.mkdir(parents=True, exist_ok=True)
    pgm, yml = stem.with_name(stem.name + ".pgm"), stem.with_name(stem.name + ".yaml")
    d = grid.data
    img = np.full(d.shape, PGM_UNKNOWN, dtype=np.uint8)
    img[(d >= 0) & (d <= 25)] = PGM_FREE
    img[d >= 65] = PGM_OCCUPIED
    img = img[::-1]
    h, w = img.shape
    header = f"P5\n# CREATOR: waiter map_saver {grid.resolution:.3f} m/pix\n{w} {h}\n255\n".encode()
    pgm.write_bytes(header + np.ascontiguousarray(img).tobytes())
    ox, oy, oyaw = grid.origin
    yml.write_text(
        f"image: {pgm.name}\n"
        f"resolution: {_num(grid.resolution)}\n"
        f"origin: [{_num(ox)}, {_num(oy)}, {_num(oyaw)}]\n"
        f"negate: 0\n"
        f"occupied_thresh: {OCCUPIED_THRESH}\n"
        f"free_thresh: {FREE_THRESH}\n"
        f"mode: trinary\n"
    )
    return pgm, yml


def _num(v: float) -> str:
    return repr(float(v))  # shortest string that parses back to the same float


def map_image_path(yaml_path) -> Path:
    """The image file a map_server YAML names (relative to the YAML's folder)."""
    yaml_path = Path(yaml_path)
    meta = _parse_flat_yaml(yaml_path.read_text(), yaml_path)
    if "image" not in meta:
        raise ValueError(f"{yaml_path}: missing key 'image'")
    image = Path(str(meta["image"]))
    return image if image.is_absolute() else yaml_path.parent / image


def load_map(yaml_path) -> OccupancyGrid:
    yaml_path = Path(yaml_path)
    meta = _parse_flat_yaml(yaml_path.read_text(), yaml_path)
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise ValueError(f"{yaml_path}: missing key '{key}'")
    img = read_pgm(map_image_path(yaml_path))
    negate = int(meta.get("negate", 0))
    occ_t = float(meta.get("occupied_thresh", OCCUPIED_THRESH))
    free_t = float(meta.get("free_thresh", FREE_THRESH))
    mode = str(meta.get("mode", "trinary"))
    v = img.astype(float)
    if mode == "raw":
        data = np.where(img > 100, -1, img).astype(np.int8)
    else:
        p = v / 255.0 if negate else (255.0 - v) / 255.0
        data = np.full(img.shape, -1, dtype=np.int8)
        if mode == "trinary":
            data[p > occ_t] = 100
            data[p < free_t] = 0
        elif mode == "scale":
            data[p > occ_t] = 100
            data[p < free_t] = 0
            mid = (p >= free_t) & (p <= occ_t)
            data[mid] = np.rint(99 * (p[mid] - free_t) / (occ_t - free_t)).astype(np.int8)
        else:
            raise ValueError(f"{yaml_path}: unknown mode '{mode}' (trinary, scale, raw)")
    origin = [float(x) for x in meta["origin"]]
    if len(origin) != 3:
        raise ValueError(f"{yaml_path}: origin must be [x, y, yaw], got {meta['origin']}")
    return OccupancyGrid(data[::-1].copy(), float(meta["resolution"]), tuple(origin))


def read_pgm(path) -> np.ndarray:
    """8-bit PGM (P5 binary or P2 ascii, comments allowed) as a uint8 (H, W) array."""
    raw = Path(path).read_bytes()
    tokens: list[bytes] = []
    i = 0
    while len(tokens) < 4:
        while i < len(raw) and raw[i : i + 1].isspace():
            i += 1
        if raw[i : i + 1] == b"#":
            while i < len(raw) and raw[i : i + 1] not in (b"\n", b"\r"):
                i += 1
            continue
        j = i
        while j < len(raw) and not raw[j : j + 1].isspace() and raw[j : j + 1] != b"#":
            j += 1
        if j == i:
            raise ValueError(f"{path}: truncated PGM header")
        tokens.append(raw[i:j])
        i = j
    magic, w, h, maxval = tokens[0], int(tokens[1]), int(tokens[2]), int(tokens[3])
    if maxval > 255:
        raise ValueError(f"{path}: 16-bit PGM not supported")
    if magic == b"P5":
        body = np.frombuffer(raw[i + 1 : i + 1 + w * h], dtype=np.uint8)
    elif magic == b"P2":
        body = np.array(raw[i:].split()[: w * h], dtype=np.int64).astype(np.uint8)
    else:
        raise ValueError(f"{path}: not a PGM file (magic {magic!r})")
    if body.size != w * h:
        raise ValueError(f"{path}: expected {w * h} pixels, found {body.size}")
    if maxval != 255:
        body = np.rint(body.astype(float) * 255.0 / maxval).astype(np.uint8)
    return body.reshape(h, w)


def _parse_flat_yaml(text: str, where) -> dict:
    """The flat ``key: value`` YAML of map files (numbers, strings, one-line lists)."""
    out: dict = {}
    for n, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        if ":" not in line:
            raise ValueError(f"{where}:{n}: expected 'key: value', got '{line}'")
        key, val = (s.strip() for s in line.split(":", 1))
        if val.startswith("[") and val.endswith("]"):
            out[key] = [_scalar(x.strip()) for x in val[1:-1].split(",") if x.strip()]
        else:
            out[key] = _scalar(val)
    return out


def _scalar(s: str):
    if len(s) >= 2 and s[0] == s[-1] and s[0] in "'\"":
        return s[1:-1]
    try:
        return int(s)
    except ValueError:
        pass
    try:
        f = float(s)
        return f if math.isfinite(f) or s.lower() in ("inf", "-inf", ".inf", "-.inf") else s
    except ValueError:
        return s
