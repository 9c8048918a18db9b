#!/usr/bin/env python3
"""Checks a pa-graph recording with the official `mcap` reader.

Usage: check_mcap.py FILE [--expect-topic T ...]

Needs `pip install mcap zstandard` (zstandard reads the zstd chunks pa-graph writes).

Checks the recording contract (graph/src/record/mod.rs):
- the file opens, has a summary, and its chunk and data CRCs are valid;
- a `pa-graph` metadata record with `diagram`, `rate_hz` (> 0) and `duration_s` (>= 0);
- every channel: topic `/...`, message encoding `json`, a schema of encoding `jsonschema`
  whose JSON describes an object with a required `value` of type number, boolean or array;
- every message is exactly {"value": V}, V of the schema's type (arrays of finite numbers of
  the schema's length), log time == publish time, a whole tick: round(k * 1e9 / rate_hz);
- log times strictly increase on each channel and never decrease in file order;
- the summary's message counts match the messages read;
- every --expect-topic has at least one message.

Prints one summary line and exits 0, or lists the problems and exits 1 (2 if the mcap
package is missing or the file cannot be opened at all).
"""

import argparse
import json
import math
import sys

try:
    from mcap.reader import NonSeekingReader, SeekingReader
except ImportError:
    print("check_mcap: the `mcap` package is missing: pip install mcap zstandard", file=sys.stderr)
    sys.exit(2)

MAX_LISTED = 20


class Problems:
    """Collects problems, keeping the first few of each kind readable."""

    def __init__(self):
        self.items = []
        self.count = 0

    def add(self, text):
        self.count += 1
        if len(self.items) < MAX_LISTED:
            self.items.append(text)


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def value_spec(schema, topic, problems):
    """The expected value kind of a channel from its schema: ('number'|'boolean'|'array', n)."""
    if schema is None:
        problems.add(f"{topic}: no schema")
        return None
    if schema.encoding != "jsonschema":
        problems.add(f"{topic}: schema encoding {schema.encoding!r}, not 'jsonschema'")
        return None
    try:
        doc = json.loads(schema.data)
    except ValueError as e:
        problems.add(f"{topic}: schema {schema.name!r} is not JSON: {e}")
        return None
    value = doc.get("properties", {}).get("value") if isinstance(doc, dict) else None
    if doc.get("type") != "object" or not isinstance(value, dict) or "value" not in doc.get("required", []):
        problems.add(f"{topic}: schema {schema.name!r} does not describe an object with a required 'value'")
        return None
    kind = value.get("type")
    if kind not in ("number", "boolean", "array"):
        problems.add(f"{topic}: schema value type {kind!r} is not number, boolean or array")
        return None
    if kind == "array" and value.get("items", {}).get("type") != "number":
        problems.add(f"{topic}: schema array items are not numbers")
        return None
    return kind, value.get("minItems"), value.get("maxItems")


def check_value(data, spec, where, problems):
    try:
        msg = json.loads(data)
    except ValueError as e:
        problems.add(f"{where}: message is not JSON: {e}")
        return
    if not isinstance(msg, dict) or list(msg.keys()) != ["value"]:
        problems.add(f"{where}: message {data[:80]!r} is not exactly {{\"value\": V}}")
        return
    if spec is None:
        return
    kind, lo, hi = spec
    v = msg["value"]
    if kind == "number" and not is_number(v):
        problems.add(f"{where}: value {v!r} is not a finite number")
    elif kind == "boolean" and not isinstance(v, bool):
        problems.add(f"{where}: value {v!r} is not a boolean")
    elif kind == "array":
        if not isinstance(v, list) or not all(is_number(x) for x in v):
            problems.add(f"{where}: value {str(v)[:80]} is not an array of finite numbers")
        elif (lo is not None and len(v) < lo) or (hi is not None and len(v) > hi):
            problems.add(f"{where}: array of {len(v)} numbers, schema says {lo}..{hi}")


def read_meta(reader, problems):
    meta = [m for m in reader.iter_metadata() if m.name == "pa-graph"]
    if not meta:
        problems.add("no 'pa-graph' metadata record (diagram, rate_hz, duration_s)")
        return None, None
    fields = meta[0].metadata
    diagram = fields.get("diagram")
    if diagram is None:
        problems.add("metadata has no 'diagram'")
    rate = None
    for key, ok in (("rate_hz", lambda x: x > 0), ("duration_s", lambda x: x >= 0)):
        try:
            x = float(fields[key])
            if not (math.isfinite(x) and ok(x)):
                raise ValueError(fields[key])
            if key == "rate_hz":
                rate = x
        except (KeyError, ValueError) as e:
            problems.add(f"metadata {key!r} missing or invalid: {e}")
    return diagram, rate


