"""The codecs mtpi's writer compresses arrays with, and the allow-list a store is held to when
it is opened: an array declaring any other compressor or filter (numcodecs' pickle, say) is
refused before zarr would decode it."""

from __future__ import annotations

from numcodecs import Blosc

# rgb: one chunk per frame, fast to decode; everything else: one chunk, a little stronger.
RGB_COMPRESSOR = Blosc(cname="lz4", clevel=5, shuffle=Blosc.SHUFFLE)

ARRAY_COMPRESSOR = Blosc(cname="zstd", clevel=3, shuffle=Blosc.SHUFFLE)

COMPRESSORS = frozenset(c.codec_id for c in (RGB_COMPRESSOR, ARRAY_COMPRESSOR))  # {"blosc"}

FILTERS: frozenset[str] = frozenset()  # the writer uses none


def foreign_codec(meta: dict) -> str | None:
    """What in an array's ``.zarray`` metadata the writer never uses (``filter 'pickle'``), or
    None when its compressor and filters are all on the allow-list."""
    compressor = meta.get("compressor")
    name = compressor.get("id") if isinstance(compressor, dict) else compressor
    if name not in COMPRESSORS:
        return f"compressor {name!r}"
    filters = meta.get("filters") or []
    for f in filters if isinstance(filters, list) else [filters]:
        name = f.get("id") if isinstance(f, dict) else f
        if name not in FILTERS:
            return f"filter {name!r}"
    return None


def allowed() -> str:
    """The allow-list in words, for messages."""
    filters = ", ".join(sorted(FILTERS)) or "none"
    return f"compressor {', '.join(sorted(COMPRESSORS))}, filters {filters}"
