"""Apache Arrow IPC stream and Parquet: tables out (simulate, batch, sweep runs) and batch bodies in.

Columns go to pyarrow without a copy where they can: a contiguous float64 numpy column becomes an
Arrow array over the same memory (NaN, undefined, becomes null through a validity bitmap, as
JSON's null and CSV's empty field). Each field carries its unit in the field metadata (``unit``)
when the table has units, so a reader of the file alone knows them.

Reading a table body (an Arrow IPC stream or file, or a Parquet file) within the row limit: app.table_body.
"""

import io

import numpy as np
import pyarrow as pa
import pyarrow.ipc as ipc
import pyarrow.parquet as pq

ARROW = "application/vnd.apache.arrow.stream"
PARQUET = "application/vnd.apache.parquet"
ARROW_FILE = "application/vnd.apache.arrow.file"
ARROW_TYPES = (ARROW, ARROW_FILE)
PARQUET_TYPES = (PARQUET, "application/x-parquet")
TABLE_TYPES = ARROW_TYPES + PARQUET_TYPES
"""Content-Types of table bodies this service reads (the batch endpoint)."""
SUFFIX = {ARROW: "arrow", PARQUET: "parquet"}


def column_array(values) -> pa.Array:
    """One column as an Arrow array: float64 numpy columns without a copy (NaN -> null), lists as typed."""
    if isinstance(values, (pa.Array, pa.ChunkedArray)):
        return values
    if isinstance(values, np.ndarray):
        if values.dtype.kind == "f":
            a = np.ascontiguousarray(values, dtype=np.float64)
            nan = np.isnan(a)
            return pa.array(a, mask=nan) if nan.any() else pa.array(a)
        return pa.array(values)
    return pa.array(values)


def table_from_columns(columns: dict, units: dict | None = None, metadata: dict | None = None) -> pa.Table:
    """A pyarrow Table of equal-length columns (name -> numpy array or list), units in field metadata."""
    arrays = [column_array(v) for v in columns.values()]
    fields = [pa.field(name, a.type, metadata={"unit": units[name]} if units and units.get(name) else None)
              for name, a in zip(columns, arrays, strict=True)]
    schema = pa.schema(fields, metadata={k: str(v) for k, v in (metadata or {}).items()} or None)
    return pa.Table.from_arrays(arrays, schema=schema)


def _write_stream(sink, table: pa.Table) -> None:
    with ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)


def arrow_bytes(table: pa.Table) -> memoryview:
    """The table as one Arrow IPC stream (schema, record batches, end-of-stream marker): a view of pyarrow's
    buffer, sent as it is (no copy into a Python bytes object; ``bytes(...)`` makes one). The stream is
    measured first (a mock sink, nothing copied) and written once into a buffer of its size, not into one
    that grows by reallocation."""
    size = pa.MockOutputStream()
    _write_stream(size, table)
    buf = pa.allocate_buffer(size.size())
    _write_stream(pa.FixedSizeBufferWriter(buf), table)
    return memoryview(buf)


def parquet_bytes(table: pa.Table) -> bytes:
    """The table as one Parquet file (zstd-compressed columns, statistics kept)."""
    buf = io.BytesIO()
    pq.write_table(table, buf, compression="zstd")
    return buf.getvalue()


def table_bytes(table: pa.Table, media: str) -> bytes | memoryview:
    """Arrow stream or Parquet bytes of the table, by media type (ARROW or PARQUET), for a Response body."""
    return arrow_bytes(table) if media == ARROW else parquet_bytes(table)


class BatchStreamWriter:
    """Arrow IPC stream bytes, record batch by record batch (for tables that arrive in chunks)."""

    def __init__(self, schema: pa.Schema):
        self.buf = io.BytesIO()
        self.writer = ipc.new_stream(self.buf, schema)

    def _take(self) -> bytes:
        data = self.buf.getvalue()
        self.buf.seek(0)
        self.buf.truncate()
        return data

    def write(self, batch: pa.RecordBatch) -> bytes:
        """The bytes of the schema (first call) and this batch."""
        self.writer.write_batch(batch)
        return self._take()

    def close(self) -> bytes:
        """The end-of-stream marker (and the schema if no batch was written)."""
        self.writer.close()
        return self._take()
