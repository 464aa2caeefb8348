#!/usr/bin/env python3
"""Checks a trace.json that `gisim run --trace` wrote against the trace-event schema and against the
run's frames.jsonl: one track per rank; each rank's compute, send, receive and idle events of a frame
add up to its per-rank breakdown (rank_times) within TOLERANCE of the frame time; every flow has both
ends and its bytes; the link-bytes counter ends each frame at frames.jsonl's link_bytes and the held
memory counter at rank_memory_bytes. Exit 0 all hold, 1 one does not, 77 python3-jsonschema missing.

usage: check_trace.py TRACE_JSON FRAMES_JSONL SCHEMA_JSON [--tolerance T]
"""
import argparse
import collections
import json
import sys

KINDS = ("compute", "send", "receive", "idle")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("trace", help="trace.json")
    p.add_argument("frames", help="the same run's frames.jsonl")
    p.add_argument("schema", help="the trace-event JSON schema (tests/trace/trace_event_schema.json)")
    p.add_argument("--tolerance", type=float, default=1e-6,
                   help="largest difference allowed, as a fraction of the frame time (default 1e-6)")
    a = p.parse_args()
    try:
        import jsonschema
    except ImportError:
        print("SKIP: python3-jsonschema is not installed (Debian: apt-get install python3-jsonschema)")
        return 77
    trace = json.load(open(a.trace))
    jsonschema.validate(trace, json.load(open(a.schema)))
    frames = [json.loads(line) for line in open(a.frames)]
    other = trace["otherData"]
    cell = [f for f in frames if f["cell"] == other["cell"]]
    problems = []
    if other["clock"] != cell[0]["clock"]:
        problems.append("trace clock %s, frames.jsonl clock %s" % (other["clock"], cell[0]["clock"]))
    events = trace["traceEvents"]
    ranks = cell[0]["machines"] + 1
    tracks = sorted(e["pid"] - 1 for e in events if e["ph"] == "M" and e["name"] == "thread_name")
    if tracks != list(range(ranks)):
        problems.append("tracks for ranks %s, want 0..%d" % (tracks, ranks - 1))
    sums = collections.defaultdict(float)
    for e in events:
        if e["ph"] == "X":
            sums[(e["args"]["frame"], e["pid"] - 1, e["name"])] += e["dur"] * 1e-6
    worst = 0.0
    for f in cell[: other["frames_traced"]]:
        for r, times in enumerate(f["rank_times"]):
            for kind in KINDS:
                got, want = sums[(f["frame"], r, kind)], times[kind + "_s"]
                off = abs(got - want) / f["frame_s"]
                worst = max(worst, off)
                if off > a.tolerance:
                    problems.append("frame %d rank %d %s: %.9g s in the trace, %.9g s in frames.jsonl (%.2g of the frame)"
                                    % (f["frame"], r, kind, got, want, off))
    flows = collections.defaultdict(dict)
    for e in events:
        if e["ph"] in "sf":
            flows[e["id"]][e["ph"]] = e
    broken = [i for i, ends in flows.items() if set(ends) != {"s", "f"} or ends["s"]["args"]["bytes"] != ends["f"]["args"]["bytes"]]
    if not flows or broken:
        problems.append("%d flows, %d without both ends or with different bytes" % (len(flows), len(broken)))
    origin = other["origin_s"]
    # The master's frame windows: its held-memory samples at each frame's start and end.
    windows = [e["ts"] for e in events if e["ph"] == "C" and e["name"] == "held memory" and e["pid"] == 1]
    link = [e for e in events if e["ph"] == "C" and e["name"] == "link bytes"]
    for k, f in enumerate(cell[: other["frames_traced"]]):
        t0, t1 = windows[2 * k], windows[2 * k + 1]
        inside = [e for e in link if t0 <= e["ts"] <= t1]
        if not inside:
            problems.append("frame %d: no link-bytes sample" % f["frame"])
            continue
        last = max(inside, key=lambda e: e["ts"])["args"]
        got = [last["slave %d" % s] for s in range(1, ranks)]
        if got != f["link_bytes"]:
            problems.append("frame %d: link bytes %s in the trace, %s in frames.jsonl" % (f["frame"], got, f["link_bytes"]))
    for r in range(ranks):
        memory = [e for e in events if e["ph"] == "C" and e["name"] == "held memory" and e["pid"] == r + 1]
        ends = [e["args"]["bytes"] for e in memory[1::2]]
        want = [f["rank_memory_bytes"][r] for f in cell[: other["frames_traced"]]]
        if ends != want:
            problems.append("rank %d: held memory at frame ends %s, frames.jsonl %s" % (r, ends, want))
    print("trace %s: %d events, %d flows, %d ranks, %d frames; largest breakdown difference %.3g of the frame time "
          "(origin %.9g s on the %s clock)" % (a.trace, len(events), len(flows), ranks, other["frames_traced"], worst,
                                               origin, other["clock"]))
    for line in problems:
        print("FAIL: " + line)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
