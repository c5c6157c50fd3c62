"""Fast response bodies: orjson of numpy columns, CSV, and Accept negotiation."""

import numpy as np
import orjson
from starlette.responses import Response

from .errors import NotAcceptableError

JSON = "application/json"
CSV = "text/csv"
NDJSON = "application/x-ndjson"


def _default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (set, tuple)):
        return list(obj)
    return str(obj)


FRAGMENT_MIN_SIZE = 4096
"""Numpy arrays at least this large are serialised one by one (see :func:`dumps`)."""
CSV_BLOCK_ROWS = 8192
"""Rows serialised per call in :func:`csv_bytes`."""


def _fragments(obj):
    if isinstance(obj, np.ndarray):
        if obj.size >= FRAGMENT_MIN_SIZE and obj.flags.c_contiguous:
            return orjson.Fragment(orjson.dumps(obj, option=orjson.OPT_SERIALIZE_NUMPY))
        return obj
    if isinstance(obj, dict):
        return {k: _fragments(v) for k, v in obj.items()}
    return obj


def dumps(payload) -> bytes:
    """JSON bytes; contiguous numpy arrays are serialised natively; NaN and Infinity become null.

    Large arrays are serialised one per call and spliced in as orjson fragments: the bytes are
    the same, but no single call (which holds the GIL) takes more than a few ms, so the event
    loop keeps answering while a worker serialises a 100,001-sample history.
    """
    return orjson.dumps(_fragments(payload), option=orjson.OPT_SERIALIZE_NUMPY, default=_default)


def json_response(payload, headers: dict | None = None) -> Response:
    return Response(dumps(payload), media_type=JSON, headers=headers)


def csv_bytes(columns: dict) -> bytes:
    """CSV with a header row from equal-length numeric columns; NaN becomes an empty field.

    Rows are written by orjson dumps of blocks of the (N, M) array (shortest round-trip floats),
    then the brackets are turned into line breaks.
    """
    names = list(columns)
    table = np.ascontiguousarray(np.column_stack([np.asarray(columns[k], dtype=float) for k in names]))
    header = (",".join(names) + "\n").encode()
    if table.shape[0] == 0:
        return header
    blocks = []
    for start in range(0, table.shape[0], CSV_BLOCK_ROWS):  # blocks of rows: short GIL holds (see dumps)
        body = orjson.dumps(table[start:start + CSV_BLOCK_ROWS], option=orjson.OPT_SERIALIZE_NUMPY)
        blocks.append(body[2:-2].replace(b"],[", b"\n").replace(b"null", b""))
    return header + b"\n".join(blocks) + b"\n"


def csv_response(columns: dict, filename: str, headers: dict | None = None) -> Response:
    h = {"Content-Disposition": f'attachment; filename="{filename}"', **(headers or {})}
    return Response(csv_bytes(columns), media_type="text/csv; charset=utf-8", headers=h)


def _parse_accept(header: str):
    for index, part in enumerate(header.split(",")):
        bits = [b.strip() for b in part.split(";")]
        media = bits[0].lower()
        if not media:
            continue
        q = 1.0
        for b in bits[1:]:
            if b.lower().startswith("q="):
                try:
                    q = float(b[2:])
                except ValueError:
                    q = 0.0
        yield media, q, index


def _matches(pattern: str, media: str) -> int:
    """Specificity of an Accept pattern for media (0 = no match)."""
    if pattern == media:
        return 3
    kind = media.split("/")[0]
    if pattern == f"{kind}/*":
        return 2
    if pattern == "*/*":
        return 1
    return 0


def negotiate(accept: str | None, offered=(JSON, CSV)) -> str:
    """The offered media type the client prefers (first offered on ties); JSON without Accept."""
    if not accept or not accept.strip():
        return offered[0]
    entries = list(_parse_accept(accept))
    best, best_key = None, None
    for rank, media in enumerate(offered):
        # the most specific matching Accept entry decides the quality of this media type
        matches = [(_matches(p, media), q, -i) for p, q, i in entries if _matches(p, media)]
        if not matches:
            continue
        spec, q, _ = max(matches)
        if q <= 0:
            continue
        key = (q, spec, -rank)
        if best_key is None or key > best_key:
            best, best_key = media, key
    if best is None:
        raise NotAcceptableError(
            f"the Accept header {accept!r} allows none of {', '.join(offered)}", field="Accept"
        )
    return best
