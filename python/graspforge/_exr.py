"""A small reader of the OpenEXR files GraspForge writes (scan-line images, FLOAT/HALF/UINT
channels, compression NONE, ZIPS or ZIP).

Debian 12 packages no Python binding of OpenEXR (python3-imath binds only Imath) and Pillow does
not read EXR, so the few formats the exporter uses are decoded here with the standard library's
zlib. The layout follows the OpenEXR file format specification ("OpenEXR File Layout",
openexr.com): magic and version, a header of (name, type, size, value) attributes ended by a
null byte, a line offset table of uint64, then chunks of (int32 y, int32 size, data). ZIP data is
zlib-compressed after two reversible steps: the bytes are split into their even and odd halves,
then delta-coded (t[i] = t[i-1] + d[i] - 128, mod 256).
"""

import struct
import zlib

import numpy as np

_MAGIC = 20000630
_COMPRESSION = {0: "NONE", 1: "RLE", 2: "ZIPS", 3: "ZIP", 4: "PIZ", 5: "PXR24", 6: "B44",
                7: "B44A", 8: "DWAA", 9: "DWAB"}
_LINES_PER_CHUNK = {"NONE": 1, "ZIPS": 1, "ZIP": 16}
# pixel type -> (numpy dtype, bytes)
_PIXEL = {0: (np.dtype("<u4"), 4), 1: (np.dtype("<f2"), 2), 2: (np.dtype("<f4"), 4)}


class ExrError(ValueError):
    """An EXR file this reader cannot decode (names the file and what is unsupported)."""


def _cstring(data, pos, path):
    end = data.find(b"\0", pos)
    if end < 0 or end - pos > 255:
        raise ExrError(f"{path}: malformed EXR header at byte {pos}")
    return data[pos:end].decode("latin-1"), end + 1


def _channels(value, path):
    out, pos = [], 0
    while pos < len(value) and value[pos] != 0:
        name, pos = _cstring(value, pos, path)
        if pos + 16 > len(value):
            raise ExrError(f"{path}: malformed channel list")
        ptype, _linear, xs, ys = struct.unpack_from("<iB3xii", value, pos)
        pos += 16
        if ptype not in _PIXEL:
            raise ExrError(f"{path}: channel {name!r} has unknown pixel type {ptype}")
        if xs != 1 or ys != 1:
            raise ExrError(f"{path}: channel {name!r} is subsampled ({xs}x{ys}); not supported")
        out.append((name, ptype))
    return out


def _unzip(raw, expected, path):
    try:
        t = np.frombuffer(zlib.decompress(raw), dtype=np.uint8)
    except zlib.error as e:
        raise ExrError(f"{path}: corrupt ZIP chunk ({e})") from None
    if t.size != expected:
        raise ExrError(f"{path}: ZIP chunk holds {t.size} bytes, expected {expected}")
    # Undo the predictor: a running sum of (d - 128) modulo 256.
    d = t.astype(np.int64)
    d[1:] -= 128
    t = (np.cumsum(d) & 0xFF).astype(np.uint8)
    # Undo the split: the first half holds the even bytes, the second half the odd ones.
    out = np.empty_like(t)
    half = (t.size + 1) // 2
    out[0::2] = t[:half]
    out[1::2] = t[half:]
    return out.tobytes()


def read_exr(path):
    """Read every channel of a scan-line EXR file: {channel name: H x W array}."""
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 8 or struct.unpack_from("<i", data, 0)[0] != _MAGIC:
        raise ExrError(f"{path}: not an OpenEXR file")
    version = struct.unpack_from("<I", data, 4)[0]
    if version & 0x200:
        raise ExrError(f"{path}: tiled EXR images are not supported (GraspForge writes scan lines)")
    if version & 0x1000:
        raise ExrError(f"{path}: multi-part EXR files are not supported")
    pos, header = 8, {}
    while True:
        if pos >= len(data):
            raise ExrError(f"{path}: truncated EXR header")
        if data[pos] == 0:
            pos += 1
            break
        name, pos = _cstring(data, pos, path)
        typ, pos = _cstring(data, pos, path)
        (size,) = struct.unpack_from("<i", data, pos)
        pos += 4
        if size < 0 or pos + size > len(data):
            raise ExrError(f"{path}: attribute {name!r} runs past the end of the file")
        header[name] = (typ, data[pos:pos + size])
        pos += size
    for key in ("channels", "compression", "dataWindow"):
        if key not in header:
            raise ExrError(f"{path}: EXR header has no {key!r} attribute")
    channels = _channels(header["channels"][1], path)
    compression = _COMPRESSION.get(header["compression"][1][0], "unknown")
    if compression not in _LINES_PER_CHUNK:
        raise ExrError(
            f"{path}: EXR compression {compression} is not supported by graspforge's reader "
            "(NONE, ZIPS and ZIP are; GraspForge writes ZIP). Debian 12 packages no Python "
            "OpenEXR binding; convert the file with the exporter's settings or read it with "
            "OpenCV (python3-opencv, OPENCV_IO_ENABLE_OPENEXR=1)")
    xmin, ymin, xmax, ymax = struct.unpack("<iiii", header["dataWindow"][1])
    width, height = xmax - xmin + 1, ymax - ymin + 1
    if width <= 0 or height <= 0:
        raise ExrError(f"{path}: EXR has an empty data window")
    lines = _LINES_PER_CHUNK[compression]
    chunks = (height + lines - 1) // lines
    if pos + 8 * chunks > len(data):
        raise ExrError(f"{path}: truncated line offset table")
    offsets = struct.unpack_from(f"<{chunks}Q", data, pos)
    # Channels are stored in the order of the channel list (sorted by name), line by line.
    row_bytes = sum(_PIXEL[p][1] for _, p in channels) * width
    planes = {name: np.zeros((height, width), dtype=_PIXEL[p][0]) for name, p in channels}
    for off in offsets:
        if off + 8 > len(data):
            raise ExrError(f"{path}: chunk offset {off} past the end of the file")
        y, size = struct.unpack_from("<ii", data, off)
        row0 = y - ymin
        if row0 < 0 or row0 >= height or size < 0 or off + 8 + size > len(data):
            raise ExrError(f"{path}: malformed chunk at byte {off}")
        n = min(lines, height - row0)
        expected = n * row_bytes
        raw = data[off + 8:off + 8 + size]
        if compression != "NONE" and size < expected:
            raw = _unzip(raw, expected, path)
        if len(raw) != expected:
            raise ExrError(f"{path}: chunk at line {y} holds {len(raw)} bytes, expected {expected}")
        p = 0
        for r in range(n):
            for name, ptype in channels:
                dtype, nb = _PIXEL[ptype]
                planes[name][row0 + r] = np.frombuffer(raw, dtype=dtype, count=width, offset=p)
                p += nb * width
    return planes


def read_exr_channel(path, channel="Z"):
    """One channel of an EXR file as float32 H x W."""
    planes = read_exr(path)
    if channel not in planes:
        raise ExrError(f"{path}: EXR has no {channel!r} channel (it has {sorted(planes)})")
    return planes[channel].astype(np.float32, copy=False)
