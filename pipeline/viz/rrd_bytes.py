"""Make the bytes of a Rerun 0.41 `.rrd` file a function of what it holds.

Rerun stamps four things that vary from run to run although the content does not (measured by writing the
same recording in two processes and comparing the bytes, README "Same inputs, same bytes"):

1. every row id and chunk id is a TUID drawn from the clock, and blueprint rows carry a `log_time`;
2. each `SetStoreInfo` message carries such a TUID too;
3. the blueprint store gets a random recording id (`rec_<uuid>`), which the blueprint's messages, its
   activation command and the footer repeat;
4. the footer lists its manifests (one per store), and each manifest (an Arrow table, LZ4-compressed) its
   columns, in the order of Rust hash maps, which are seeded per process; the footer ends with an xxh32
   checksum of itself.

Ids (1) are rewritten on the chunks before the file is written (`canonical_chunks`); ids (2) to (4) are
rewritten on the written file (`canonical_file`). The view and container ids of a blueprint are fixed by
`pipeline.viz.recording.fix_blueprint_ids`. Everything here relies on the 0.41 wire format, which is
checked as it is read: a file in another layout raises `RrdFormatError` instead of being rewritten wrongly.
"""

import hashlib
import io
import struct
from collections.abc import Iterable

import pyarrow as pa
import rerun.chunk as rrc

ROW_ID_COLUMN = "rerun.controls.RowId"
CLOCK_TIMELINES = ("log_time", "log_tick")
"""Timelines of wall time and call count, which Rerun adds to blueprint rows: dropped."""
TUID_TIME_NS = 1_700_000_000 * 10**9
"""The time part of every rewritten TUID (2023-11-14, ns): a fixed instant, so ids stay valid TUIDs."""
CHUNK_ID_BASE = 1 << 48
"""Chunk ids count from here, so they never equal a row id."""
CRC_SEED = 7850921
"""Seed of the footer's xxh32 checksum (Rerun's `StreamFooter::CRC_SEED`)."""

_HEADER_BYTES = 12
_MESSAGE_HEADER = struct.Struct("<QQ")
_TRAILER_BYTES = 32  # offset u64, size u64, crc u32, "RRF2", "FOOT", version u32
_END, _SET_STORE_INFO = 0, 1
_NO_COMPRESSION, _LZ4 = 1, 2  # protobuf `Compression` values


class RrdFormatError(ValueError):
    """The file is not laid out as this module expects (another Rerun version?)."""


def tuid(counter: int) -> bytes:
    """A 16-byte TUID (big-endian time ns, then increment) at the fixed instant."""
    return TUID_TIME_NS.to_bytes(8, "big") + counter.to_bytes(8, "big")


# --- chunks -------------------------------------------------------------------------------------------------

def canonical_chunks(chunks: Iterable[rrc.Chunk]) -> list[rrc.Chunk]:
    """The chunks in logging order, with row ids and chunk ids numbered from 0, without `CLOCK_TIMELINES`.

    Logging order is the order of the original (clock-based, monotonic) row ids, so which of two static
    rows wins, and the order of rows within a chunk, are kept.
    """
    batches = [chunk.to_record_batch() for chunk in chunks]
    original = [batch.column(ROW_ID_COLUMN).to_pylist() for batch in batches]
    rank = {row_id: k for k, row_id in enumerate(sorted(r for rows in original for r in rows))}
    order = sorted(range(len(batches)), key=lambda k: min(original[k], default=b""))
    out = []
    for position, k in enumerate(order):
        batch = batches[k]
        row_type = batch.schema.field(ROW_ID_COLUMN).type
        kept = [(field, column) for field, column in zip(batch.schema, batch.columns, strict=True)
                if field.name not in CLOCK_TIMELINES]
        columns = [pa.array([tuid(rank[r]) for r in original[k]], type=row_type) if field.name == ROW_ID_COLUMN
                   else column for field, column in kept]
        metadata = dict(batch.schema.metadata)
        metadata[b"rerun:id"] = b"chunk_" + tuid(CHUNK_ID_BASE + position).hex().upper().encode()
        schema = pa.schema([field for field, _ in kept], metadata=metadata)
        rebuilt = pa.RecordBatch.from_arrays(columns, schema=schema)
        [chunk] = rrc.Chunk.from_record_batch(rebuilt)  # an identified chunk keeps the ids given
        out.append(chunk)
    return out


# --- protobuf (just enough of the wire format) --------------------------------------------------------------

