"""Arrow and Parquet request bodies, read within the row limit before anything is decompressed.

A compressed table can be a decompression bomb: a zstd Arrow stream of 36-180 KB holds 50 M rows
of zeros (1.2 GB once decoded), a 2 MB Parquet file 150 M rows. So a body is read from what it says
it holds, checked before the data are decoded:

- Arrow IPC (stream, or file: the file holds a stream after its magic): message by message. The
  schema message comes first and is checked (column names and types) before any record batch is
  read. Each record batch's header (a flatbuffer, read here without pyarrow) gives its row count
  and the sizes of its buffers, each compressed buffer's first 8 bytes its decompressed size: the
  rows so far must stay within the limit, and no buffer may decompress to more than its rows of
  8-byte numbers need, before pyarrow decodes the batch. pyarrow's reader exposes neither the row
  count nor the decompressed sizes before it decodes (``Message`` has only the raw ``metadata`` and
  ``body`` buffers), so they are read from those buffers here.
- Parquet: the footer (at most MAX_PARQUET_FOOTER_BYTES; pyarrow's decoded form is about 8 times
  its size) gives the schema (checked first) and the row count of each row group (the footer's
  Thrift read here too: pyarrow's metadata accessors abort the process on some damaged footers);
  then each column chunk's page headers (Thrift, read here) give every page's value count and
  decompressed size, each bounded by the row group's rows, so no page can decompress to more than
  the rows allow; then the row groups are decoded one at a time, their rows counted again.

So the memory a body can take is that of GG_MAX_BATCH_ROWS rows of numbers (5 columns of 8 bytes,
4 MB at 100,000 rows) plus one page, whatever the body claims.
"""

import struct
from collections.abc import Callable
from dataclasses import dataclass

import pyarrow as pa
import pyarrow.ipc as ipc
import pyarrow.parquet as pq
from fastapi.exceptions import RequestValidationError

from .arrow_io import PARQUET_TYPES
from .errors import LimitExceededError

MAX_VALUE_BYTES = 8
"""The widest value a numeric column of a batch body holds (int64, float64), bytes."""
BUFFER_SLACK_BYTES = 64
"""Arrow pads each buffer to a multiple of 64 bytes at most."""
MAX_PARQUET_FOOTER_BYTES = 1 << 20
"""Largest Parquet footer read (bytes). pyarrow's decoded metadata takes about 8 times the footer's
size (a 10 MB footer of 30,000 row groups took 78 MB), so the footer is bounded before it is read;
1 MiB holds about 3,000 row groups of 5 columns, enough for GG_MAX_BATCH_ROWS rows in row groups of
a few dozen rows."""
PAGE_SLACK_BYTES = 4096
"""Room above 16 bytes a value for a Parquet page's levels and encoding headers (bytes)."""


def _invalid(message: str):
    raise RequestValidationError([{"type": "value_error", "loc": ("body",), "msg": message, "input": None,
                                   "ctx": {"error": message}}])


def _too_many(found: str, max_rows: int, where: str = ""):
    raise LimitExceededError(f"the table has {found} rows{where}; the limit is {max_rows} (GG_MAX_BATCH_ROWS)",
                             field="inertia_kg_m2")


class _Malformed(ValueError):
    """The body's own structure (flatbuffer, Thrift) does not hold together."""


# --- Arrow IPC: a record batch message's header (flatbuffers, Arrow's Message.fbs) ---------------

def _unpack(fmt: str, buf, at: int):
    if at < 0 or at + struct.calcsize(fmt) > len(buf):
        raise _Malformed(f"an offset ({at}) points outside the message header of {len(buf)} bytes")
    return struct.unpack_from(fmt, buf, at)


class _Table:
    """A flatbuffer table at pos: the position of field i, or None when the field is absent."""

    def __init__(self, buf, pos: int):
        self.buf, self.pos = buf, pos
        self.vtable = pos - _unpack("<i", buf, pos)[0]
        self.vsize = _unpack("<H", buf, self.vtable)[0]

    def field(self, i: int) -> int | None:
        at = 4 + 2 * i
        if at + 2 > self.vsize:
            return None
        off = _unpack("<H", self.buf, self.vtable + at)[0]
        return self.pos + off if off else None

    def scalar(self, i: int, fmt: str, default=0):
        at = self.field(i)
        return default if at is None else _unpack(fmt, self.buf, at)[0]

    def table(self, i: int) -> "_Table | None":
        at = self.field(i)
        return None if at is None else _Table(self.buf, at + _unpack("<I", self.buf, at)[0])

    def structs(self, i: int, fmt: str) -> list:
        at = self.field(i)
        if at is None:
            return []
        v = at + _unpack("<I", self.buf, at)[0]
        n = _unpack("<I", self.buf, v)[0]
        size = struct.calcsize(fmt)
        if n * size > len(self.buf):
            raise _Malformed(f"a vector of {n} entries does not fit in the message header of {len(self.buf)} bytes")
        return [_unpack(fmt, self.buf, v + 4 + size * k) for k in range(n)]


