"""Rebuild an indexed MCAP from what a killed run left in `<name>.mcap.partial`.

The SDK writer (btsmc/recorders/mcap/writer.py) finishes a chunk and pushes it to disk at least every
half second of wall time, so a kill -9 leaves the header, the metadata records and every flushed
chunk intact, then at most one unfinished chunk. `recover` streams the records in order
(mcap's StreamReader, which checks each chunk's CRC), stops at the first record that is cut
off or corrupt, and writes what came before it into a new file with the mcap library's writer:
schemas, channels, messages, metadata and attachments, with chunk indexes, statistics and a
summary. A `btsmc.recovered` metadata record says where it came from and where it stopped.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from btsmc.recorders.mcap.writer import PARTIAL_SUFFIX

RECOVERED_METADATA = "btsmc.recovered"


@dataclass
class Recovered:
    """The outcome of `recover`."""

    source: str
    output: str
    messages: int
    channels: int
    metadata: int
    last_log_time_ns: int | None
    stopped: str
    """why reading stopped: 'end of file' or the error at the cut-off record"""


def default_output(source: Path) -> Path:
    """`x.mcap.partial` -> `x.mcap`; anything else -> `<name>.recovered.mcap`."""
    if source.name.endswith(".mcap" + PARTIAL_SUFFIX):
        return source.with_name(source.name.removesuffix(PARTIAL_SUFFIX))
    return source.with_name(source.name.removesuffix(".mcap") + ".recovered.mcap")


def recover(source: Path, output: Path | None = None, overwrite: bool = False) -> Recovered:
    """Write the readable prefix of `source` as an indexed MCAP at `output` (default above)."""
    output = output if output is not None else default_output(source)
    if output.exists() and not overwrite:
        raise FileExistsError(f"{output} exists (pass overwrite to replace it)")
    temp = output.with_name(output.name + ".recovering")  # never the source's own name
    schema_ids: dict[int, int] = {}
    channel_ids: dict[int, int] = {}
    messages = metadata = 0
    last_time: int | None = None
    stopped = "end of file"
    with open(source, "rb") as f, open(temp, "wb") as out:
        writer = Writer(out, compression=CompressionType.ZSTD)
        writer.start(profile="", library="btsmc recover")
        reader = StreamReader(f, skip_magic=False, emit_chunks=False)
        try:
            for record in reader.records:
                if isinstance(record, Schema):
                    if record.id not in schema_ids:
                        schema_ids[record.id] = writer.register_schema(
                            record.name, record.encoding, record.data
                        )
                elif isinstance(record, Channel):
                    if record.id not in channel_ids:
                        channel_ids[record.id] = writer.register_channel(
                            record.topic,
                            record.message_encoding,
                            schema_ids.get(record.schema_id, 0),
                            record.metadata,
                        )
                elif isinstance(record, Message):
                    channel = channel_ids.get(record.channel_id)
                    if channel is None:
                        continue
                    writer.add_message(
                        channel, record.log_time, record.data, record.publish_time, record.sequence
                    )
                    messages += 1
                    last_time = record.log_time
                elif isinstance(record, Metadata):
                    writer.add_metadata(record.name, record.metadata)
                    metadata += 1
                elif isinstance(record, Attachment):
                    writer.add_attachment(
                        record.create_time,
                        record.log_time,
                        record.name,
                        record.media_type,
                        record.data,
                    )
        except Exception as exc:  # the cut-off tail: anything the reader cannot parse
            stopped = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        writer.add_metadata(
            RECOVERED_METADATA,
            {
                "source": str(source),
                "messages": str(messages),
                "last_log_time_ns": "" if last_time is None else str(last_time),
                "stopped": stopped,
            },
        )
        writer.finish()
    os.replace(temp, output)
    return Recovered(
        str(source), str(output), messages, len(channel_ids), metadata, last_time, stopped
    )