def _varint(data: bytes, i: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        if i >= len(data):
            raise RrdFormatError("truncated varint")
        byte = data[i]
        i += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            return value, i


def _encode_varint(value: int) -> bytes:
    out = bytearray()
    while True:
        byte, value = value & 0x7F, value >> 7
        out.append(byte | (0x80 if value else 0))
        if not value:
            return bytes(out)


def _fields(data: bytes) -> list[tuple[int, int, int | bytes]]:
    """(field number, wire type, value) of one protobuf message, in order."""
    out, i = [], 0
    while i < len(data):
        key, i = _varint(data, i)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, i = _varint(data, i)
        elif wire == 1:
            value, i = data[i:i + 8], i + 8
        elif wire == 5:
            value, i = data[i:i + 4], i + 4
        elif wire == 2:
            size, i = _varint(data, i)
            value, i = data[i:i + size], i + size
        else:
            raise RrdFormatError(f"unsupported protobuf wire type {wire}")
        if i > len(data):
            raise RrdFormatError("truncated protobuf field")
        out.append((number, wire, value))
    return out


def _encode(fields: list[tuple[int, int, int | bytes]]) -> bytes:
    out = bytearray()
    for number, wire, value in fields:
        out += _encode_varint(number << 3 | wire)
        if wire == 0:
            out += _encode_varint(value)
        elif wire == 2:
            out += _encode_varint(len(value)) + value
        else:
            out += value
    return bytes(out)


def _replace(fields, number: int, value) -> list:
    return [(n, w, value if n == number else v) for n, w, v in fields]


def _field(fields, number: int):
    for n, _, v in fields:
        if n == number:
            return v
    return None


# --- LZ4 block format (decoding; encoding is not needed: the rewritten manifest is stored uncompressed) -----

def _extended_length(data: bytes, i: int, length: int) -> tuple[int, int]:
    """A length field of 15 continues in the following bytes, each added, until one is not 255."""
    while True:
        extra = data[i]
        i += 1
        length += extra
        if extra != 255:
            return length, i


def lz4_block_decompress(data: bytes, size: int) -> bytes:
    """Decode one LZ4 block whose decoded size is `size`."""
    out, i = bytearray(), 0
    while i < len(data):
        token = data[i]
        i += 1
        literals = token >> 4
        if literals == 15:
            literals, i = _extended_length(data, i, literals)
        out += data[i:i + literals]
        i += literals
        if i >= len(data):
            break
        offset = data[i] | data[i + 1] << 8
        i += 2
        length = token & 15
        if length == 15:
            length, i = _extended_length(data, i, length)
        length += 4
        if offset == 0 or offset > len(out):
            raise RrdFormatError("corrupt LZ4 block")
        start = len(out) - offset
        for k in range(length):  # overlapping copies repeat the pattern
            out.append(out[start + k])
    if len(out) != size:
        raise RrdFormatError(f"LZ4 block decoded to {len(out)} bytes, expected {size}")
    return bytes(out)


# --- xxh32 ----------------------------------------------------------------------------------------------------

_P1, _P2, _P3, _P4, _P5 = 2654435761, 2246822519, 3266489917, 668265263, 374761393
_M = 0xFFFFFFFF


def _rotl(x: int, r: int) -> int:
    return ((x << r) | (x >> (32 - r))) & _M


def xxh32(data: bytes, seed: int = 0) -> int:
    """The 32-bit xxHash of `data` (the footer checksum Rerun checks on read)."""
    n, i = len(data), 0
    if n >= 16:
        v = [(seed + _P1 + _P2) & _M, (seed + _P2) & _M, seed & _M, (seed - _P1) & _M]
        lanes = struct.unpack_from(f"<{(n // 16) * 4}I", data)
        for k, lane in enumerate(lanes):
            v[k % 4] = _rotl((v[k % 4] + lane * _P2) & _M, 13) * _P1 & _M
        i = (n // 16) * 16
        h = (_rotl(v[0], 1) + _rotl(v[1], 7) + _rotl(v[2], 12) + _rotl(v[3], 18)) & _M
    else:
        h = (seed + _P5) & _M
    h = (h + n) & _M
    while i + 4 <= n:
        h = _rotl((h + struct.unpack_from("<I", data, i)[0] * _P3) & _M, 17) * _P4 & _M
        i += 4
    while i < n:
        h = _rotl((h + data[i] * _P5) & _M, 11) * _P1 & _M
        i += 1
    h ^= h >> 15
    h = h * _P2 & _M
    h ^= h >> 13
    h = h * _P3 & _M
    h ^= h >> 16
    return h


# --- the file ---------------------------------------------------------------------------------------------

def _sorted_columns(table: pa.Table) -> pa.Table:
    names = sorted(table.schema.names)
    return pa.Table.from_arrays([table.column(n) for n in names],
                                schema=pa.schema([table.schema.field(n) for n in names],
                                                 metadata=table.schema.metadata))


def _canonical_manifest(manifest: bytes) -> bytes:
    """One store's manifest with its schema and table in column-name order, the table uncompressed."""
    fields = _fields(manifest)
    schema_message, data_message = _field(fields, 2), _field(fields, 4)
    if schema_message is None or data_message is None:
        raise RrdFormatError("footer manifest without schema or data")
    data_fields = _fields(data_message)  # RerunChunk: encoder_version 1, payload 2, compression 3, size 4
    payload, compression = _field(data_fields, 2), _field(data_fields, 3)
    if compression == _LZ4:
        payload = lz4_block_decompress(payload, _field(data_fields, 4))
    elif compression not in (None, _NO_COMPRESSION):
        raise RrdFormatError(f"unknown footer compression {compression}")
    table = _sorted_columns(pa.ipc.open_stream(payload).read_all())
    sink = io.BytesIO()
    with pa.ipc.new_stream(sink, table.schema) as writer:
        for batch in table.to_batches():
            writer.write_batch(batch)
    data = sink.getvalue()
    schema_fields = _fields(schema_message)
    schema = pa.ipc.read_schema(pa.py_buffer(_field(schema_fields, 1)))
    ordered = pa.schema([schema.field(n) for n in sorted(schema.names)], metadata=schema.metadata)
    schema_fields = _replace(schema_fields, 1, ordered.serialize().to_pybytes())
    data_fields = [(n, w, v) for n, w, v in data_fields if n not in (2, 3, 4)]
    data_fields = sorted(data_fields + [(2, 2, data), (3, 0, _NO_COMPRESSION), (4, 0, len(data))])
    fields = _replace(_replace(fields, 2, _encode(schema_fields)), 4, _encode(data_fields))
    return _encode(fields)


def canonical_file(data: bytes, renames: dict[str, str]) -> bytes:
    """`data` (a whole .rrd file) with fixed store-info ids, `renames` applied to store ids (each new id as
    long as the old one), and a footer with its manifests in store-id order, their columns in name order."""
    for old, new in renames.items():
        if len(old) != len(new):
            raise ValueError(f"store id {new!r} must be as long as {old!r}")
        data = data.replace(old.encode(), new.encode())
    if data[:4] != b"RRF2" or data[-8:-4] != b"FOOT":
        raise RrdFormatError("not a Rerun 0.41 .rrd file with a footer")
    out, i = bytearray(data[:_HEADER_BYTES]), _HEADER_BYTES
    footer = None
    while i < len(data) - _TRAILER_BYTES:
        kind, size = _MESSAGE_HEADER.unpack_from(data, i)
        body = data[i + 16:i + 16 + size]
        i += 16 + size
        if kind == _SET_STORE_INFO:
            fields = _fields(body)
            body = _encode(_replace(fields, 1, _encode([(1, 1, TUID_TIME_NS.to_bytes(8, "little")),
                                                        (2, 1, bytes(8))])))
        elif kind == _END:
            footer_fields = _fields(body)
            manifests = sorted(_canonical_manifest(v) for n, _, v in footer_fields if n == 1)  # by store id first
            body = _encode([(1, 2, m) for m in manifests] + [f for f in footer_fields if f[0] != 1])
            footer = (len(out) + 16, body)
        out += _MESSAGE_HEADER.pack(kind, len(body)) + body
        if kind == _END:
            break
    if footer is None or i != len(data) - _TRAILER_BYTES:
        raise RrdFormatError("the footer is not where the trailer says")
    offset, body = footer
    trailer = data[-_TRAILER_BYTES:]
    out += struct.pack("<QQI", offset, len(body), xxh32(body, CRC_SEED)) + trailer[20:]
    return bytes(out)


def store_id_like(old: str, key: str) -> str:
    """A deterministic store id derived from `key`, as long as `old`."""
    digest = hashlib.sha256(key.encode()).hexdigest() * 2
    prefix = "rec_" if old.startswith("rec_") else ""
    return (prefix + digest)[:len(old)]
