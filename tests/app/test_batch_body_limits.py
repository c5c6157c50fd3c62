"""Arrow and Parquet batch bodies that decompress to far more rows than GG_MAX_BATCH_ROWS are refused
from what they say they hold (the record batch headers, the Parquet footer and page headers), before
the rows are decoded: a 422 naming the limit and what was found, within a stated memory bound.

The bombs are built here: columns of zeros compress about 1,000 to 8,000 times (zstd), so a body of a
few kilobytes holds tens of millions of rows (24 bytes each once decoded, 3 float64 columns).
"""

import contextlib
import dataclasses
import struct
import tracemalloc

import numpy as np
import pyarrow as pa
import pyarrow.ipc as ipc
import pyarrow.parquet as pq
import pytest

from app.arrow_io import ARROW, ARROW_FILE, PARQUET

from .conftest import make_client

ARROW_PEAK_BOUND = 16 << 20
"""Peak bytes pyarrow may allocate for a refused bomb (bytes). The limit's rows take 2.4 MB (3 float64
columns of 100,000 rows); a bomb refused from its headers decodes nothing, one refused after its
batches passed the limit decodes at most the limit's rows plus one batch of 2,000 rows. Decoding the
bombs below whole takes 24 MB (1 M rows) to 480 MB (20 M rows)."""
PYTHON_PEAK_BOUND = 64 << 20
"""Peak bytes of Python and numpy allocations (tracemalloc) for a refused bomb of at most 2 MB
(bytes): the request and its error body, plus numpy copies of at most the limit's rows."""
BIG_BODY_PEAK_BOUND = 200 << 20
"""Both peaks together for a body just under GG_MAX_BATCH_BODY_BYTES (16 MiB): the body's bytes
(held by the test, by the server's receive buffer and as one bytes object) and at most the limit's
rows decoded (bytes)."""


@pytest.fixture(scope="module")
def client():
    with make_client() as c:
        yield c


@contextlib.contextmanager
def peak_memory():
    """Peak bytes allocated while the block runs, filled in at exit: "arrow" by pyarrow (through a proxy
    pool made the default pool, so only this block's allocations count) and "python" by Python and
    numpy (tracemalloc)."""
    previous = pa.default_memory_pool()
    pool = pa.proxy_memory_pool(previous)
    out: dict = {}
    pa.set_memory_pool(pool)
    tracemalloc.start()
    try:
        yield out
    finally:
        out["python"] = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        pa.set_memory_pool(previous)
        out["arrow"] = pool.max_memory()


def zeros_batch(rows: int, columns=("Ix", "Iy", "Iz")) -> pa.RecordBatch:
    z = np.zeros(rows)  # calloc: pages never written take no memory until read
    return pa.record_batch({name: z for name in columns})