def check(path, expect_topics):
    problems = Problems()
    try:
        with open(path, "rb") as f:
            reader = SeekingReader(f, validate_crcs=True)
            reader.get_header()
            summary = reader.get_summary()
            diagram, rate = read_meta(reader, problems)
    except Exception as e:  # any failure to parse is fatal
        print(f"check_mcap: FAIL {path}: cannot open: {type(e).__name__}: {e}", file=sys.stderr)
        sys.exit(2)
    if summary is None:
        problems.add("no summary section")
        channels, schemas = {}, {}
    else:
        channels, schemas = summary.channels, summary.schemas

    specs = {}
    # the added Foxglove 3D channels (/tf, /scene, /robot_description): Foxglove's own schemas,
    # no `port_type`; every other channel must keep the `{"value": V}` contract
    derived = set()
    for cid, ch in sorted(channels.items()):
        schema = schemas.get(ch.schema_id)
        name = schema.name if schema is not None else ""
        if "port_type" not in ch.metadata and (name.startswith("foxglove.") or name == "std_msgs/String"):
            derived.add(cid)
        if not ch.topic.startswith("/"):
            problems.add(f"channel {cid}: topic {ch.topic!r} does not start with '/'")
        if ch.message_encoding != "json":
            problems.add(f"{ch.topic}: message encoding {ch.message_encoding!r}, not 'json'")
        if cid not in derived:
            specs[cid] = value_spec(schemas.get(ch.schema_id), ch.topic, problems)

    counts = {}
    last_time = {}
    file_time = -1
    first = last = None
    try:
        with open(path, "rb") as f:
            for _schema, ch, msg in NonSeekingReader(f, validate_crcs=True).iter_messages(log_time_order=False):
                t = msg.log_time
                where = f"{ch.topic} @ {t} ns"
                counts[ch.id] = counts.get(ch.id, 0) + 1
                first = t if first is None else first
                last = t
                if ch.id in derived:
                    try:
                        json.loads(msg.data)
                    except ValueError:
                        problems.add(f"{where}: message is not JSON")
                else:
                    check_value(msg.data, specs.get(ch.id), where, problems)
                if msg.publish_time != t:
                    problems.add(f"{where}: publish time {msg.publish_time} != log time")
                if ch.id in last_time and (t < last_time[ch.id] or (t == last_time[ch.id] and ch.id not in derived)):
                    problems.add(f"{where}: log time not after the previous message's {last_time[ch.id]}")
                if t < file_time:
                    problems.add(f"{where}: log time before the previous message in the file ({file_time})")
                last_time[ch.id] = t
                file_time = max(file_time, t)
                if rate is not None:
                    k = round(t * rate / 1e9)
                    if abs(k * 1e9 / rate - t) > 0.5 + 1e-9 * t:
                        problems.add(f"{where}: not the time of a tick at {rate} Hz")
    except Exception as e:
        problems.add(f"reading messages failed: {type(e).__name__}: {e}")

    stats = summary.statistics if summary is not None else None
    if stats is None:
        problems.add("no statistics record")
    else:
        if stats.message_count != sum(counts.values()):
            problems.add(f"statistics say {stats.message_count} messages, read {sum(counts.values())}")
        for cid, n in sorted(stats.channel_message_counts.items()):
            if counts.get(cid, 0) != n:
                problems.add(f"channel {cid}: statistics say {n} messages, read {counts.get(cid, 0)}")

    by_topic = {ch.topic: counts.get(cid, 0) for cid, ch in channels.items()}
    for topic in expect_topics:
        if by_topic.get(topic, 0) == 0:
            problems.add(f"expected topic {topic} has no message" if topic in by_topic else f"expected topic {topic} is missing")

    if problems.count:
        for p in problems.items:
            print(f"  {p}", file=sys.stderr)
        more = problems.count - len(problems.items)
        if more > 0:
            print(f"  ... and {more} more", file=sys.stderr)
        print(f"check_mcap: FAIL {path}: {problems.count} problem(s)", file=sys.stderr)
        return 1
    span = "no messages" if first is None else f"{first / 1e9:.6g}..{last / 1e9:.6g} s"
    print(
        f"check_mcap: OK {path}: diagram {diagram!r} at {rate:g} Hz, {len(channels)} channels, "
        f"{sum(counts.values())} messages, {span}"
    )
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("file", help="the .mcap recording")
    parser.add_argument("--expect-topic", action="append", default=[], metavar="T", help="a topic that must have messages")
    args = parser.parse_args()
    sys.exit(check(args.file, args.expect_topic))


if __name__ == "__main__":
    main()