RECORD_BATCH = 3
"""MessageHeader union: 1 Schema, 2 DictionaryBatch, 3 RecordBatch."""


def batch_header(metadata, body) -> tuple[int, list]:
    """A record batch message's row count and its buffers' decoded sizes (bytes), from the flatbuffer
    Message { version, header_type, header, bodyLength } and RecordBatch { length, nodes, buffers,
    compression }; a compressed buffer starts with its decompressed length (int64, -1: stored as is).
    Every column (node) of a table of numbers has the batch's length."""
    md, data = memoryview(metadata), memoryview(body) if body is not None else memoryview(b"")
    message = _Table(md, _unpack("<I", md, 0)[0])
    if message.scalar(1, "<B") != RECORD_BATCH:
        raise _Malformed("a record batch message whose header is not a record batch")
    batch = message.table(2)
    if batch is None:
        raise _Malformed("a record batch message without its header")
    rows = batch.scalar(0, "<q")
    if rows < 0:
        raise _Malformed(f"a record batch of {rows} rows")
    compressed = batch.field(3) is not None
    sizes = []
    for offset, length in batch.structs(2, "<qq"):
        if offset < 0 or length < 0 or offset + length > len(data):
            raise _Malformed(f"a buffer at {offset} of {length} bytes outside the body of {len(data)} bytes")
        if compressed and length >= 8:
            decoded = _unpack("<q", data, offset)[0]
            sizes.append(length - 8 if decoded == -1 else decoded)
        else:
            sizes.append(length)
    nodes = batch.structs(1, "<qq")
    if any(length != rows or not 0 <= nulls <= rows for length, nulls in nodes):
        raise _Malformed(f"a record batch of {rows} rows with a column of another length")
    return rows, sizes


def _read_arrow(body: bytes, max_rows: int, check_schema: Callable) -> pa.Table:
    start = 8 if body[:6] == b"ARROW1" else 0  # a file: magic and padding, then the stream
    reader = ipc.MessageReader.open_stream(pa.BufferReader(pa.py_buffer(body).slice(start)))
    schema, batches, rows, count = None, [], 0, 0
    for message in reader:
        if message.type == "schema" and schema is None:
            schema = ipc.read_schema(message)
            check_schema(schema)
            continue
        if schema is None or message.type != "record batch":
            raise _Malformed(f"a {message.type} message where a {'schema' if schema is None else 'record batch'} "
                             "was expected (a table of numbers has one schema, then record batches)")
        n, sizes = batch_header(message.metadata, message.body)
        count += 1
        rows += n
        if rows > max_rows:
            _too_many(f"at least {rows}", max_rows, f" (in its first {count} record batches)" if count > 1 else "")
        bound = MAX_VALUE_BYTES * n + BUFFER_SLACK_BYTES
        big = [s for s in sizes if s > bound]
        if big:
            raise LimitExceededError(
                f"record batch {count - 1} of the table declares a buffer of {max(big)} bytes once decompressed; its "
                f"{n} rows of numbers need at most {bound} bytes", field="inertia_kg_m2")
        if n:
            batch = ipc.read_record_batch(message, schema)
            batch.validate()  # the buffers hold the rows the header gives
            batches.append(batch)
    if schema is None:
        raise _Malformed("no schema message")
    return pa.Table.from_batches(batches, schema)


# --- Parquet: the footer and page headers (Thrift compact protocol, parquet.thrift) -------------

