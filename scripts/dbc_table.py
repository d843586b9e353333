#!/usr/bin/env python3
"""Prints the frame table of config/valvetrain_hil.dbc as Markdown (for the README's "CAN
interface" section): every frame with its ID, length, cycle time and sender, and every signal
with its bits, scaling, range and unit, as cantools reads the DBC.

usage: .venv/bin/python scripts/dbc_table.py [config/valvetrain_hil.dbc]
(the bus load: `valvetrain bus-load [--can-profile classic]`)"""
import sys

import cantools


ELEMENTS = ("in_1", "ex_1", "in_2", "ex_2", "in_3", "ex_3", "in_4", "ex_4")


def main(path):
    db = cantools.database.load_file(path)
    print("| ID | frame | bytes | FD | cycle | from | signals (start bit, length, scale, range, unit) |")
    print("|---|---|---|---|---|---|---|")
    for m in sorted(db.messages, key=lambda m: m.frame_id):
        # The eight per-element frames share a layout: one row for them.
        if m.name.endswith(ELEMENTS[1:]):
            continue
        frame_id, name = f"0x{m.frame_id:03X}", m.name
        if m.name.endswith("_" + ELEMENTS[0]):
            frame_id = f"0x{m.frame_id:03X}-0x{m.frame_id + 7:03X}"
            name = m.name[: -len(ELEMENTS[0])] + "{in_1..ex_4}"
        signals = []
        shown = m.signals if len(m.signals) < 8 else m.signals[:4]
        for s in shown:
            signed = "s" if s.is_signed else "u"
            signals.append(f"`{s.name}` {s.start}+{s.length}{signed} x{s.scale:g} "
                           f"[{s.minimum:g}, {s.maximum:g}] {s.unit or ''}".rstrip())
        if len(m.signals) >= 8:
            signals.append(f"... {len(m.signals) - 4} more of the same kind")
        print(f"| {frame_id} | {name} | {m.length} | {'yes' if m.is_fd else 'no'} | {m.cycle_time} ms | "
              f"{', '.join(m.senders)} | " + "<br>".join(signals) + " |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "config/valvetrain_hil.dbc")
