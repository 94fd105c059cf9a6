"""A minimal MCAP reader: the raw CDR payloads of chosen channels as numpy byte rows, without rosbags'
per-message Python objects.

rosbags' MCAP reader builds a ``BytesIO`` and a named tuple per message and merges channels through a
heap, which costs about 10 us a message (most of a one-hour 100 Hz log's read time). Here the file is
memory-mapped, only the top-level records are walked (chunks, their MessageIndex records, and the
summary's Channel records), and each chunk's messages are gathered with numpy at the offsets its
MessageIndex lists. Chunks may be uncompressed (rosbags' default) or compressed with ``zstd`` (rosbag2's
MCAP default; decompressed with the same zstd module rosbags uses) or ``lz4``; another compression, a
missing index or anything unexpected returns None and the caller reads the bag with rosbags. Record layout
(MCAP specification, all little endian): ``opcode u8, length u64, body``;
Channel (0x04) ``id u16, schema_id u16, topic str``; Message (0x05) ``channel_id u16, sequence u32,
log_time u64, publish_time u64, data``; Chunk (0x06) ``start u64, end u64, uncompressed_size u64,
uncompressed_crc u32, compression str, records (u64 length + bytes)``; strings are ``u32`` length + UTF-8.

MessageIndex (0x07) ``channel_id u16, records (u32 byte length, then (log_time u64, offset u64) pairs)``,
the offset counted from the start of the chunk's uncompressed records.

The messages of a channel are returned ordered by log time (stable), the order rosbags yields them in.
A test checks the payloads equal rosbags' own, message for message.
"""
from __future__ import annotations

import mmap
import struct

import numpy as np

__all__ = ["read_mcap_rows"]

MAGIC = b"\x89MCAP0\r\n"
_U16 = struct.Struct("<H").unpack_from
_U32 = struct.Struct("<I").unpack_from
_REC = struct.Struct("<BQ").unpack_from


class _Unsupported(Exception):
    pass


def _decompress(data, compression, size):
    """The chunk's records as bytes, or None for a compression this reader does not know."""
    try:
        if compression == "zstd":
            import sys

            if sys.version_info >= (3, 14):
                from compression import zstd
            else:
                from backports import zstd
            out = zstd.decompress(data)
        elif compression == "lz4":
            import lz4.frame

            out = lz4.frame.decompress(data)
        else:
            return None
    except ImportError:
        return None
    return out if len(out) == size else None


def _gather(buf, starts, L):
    """``buf[starts[i]:starts[i] + L]`` as rows (m, L), a strided copy when the starts are evenly spaced
    (messages of fixed size interleaved in a fixed pattern: the usual case), else a fancy-index gather."""
    if starts.size > 1:
        step = np.diff(starts)
        if step[0] >= L and np.all(step == step[0]):
            view = np.lib.stride_tricks.as_strided(buf[starts[0]:], shape=(starts.size, L),
                                                   strides=(int(step[0]), 1), writeable=False)
            return view.copy()
    return buf[starts[:, None] + np.arange(L)]


def _top_level(mm):
    """Top-level records: ``(chunks [(records_offset, records_len, compression, {channel: index_offset},
    uncompressed_size)], channels {id: topic})``."""
    chunks, chan = [], {}
    pos, end = 8, len(mm) - 8
    while pos + 9 <= end:
        op, length = _REC(mm, pos)
        body = pos + 9
        nxt = body + length
        if nxt > end + 8:
            raise _Unsupported
        if op == 0x06:
            n, = _U32(mm, body + 28)
            compression = bytes(mm[body + 32:body + 32 + n]).decode("utf-8")
            p = body + 32 + n
            rlen, = struct.unpack_from("<Q", mm, p)
            usize, = struct.unpack_from("<Q", mm, body + 16)
            chunks.append((p + 8, rlen, compression, {}, usize))
        elif op == 0x07:
            if not chunks:
                raise _Unsupported
            cid, = _U16(mm, body)
            chunks[-1][3][cid] = body + 2
        elif op == 0x04:
            cid, = _U16(mm, body)
            n, = _U32(mm, body + 4)
            chan[cid] = bytes(mm[body + 8:body + 8 + n]).decode("utf-8")
        elif op == 0x02:   # Footer
            break
        pos = nxt
    return chunks, chan


def read_mcap_rows(path, topics):
    """``{topic: (log_time_ns (k,) int64 sorted, [(positions (m,), rows uint8 (m, L)), ...])}``: every message
    of ``topics`` in an MCAP file, grouped by payload length ``L`` (``positions`` index the time-sorted
    order), or None when the file is not one this reader handles (then read it with rosbags)."""
    topics = set(topics)
    with open(path, "rb") as fh:
        try:
            mm = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
        except ValueError:   # empty file
            return None
    try:
        return _read(mm, topics)
    finally:
        try:
            mm.close()
        except BufferError:   # a numpy view still holds the map; it is released with the view
            pass


def _read(mm, topics):
    if mm[:8] != MAGIC:
        return None
    try:
        chunks, chan = _top_level(mm)
    except (_Unsupported, struct.error, UnicodeDecodeError):
        return None
    want = {cid: t for cid, t in chan.items() if t in topics}
    if set(want.values()) != topics:
        return None
    data = np.frombuffer(mm, dtype=np.uint8)
    acc = {t: ([], []) for t in topics}     # times, (global index, L, rows) per topic
    count = dict.fromkeys(topics, 0)
    for start, rlen, compression, index, usize in chunks:
        hits = [c for c in index if c in want]
        if not hits:
            continue
        if start + rlen > data.size:
            return None
        if compression == "":
            recs = data[start:start + rlen]
        else:
            raw = _decompress(mm[start:start + rlen], compression, usize)
            if raw is None:
                return None
            recs = np.frombuffer(raw, dtype=np.uint8)
            rlen = usize
        for cid in hits:
            topic = want[cid]
            ipos = index[cid]
            blen, = _U32(mm, ipos)
            ent = np.frombuffer(mm, dtype="<u8", count=blen // 8, offset=ipos + 4).reshape(-1, 2)
            off = ent[:, 1].astype(np.int64)
            if off.size == 0:
                continue
            if np.any(off + 31 > rlen):
                return None
            head = recs[off[:, None] + np.arange(11)]
            if np.any(head[:, 0] != 0x05) or np.any(head[:, 9:11].copy().view("<u2")[:, 0] != cid):
                return None
            size = head[:, 1:9].copy().view("<u8")[:, 0].astype(np.int64) - 22
            if np.any(size < 0) or np.any(off + 31 + size > rlen):
                return None
            times = recs[(off + 15)[:, None] + np.arange(8)].copy().view("<u8")[:, 0].astype(np.int64)
            acc[topic][0].append(times)
            base = count[topic]
            for L in np.unique(size):
                sel = np.flatnonzero(size == L)
                rows = _gather(recs, off[sel] + 31, int(L))
                acc[topic][1].append((base + sel, rows))
            count[topic] += off.size
    out = {}
    for t in topics:
        times = np.concatenate(acc[t][0]) if acc[t][0] else np.empty(0, np.int64)
        order = np.argsort(times, kind="stable")
        rank = np.empty_like(order)
        rank[order] = np.arange(order.size)
        out[t] = (times[order], [(rank[g], rows) for g, rows in acc[t][1]])
    return out