def arrow_bomb(rows: int, batch_rows: int, file: bool = False, columns=("Ix", "Iy", "Iz"),
               compression: str = "zstd") -> bytes:
    """An Arrow IPC stream (or file) of rows zeros in batches of batch_rows, compressed."""
    batch = zeros_batch(batch_rows, columns)
    sink = pa.BufferOutputStream()
    options = ipc.IpcWriteOptions(compression=compression)
    with (ipc.new_file if file else ipc.new_stream)(sink, batch.schema, options=options) as w:
        for _ in range(rows // batch_rows):
            w.write_batch(batch)
    return sink.getvalue().to_pybytes()


def parquet_bomb(rows: int, group_rows: int) -> bytes:
    """A Parquet file of rows zeros in row groups of group_rows, zstd (dictionary and RLE encoded)."""
    table = pa.Table.from_batches([zeros_batch(group_rows)])
    sink = pa.BufferOutputStream()
    with pq.ParquetWriter(sink, table.schema, compression="zstd") as w:
        for _ in range(rows // group_rows):
            w.write_table(table, row_group_size=group_rows)
    return sink.getvalue().to_pybytes()


def post(client, body: bytes, media: str, table: bool = False):
    if table:
        return client.post("/v1/batch/stability/table", params={"altitude_km": 500, "format": "csv"}, content=body,
                           headers={"Content-Type": media})
    return client.post("/v1/batch/stability", params={"altitude_km": 500}, content=body,
                       headers={"Content-Type": media, "Accept": "application/json"})


def messages(r) -> str:
    return " | ".join(e["message"] for e in r.json()["errors"])


BOMBS = {  # name -> (builder, Content-Type, words of the message)
    "arrow stream, 20 M rows in batches of 1 M": (
        lambda: arrow_bomb(20_000_000, 1_000_000), ARROW,
        "the table has at least 1000000 rows; the limit is 100000 (GG_MAX_BATCH_ROWS)"),
    "arrow stream, one batch of 20 M rows": (
        lambda: arrow_bomb(20_000_000, 20_000_000), ARROW,
        "the table has at least 20000000 rows; the limit is 100000 (GG_MAX_BATCH_ROWS)"),
    "arrow stream, lz4, one batch of 20 M rows": (
        lambda: arrow_bomb(20_000_000, 20_000_000, compression="lz4"), ARROW,
        "the table has at least 20000000 rows; the limit is 100000 (GG_MAX_BATCH_ROWS)"),
    "arrow file, 20 M rows in batches of 1 M": (
        lambda: arrow_bomb(20_000_000, 1_000_000, file=True), ARROW_FILE,
        "the table has at least 1000000 rows; the limit is 100000 (GG_MAX_BATCH_ROWS)"),
    "arrow stream, 1 M rows in batches of 2,000": (
        lambda: arrow_bomb(1_000_000, 2_000), ARROW,
        "the table has at least 102000 rows (in its first 51 record batches); the limit is 100000 "
        "(GG_MAX_BATCH_ROWS)"),
    "parquet, 10 M rows in row groups of 1 M": (
        lambda: parquet_bomb(10_000_000, 1_000_000), PARQUET,
        "the table has 10000000 rows; the limit is 100000 (GG_MAX_BATCH_ROWS)"),
}


@pytest.mark.parametrize("table", [False, True], ids=["json-answer", "table-route"])
@pytest.mark.parametrize("case", BOMBS)
def test_a_bomb_is_refused_from_its_row_count_within_the_memory_bound(client, case, table):
    build, media, words = BOMBS[case]
    body = build()
    assert len(body) < 2 << 20  # a small body (zstd about 15 KB, lz4 about 2 MB for 20 M rows)...
    with peak_memory() as peak:
        r = post(client, body, media, table)
    # ... that would take hundreds of MB decoded is refused having allocated at most the limit's rows
    assert peak["arrow"] < ARROW_PEAK_BOUND, peak
    assert peak["python"] < PYTHON_PEAK_BOUND, peak
    assert r.status_code == 422, r.text
    assert words in messages(r)


def test_the_schema_is_checked_before_any_row_is_read(client):
    body = arrow_bomb(20_000_000, 20_000_000, columns=("Ix", "Iy", "mass"))
    with peak_memory() as peak:
        r = post(client, body, ARROW)
    assert r.status_code == 422, r.text
    assert "the table's columns must be Ix,Iy,Iz or Ix,Iy,Iz,<orbit size>" in messages(r)
    assert peak["arrow"] < ARROW_PEAK_BOUND, peak
    # a column that is not numbers is named from the schema too
    strings = pa.record_batch({"Ix": [1.0], "Iy": [2.0], "Iz": pa.array(["3"])})
    sink = pa.BufferOutputStream()
    with ipc.new_stream(sink, strings.schema) as w:
        w.write_batch(strings)
    r = post(client, sink.getvalue().to_pybytes(), ARROW)
    assert r.status_code == 422, r.text
    assert messages(r) == "column Iz must hold numbers (an integer or floating-point type), found string"


def test_a_buffer_that_decompresses_to_more_than_its_rows_need_is_refused(client):
    """A batch of 1,000 rows whose first compressed buffer says it holds 1 GiB once decompressed (the
    8-byte length before each compressed buffer): pyarrow would allocate it before decompressing."""
    body = bytearray(arrow_bomb(1_000, 1_000))
    length = struct.pack("<q", 8 * 1_000)  # each float64 column's decompressed length
    assert body.count(length) == 3
    at = body.index(length)
    body[at:at + 8] = struct.pack("<q", 1 << 30)
    with peak_memory() as peak:
        r = post(client, bytes(body), ARROW)
    assert r.status_code == 422, r.text
    assert messages(r) == ("record batch 0 of the table declares a buffer of 1073741824 bytes once decompressed; "
                           "its 1000 rows of numbers need at most 8064 bytes")
    assert peak["arrow"] < ARROW_PEAK_BOUND, peak


def test_a_16_mib_body_of_numbers_stays_within_the_bound(client):
    """Uncompressed random numbers up to the body limit: 690,000 rows, refused once past the limit."""
    rows = 690_000
    batch = pa.record_batch({n: np.random.default_rng(1).random(1_000) for n in ("Ix", "Iy", "Iz")})
    sink = pa.BufferOutputStream()
    with ipc.new_stream(sink, batch.schema) as w:
        for _ in range(rows // 1_000):
            w.write_batch(batch)
    body = sink.getvalue().to_pybytes()
    assert 15 << 20 < len(body) < 16 << 20
    with peak_memory() as peak:
        r = post(client, body, ARROW)
    assert r.status_code == 422, r.text
    assert "the table has at least 101000 rows (in its first 101 record batches); the limit is 100000" in messages(r)
    assert peak["arrow"] + peak["python"] < BIG_BODY_PEAK_BOUND, peak


def test_bodies_within_the_limit_are_answered_whole():
    """The limit's rows in many batches (an Arrow stream and file) and row groups (Parquet) give every row's
    answer, the JSON body's; one row more is refused (a client with a limit of 5,000 rows, to keep the JSON small)."""
    limit = 5_000
    x = np.random.default_rng(7).uniform(100.0, 200.0, limit)
    columns = {"Ix": x, "Iy": x + 50.0, "Iz": x + 100.0}
    table = pa.table(columns)
    sink = pa.BufferOutputStream()
    with ipc.new_stream(sink, table.schema, options=ipc.IpcWriteOptions(compression="zstd")) as w:
        w.write_table(table, max_chunksize=700)
    file = pa.BufferOutputStream()
    with ipc.new_file(file, table.schema, options=ipc.IpcWriteOptions(compression="lz4")) as w:
        w.write_table(table, max_chunksize=900)
    parquet = pa.BufferOutputStream()
    pq.write_table(table, parquet, row_group_size=1_500, compression="zstd")
    one_more = pa.table({k: np.append(v, v[:1]) for k, v in columns.items()})
    over = pa.BufferOutputStream()
    with ipc.new_stream(over, one_more.schema) as w:
        w.write_table(one_more)
    with make_client(max_batch_rows=limit) as client:
        want = client.post("/v1/batch/stability", json={"inertia_kg_m2": np.column_stack([x, x + 50.0, x + 100.0])
                                                        .tolist(), "orbit": {"altitude_km": 500}})
        assert want.status_code == 200 and want.json()["rows"] == limit
        for body, media in ((sink.getvalue().to_pybytes(), ARROW), (file.getvalue().to_pybytes(), ARROW_FILE),
                            (parquet.getvalue().to_pybytes(), PARQUET)):
            r = post(client, body, media)
            assert r.status_code == 200, r.text
            assert r.json() == want.json(), media
        r = post(client, over.getvalue().to_pybytes(), ARROW)
    assert r.status_code == 422, r.text
    assert messages(r) == "the table has at least 5001 rows; the limit is 5000 (GG_MAX_BATCH_ROWS)"


def test_a_parquet_footer_beyond_the_bound_is_refused_before_it_is_read(client):
    body = bytearray(parquet_bomb(1_000, 1_000))
    body[-8:-4] = struct.pack("<i", (1 << 20) + 1)
    r = post(client, bytes(body), PARQUET)
    assert r.status_code == 422, r.text
    assert messages(r) == ("the Parquet footer (the file's metadata) is 1048577 bytes; the limit is 1048576 bytes "
                           "(write fewer, larger row groups)")


PARQUET_WRITERS = {  # name -> pyarrow.parquet.write_table options: the page walk must read them all
    "defaults": {},
    "plain, no compression": {"use_dictionary": False, "compression": "none"},
    "data page v2, snappy": {"data_page_version": "2.0", "compression": "snappy"},
    "gzip, small pages": {"compression": "gzip", "data_page_size": 1_000},
    "lz4, no statistics": {"compression": "lz4", "write_statistics": False},
    "page index, checksums": {"write_page_index": True, "write_page_checksum": True},
}


@pytest.mark.parametrize("writer", PARQUET_WRITERS)
def test_parquet_bodies_of_every_writer_setting_pass_the_page_checks(client, writer):
    x = np.random.default_rng(5).uniform(100.0, 200.0, 3_000)
    table = pa.table({"Ix": x, "Iy": x + 50.0, "Iz": pa.array(x + 100.0).cast(pa.float32()).cast(pa.float64())})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, row_group_size=1_000, **PARQUET_WRITERS[writer])
    r = post(client, sink.getvalue().to_pybytes(), PARQUET)
    assert r.status_code == 200, r.text
    assert r.json()["rows"] == 3_000


def test_a_page_holding_more_values_than_its_row_group_claims_is_refused():
    """A footer that undercounts (10 rows) a row group whose pages hold 1 M values: the page headers are
    read before anything is decompressed, and each is held to its row group's rows."""
    from app.errors import LimitExceededError
    from app.table_body import _check_pages, parquet_footer

    body = parquet_bomb(1_000_000, 1_000_000)
    rows, groups = parquet_footer(body)
    assert rows == 1_000_000 and [g.num_rows for g in groups] == [1_000_000]
    _check_pages(body, groups, 100_000)  # the true counts pass
    with pytest.raises(LimitExceededError) as e:
        _check_pages(body, [dataclasses.replace(groups[0], num_rows=10)], 100_000)
    assert str(e.value).startswith("the table has at least ")
    assert str(e.value).endswith(" rows (in one page of row group 0, which says it has 10); the limit is 100000 "
                                 "(GG_MAX_BATCH_ROWS)")


def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        b, n = n & 0x7F, n >> 7
        out.append(b | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _i32_field(delta: int, value: int) -> bytes:
    """A Thrift compact i32 field (type 5) delta ids after the previous one."""
    return bytes([delta << 4 | 5]) + _varint((value << 1) ^ (value >> 31))


def test_a_page_declaring_more_bytes_than_its_values_need_is_refused():
    """A data page of 10 values declaring 1 GiB once decompressed (PageHeader: type, uncompressed_page_size,
    compressed_page_size, data_page_header { num_values }): refused from its header."""
    from app.errors import LimitExceededError
    from app.table_body import ColumnPages, RowGroupPages, _check_pages

    header = (_i32_field(1, 0) + _i32_field(1, 1 << 30) + _i32_field(1, 0)
              + bytes([2 << 4 | 12]) + _i32_field(1, 10) + b"\x00" + b"\x00")
    body = header + b"\x00" * 8  # the file's footer length and magic follow the pages
    groups = [RowGroupPages(10, (ColumnPages(0, len(header)),))]
    with pytest.raises(LimitExceededError) as e:
        _check_pages(body, groups, 100_000)
    assert str(e.value) == ("row group 0, column 0: a page declares 1073741824 bytes once decompressed; its 10 values "
                            "need at most 4256 bytes")
    # and a page of more values than its row group's rows
    with pytest.raises(LimitExceededError, match="in one page of row group 0, which says it has 5"):
        _check_pages(body, [RowGroupPages(5, groups[0].columns)], 100_000)


def test_a_page_header_nested_without_end_is_a_422_not_a_crash(client):
    from app.table_body import MAX_THRIFT_DEPTH

    body = bytearray(parquet_bomb(1_000, 1_000))
    chunk = pq.ParquetFile(pa.BufferReader(bytes(body))).metadata.row_group(0).column(0)
    start = chunk.dictionary_page_offset or chunk.data_page_offset
    body[start:start + chunk.total_compressed_size] = bytes([1 << 4 | 12]) * chunk.total_compressed_size
    r = post(client, bytes(body), PARQUET)  # a struct field in a struct field in ...
    assert r.status_code == 422, r.text
    assert messages(r) == ("the request body is not a Parquet file that can be read (Thrift metadata nested more "
                           f"than {MAX_THRIFT_DEPTH} deep)")


ABORT_CHECK = """
import sys
from fastapi.exceptions import RequestValidationError
from app.table_body import read_table
try:
    read_table(open(sys.argv[1], 'rb').read(), 'application/vnd.apache.parquet', 100_000)
except RequestValidationError as e:
    print(e.errors()[0]['msg'])
"""


def test_a_damaged_size_statistics_footer_is_a_422_not_an_abort(tmp_path):
    """pyarrow aborts the whole process (a C++ exception thrown through Cython) when its metadata
    accessors (RowGroupMetaData.column) meet a repetition-level histogram of the wrong size; the footer
    is therefore read without them. Run in a process of its own, so a regression cannot take pytest down."""
    import subprocess
    import sys

    x = np.random.default_rng(1).uniform(100.0, 200.0, 300)
    sink = pa.BufferOutputStream()
    pq.write_table(pa.table({"Ix": x, "Iy": x + 50.0, "Iz": x + 100.0}), sink, row_group_size=100)
    body = bytearray(sink.getvalue().to_pybytes())
    # SizeStatistics { 2: repetition_level_histogram [] (list header 0x06: 0 x i64), 3: definition_level_... }
    at = body.index(b"\x29\x06\x19\x26", len(body) - 8 - struct.unpack_from("<i", body, len(body) - 8)[0])
    body[at + 1] = 0x4C  # a histogram of 4 entries where the column has 1 level
    path = tmp_path / "damaged.parquet"
    path.write_bytes(bytes(body))
    done = subprocess.run([sys.executable, "-c", ABORT_CHECK, str(path)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.startswith("the request body is not a Parquet file that can be read"), done.stdout


def test_mutated_table_bodies_get_an_answer_or_a_422(client):
    """Bytes of valid Arrow (stream, file; zstd, lz4, none) and Parquet bodies changed at random: every
    one is answered (200) or refused with 422, never a 500 (15,000 such bodies were tried while writing
    the reader; these 200 keep it so)."""
    import random

    x = np.random.default_rng(1).uniform(100.0, 200.0, 300)
    table = pa.table({"Ix": x, "Iy": x + 50.0, "Iz": x + 100.0})
    bodies = []
    for compression in (None, "zstd", "lz4"):
        sink = pa.BufferOutputStream()
        with ipc.new_stream(sink, table.schema, options=ipc.IpcWriteOptions(compression=compression)) as w:
            w.write_table(table, max_chunksize=100)
        bodies.append((sink.getvalue().to_pybytes(), ARROW))
    sink = pa.BufferOutputStream()
    with ipc.new_file(sink, table.schema, options=ipc.IpcWriteOptions(compression="zstd")) as w:
        w.write_table(table, max_chunksize=100)
    bodies.append((sink.getvalue().to_pybytes(), ARROW_FILE))
    for options in ({}, {"use_dictionary": False, "compression": "none"}, {"data_page_version": "2.0"}):
        sink = pa.BufferOutputStream()
        pq.write_table(table, sink, row_group_size=100, **options)
        bodies.append((sink.getvalue().to_pybytes(), PARQUET))
    rng = random.Random(28)
    seen = set()
    for _ in range(200):
        body, media = rng.choice(bodies)
        b = bytearray(body)
        for _ in range(rng.randint(1, 4)):
            k = rng.randrange(len(b))
            b[k:k + rng.choice((1, 8))] = rng.randbytes(rng.choice((1, 8)))
        r = post(client, bytes(b), media)
        assert r.status_code in (200, 422), (r.status_code, r.text)
        seen.add(r.status_code)
    assert seen == {200, 422}
