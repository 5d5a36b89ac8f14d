"""Rebuild a complete, indexed MCAP log from a truncated one (``ride_recover``).

Every complete record of the damaged file, up to where it was cut, is copied in order: header
profile and library, schemas, channels, metadata, attachments and messages; the output then
gets a fresh summary and index, so seeking readers (``mcap`` ``make_reader``, rosbags, Foxglove)
accept it. What a killed writer leaves is a file cut short; a chunk damaged in the middle of a
file (failing its checksum) also ends the copy there, and what follows it is not recovered.
A file without a single complete message is refused: there is nothing to recover.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.writer import Writer

from tractor_ride_ros.interface.exit_status import ExitStatus
from tractor_ride_ros.log.destination import new_file
from tractor_ride_ros.log.errors import (
    LogDestinationError,
    LogError,
    LogReadError,
    LogWriteError,
)
from tractor_ride_ros.log.reader import ScanResult, scan_records
from tractor_ride_ros.log.writer import LIBRARY, PROFILE

PROGRESS_STEP = 1 << 22  # bytes read between two progress reports


@dataclass(frozen=True)
class RecoveryReport:
    """Outcome of ``recover``: messages kept in total and per topic, and where reading stopped."""

    messages_kept: int
    topics: dict[str, int]
    truncated: bool
    metadata_kept: int
    bytes_read: int
    stop_reason: str


def recover(
    damaged: str | os.PathLike[str],
    output: str | os.PathLike[str],
    *,
    overwrite: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> RecoveryReport:
    """Copy every complete record of ``damaged`` into a new, complete log at ``output``.

    ``progress(bytes_read, total_bytes)`` is called every few MiB read. The output is written
    beside its destination and moved into place once complete (``destination.new_file``):
    whatever fails, no partial output is left and an existing file stays as it was.

    Raises
    ------
    LogReadError
        ``damaged`` is missing, not an MCAP file, or holds no complete message (nothing is
        written then).
    LogExistsError, LogDestinationError
        ``output`` exists (without ``overwrite``), is ``damaged`` itself (by any name, even with
        ``overwrite``), or cannot be created.
    LogWriteError
        Writing ``output`` failed (a full disk); nothing is left at ``output``.
    """
    source, target = Path(damaged), Path(output)
    result = ScanResult(source)
    records = scan_records(source, result)
    first = next(records, None)  # checks the input before the output is created
    total = source.stat().st_size
    with new_file(target, overwrite=overwrite, inputs=[source]) as stream:
        header = result.header
        copier = _Copier(stream)
        copier.writer.start(
            profile=header.profile if header else PROFILE,
            library=header.library if header else LIBRARY,
        )
        reported = 0
        for record in [first, *records] if first is not None else []:
            copier.copy(record, result)
            if progress is not None and result.bytes_read - reported >= PROGRESS_STEP:
                reported = result.bytes_read
                progress(reported, total)
        if not any(copier.counts.values()):
            found = result.stop_reason or "the log is complete but holds no message"
            raise LogReadError(
                f"{source}: nothing to recover, no complete message in it ({found}); "
                f"{target} not written"
            )
        copier.writer.finish()
    return RecoveryReport(
        messages_kept=sum(copier.counts.values()),
        topics=copier.counts,
        truncated=not result.complete,
        metadata_kept=copier.metadata_kept,
        bytes_read=result.bytes_read,
        stop_reason=result.stop_reason,
    )


class _Copier:
    """Writes records met in a damaged file into a new file, renumbering schemas and channels."""

    def __init__(self, stream: Any) -> None:
        self.writer = Writer(stream)
        self.schema_ids: dict[int, int] = {}
        self.channel_ids: dict[int, int] = {}
        self.counts: dict[str, int] = {}
        self.metadata_kept = 0

    def copy(self, record: Any, result: ScanResult) -> None:
        if isinstance(record, Schema):
            self.schema_ids[record.id] = self.writer.register_schema(
                record.name, record.encoding, record.data
            )
        elif isinstance(record, Channel):
            self.channel_ids[record.id] = self.writer.register_channel(
                record.topic,
                record.message_encoding,
                self.schema_ids.get(record.schema_id, 0),
                dict(record.metadata),
            )
            self.counts.setdefault(record.topic, 0)
        elif isinstance(record, Message) and record.channel_id in self.channel_ids:
            self.writer.add_message(
                self.channel_ids[record.channel_id],
                record.log_time,
                record.data,
                record.publish_time,
                record.sequence,
            )
            self.counts[result.channels[record.channel_id].topic] += 1
        elif isinstance(record, Metadata):
            self.writer.add_metadata(record.name, dict(record.metadata))
            self.metadata_kept += 1
        elif isinstance(record, Attachment):
            self.writer.add_attachment(
                record.create_time, record.log_time, record.name, record.media_type, record.data
            )


def _terminal_progress(done: int, total: int) -> None:
    sys.stderr.write(f"\rride_recover: {done / 2**20:.0f} of {total / 2**20:.0f} MiB read")
    sys.stderr.flush()


def main(argv: Sequence[str] | None = None) -> int:
    """``ride_recover DAMAGED.mcap OUTPUT.mcap``: exit 0 on success, 1 if writing failed.

    Exit 2 on bad input: nothing to recover, an existing output, the input given as output.
    """
    parser = argparse.ArgumentParser(
        prog="ride_recover",
        description="Rebuild a complete, indexed MCAP log from a truncated or damaged one.",
        epilog="examples:\n"
        "  ride_recover crashed.mcap recovered.mcap\n"
        "  ride_recover crashed.mcap recovered.mcap --overwrite\n\n"
        "exit status: 0 recovered, 1 writing OUTPUT failed (nothing left there), 2 bad input\n"
        "(DAMAGED unreadable or without a complete message, OUTPUT exists or is DAMAGED)",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("damaged", help="the truncated MCAP file (left unchanged)")
    parser.add_argument("output", help="the MCAP file to create")
    parser.add_argument(
        "--overwrite",
        action="store_true",
        help="replace OUTPUT if it exists (a link is replaced itself; DAMAGED never is)",
    )
    args = parser.parse_args(argv)
    interactive = sys.stderr.isatty()
    try:
        report = recover(
            args.damaged,
            args.output,
            overwrite=args.overwrite,
            progress=_terminal_progress if interactive else None,
        )
    except (LogError, OSError) as err:
        if interactive:
            sys.stderr.write("\n")
        print(f"ride_recover: error: {err}", file=sys.stderr)
        failed_writing = isinstance(err, LogWriteError) and not isinstance(
            err, LogDestinationError
        )
        return ExitStatus.LOG_FAILED if failed_writing else ExitStatus.BAD_INPUT
    if interactive:
        sys.stderr.write("\n")
    state = (
        f"truncated at byte {report.bytes_read} ({report.stop_reason})"
        if report.truncated
        else "complete"
    )
    print(f"{args.damaged}: {state}")
    print(f"kept {report.messages_kept} messages, {report.metadata_kept} metadata records:")
    for topic, count in sorted(report.topics.items()):
        print(f"  {topic}: {count}")
    print(f"wrote {args.output}")
    return ExitStatus.OK