def _varint(buf, at: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        if at >= len(buf) or shift > 63:
            raise _Malformed("Thrift metadata (the footer or a page header) runs past its end")
        b = buf[at]
        at += 1
        value |= (b & 0x7F) << shift
        shift += 7
        if b < 0x80:
            return value, at


def _zigzag(buf, at: int) -> tuple[int, int]:
    v, at = _varint(buf, at)
    return (v >> 1) ^ -(v & 1), at


MAX_THRIFT_DEPTH = 16
"""Deepest nesting of structs and lists read in Parquet's Thrift metadata (parquet.thrift nests 5 deep)."""


def _skip(buf, at: int, kind: int, depth: int = 0) -> int:
    """Past one Thrift compact value of this type."""
    if depth > MAX_THRIFT_DEPTH:
        raise _Malformed(f"Thrift metadata nested more than {MAX_THRIFT_DEPTH} deep")
    if kind in (1, 2):  # bool true / false (in a field header); in a list, one byte
        return at
    if kind == 3:
        return at + 1
    if kind in (4, 5, 6):
        return _varint(buf, at)[1]
    if kind == 7:
        return at + 8
    if kind == 8:
        n, at = _varint(buf, at)
        return at + n
    if kind in (9, 10):
        head = buf[at] if at < len(buf) else 0
        at += 1
        n, elem = head >> 4, head & 0x0F
        if n == 15:
            n, at = _varint(buf, at)
        for _ in range(n):
            at = at + 1 if elem in (1, 2) else _skip(buf, at, elem, depth + 1)
            if at > len(buf):
                break
        return at
    if kind == 11:
        n, at = _varint(buf, at)
        if n:
            types = buf[at] if at < len(buf) else 0
            at += 1
            for _ in range(n):
                at = _skip(buf, _skip(buf, at, types >> 4, depth + 1), types & 0x0F, depth + 1)
                if at > len(buf):
                    break
        return at
    if kind == 12:
        return _struct(buf, at, {}, depth + 1)[1]
    raise _Malformed(f"Thrift metadata with an unknown type {kind}")


def _struct_list(buf, at: int, wanted: dict, depth: int) -> tuple[list, int]:
    """A Thrift compact list of structs (its header at at), each read as _struct reads one."""
    head = buf[at]
    at += 1
    n = head >> 4
    if n == 15:
        n, at = _varint(buf, at)
    if n > len(buf) - at:  # every struct takes a byte at least
        raise _Malformed(f"a list of {n} structs in {len(buf) - at} bytes")
    items = []
    for _ in range(n):
        item, at = _struct(buf, at, wanted, depth)
        items.append(item)
    return items, at


def _struct(buf, at: int, wanted: dict, depth: int = 0) -> tuple[dict, int]:
    """The fields of a Thrift compact struct named in wanted (id -> name for an integer, id -> (name,
    sub-wanted) for a struct field, id -> (name, [sub-wanted]) for a list of structs), and the
    position after it."""
    if depth > MAX_THRIFT_DEPTH:
        raise _Malformed(f"Thrift metadata nested more than {MAX_THRIFT_DEPTH} deep")
    out, last = {}, 0
    while True:
        if at >= len(buf):
            raise _Malformed("Thrift metadata (the footer or a page header) runs past its end")
        head = buf[at]
        at += 1
        if head == 0:
            return out, at
        kind, delta = head & 0x0F, head >> 4
        if delta:
            fid = last + delta
        else:
            fid, at = _zigzag(buf, at)
        last = fid
        want = wanted.get(fid)
        if isinstance(want, tuple) and isinstance(want[1], list) and kind == 9 and at < len(buf) \
                and buf[at] & 0x0F == 12:
            out[want[0]], at = _struct_list(buf, at, want[1][0], depth + 1)
        elif isinstance(want, tuple) and isinstance(want[1], dict) and kind == 12:
            out[want[0]], at = _struct(buf, at, want[1], depth + 1)
        elif isinstance(want, str) and kind in (4, 5, 6):
            out[want], at = _zigzag(buf, at)
        else:
            at = _skip(buf, at, kind, depth)
        if at > len(buf):
            raise _Malformed("Thrift metadata (the footer or a page header) runs past its end")


PAGE_HEADER = {2: "uncompressed", 3: "compressed", 5: ("data", {1: "values"}), 7: ("dictionary", {1: "values"}),
               8: ("data_v2", {1: "values"})}
"""PageHeader fields read: 2 uncompressed_page_size, 3 compressed_page_size, and num_values (field 1) of
data_page_header (5), dictionary_page_header (7) and data_page_header_v2 (8)."""


FILE_META = {3: "num_rows", 4: ("row_groups", [{
    1: ("columns", [{3: ("meta", {7: "compressed", 9: "data_page", 11: "dictionary_page"})}]), 3: "num_rows"}])}
"""FileMetaData fields read: 3 num_rows, 4 row_groups: RowGroup { 1 columns: ColumnChunk { 3 meta_data:
ColumnMetaData { 7 total_compressed_size, 9 data_page_offset, 11 dictionary_page_offset } }, 3 num_rows }."""


@dataclass(frozen=True)
class ColumnPages:
    """Where a column chunk's pages lie in the file: from start, total_compressed_size bytes."""

    start: int
    total_compressed_size: int


@dataclass(frozen=True)
class RowGroupPages:
    num_rows: int
    columns: tuple


def parquet_footer(body: bytes) -> tuple[int, list[RowGroupPages]]:
    """The row counts (the file's, and each row group's) and page ranges of a Parquet file, from its
    footer (Thrift FileMetaData), read here: pyarrow's metadata accessors abort the process on some
    damaged footers (a C++ exception through Cython), its row group reader does not."""
    footer = struct.unpack_from("<i", body, len(body) - 8)[0]
    if not 0 < footer <= len(body) - 12:
        raise _Malformed(f"a footer of {footer} bytes in a file of {len(body)}")
    meta, _ = _struct(memoryview(body)[len(body) - 8 - footer:len(body) - 8], 0, FILE_META)
    groups = []
    for group in meta.get("row_groups", []):
        columns = []
        for column in group.get("columns", []):
            m = column.get("meta", {})
            start = m.get("data_page", -1)
            dictionary = m.get("dictionary_page", 0)
            if 0 < dictionary < start:
                start = dictionary
            columns.append(ColumnPages(start, m.get("compressed", -1)))
        groups.append(RowGroupPages(group.get("num_rows", -1), tuple(columns)))
    return meta.get("num_rows", -1), groups


def _check_pages(body: bytes, groups: list[RowGroupPages], max_rows: int) -> None:
    """Every page of every column chunk decompresses to no more than its row group's rows allow."""
    view = memoryview(body)
    for g, group in enumerate(groups):
        rows = group.num_rows
        for j, chunk in enumerate(group.columns):
            start = chunk.start
            end = start + chunk.total_compressed_size
            if chunk.total_compressed_size < 0:
                raise _Malformed(f"row group {g}, column {j}: a negative size")
            if start < 0 or end > len(body) - 8:
                raise _Malformed(f"row group {g}, column {j}: its pages lie outside the file")
            chunk_view = view[:end]
            at = start
            while at < end:
                page, at = _struct(chunk_view, at, PAGE_HEADER)
                values = next((page[k]["values"] for k in ("data", "dictionary", "data_v2")
                               if k in page and "values" in page[k]), 0)
                size, stored = page.get("uncompressed", -1), page.get("compressed", -1)
                if size < 0 or stored < 0 or values < 0:
                    raise _Malformed(f"row group {g}, column {j}: a page header with a negative size")
                if values > rows:
                    _too_many(f"at least {values}", max_rows, f" (in one page of row group {g}, which says it has "
                                                              f"{rows})")
                bound = 2 * MAX_VALUE_BYTES * values + PAGE_SLACK_BYTES
                if size > bound:
                    raise LimitExceededError(
                        f"row group {g}, column {j}: a page declares {size} bytes once decompressed; its {values} "
                        f"values need at most {bound} bytes", field="inertia_kg_m2")
                at += stored


def _read_parquet(body: bytes, max_rows: int, check_schema: Callable) -> pa.Table:
    if len(body) >= 12 and body[-4:] == b"PAR1":
        footer = struct.unpack_from("<i", body, len(body) - 8)[0]
        if footer > MAX_PARQUET_FOOTER_BYTES:
            raise LimitExceededError(
                f"the Parquet footer (the file's metadata) is {footer} bytes; the limit is "
                f"{MAX_PARQUET_FOOTER_BYTES} bytes (write fewer, larger row groups)", field="inertia_kg_m2")
    file = pq.ParquetFile(pa.BufferReader(body))  # reads the footer: the schema, and not a Parquet file
    check_schema(file.schema_arrow)
    num_rows, groups = parquet_footer(body)
    if num_rows < 0 or any(g.num_rows < 0 for g in groups):
        raise _Malformed("a row count missing from the metadata, or negative")
    stated = max(num_rows, sum(g.num_rows for g in groups))
    if stated > max_rows:
        _too_many(f"{stated}", max_rows)
    _check_pages(body, groups, max_rows)
    tables, rows = [], 0
    for g in range(len(groups)):
        part = file.read_row_group(g)
        rows += part.num_rows
        if rows > max_rows:  # the metadata undercounted
            _too_many(f"at least {rows}", max_rows)
        tables.append(part)
    if not tables:
        return file.schema_arrow.empty_table()
    return pa.concat_tables(tables)


def read_table(body: bytes, media: str, max_rows: int, check_schema: Callable = lambda schema: None) -> pa.Table:
    """The table in an Arrow IPC (stream or file) or Parquet body, its schema passed to check_schema before
    any row is decoded: a 422 naming the problem if the body cannot be read, and a 422 naming the limit
    (LimitExceededError) once it holds more than max_rows rows or a buffer larger than its rows need."""
    if not body:
        _invalid(f"the request body is empty; send an {'Parquet' if media in PARQUET_TYPES else 'Arrow'} table")
    try:
        if media in PARQUET_TYPES:
            return _read_parquet(body, max_rows, check_schema)
        return _read_arrow(body, max_rows, check_schema)
    except (pa.ArrowException, OSError, ValueError, TypeError, IndexError, struct.error) as e:
        kind = "a Parquet file" if media in PARQUET_TYPES else "an Arrow IPC stream or file"
        _invalid(f"the request body is not {kind} that can be read ({str(e).splitlines()[0][:200]})")
