#!/usr/bin/env python3
"""Prints the frame table of config/valvetrain_hil.dbc as Markdown (for the README's "CAN
interface" section): every frame with its ID, length, cycle time and sender, and every signal
with its bits, scaling, range and unit, as cantools reads the DBC.

usage: .venv/bin/python scripts/dbc_table.py [--bus-load] [config/valvetrain_hil.dbc]"""
import sys

import cantools


def main(path):
    db = cantools.database.load_file(path)
    print("| ID | frame | bytes | cycle | from | signals (start bit, length, scale, range, unit) |")
    print("|---|---|---|---|---|---|")
    for m in sorted(db.messages, key=lambda m: m.frame_id):
        signals = []
        shown = m.signals if len(m.signals) < 8 else m.signals[:4]
        for s in shown:
            signed = "s" if s.is_signed else "u"
            signals.append(f"`{s.name}` {s.start}+{s.length}{signed} x{s.scale:g} "
                           f"[{s.minimum:g}, {s.maximum:g}] {s.unit or ''}".rstrip())
        if len(m.signals) >= 8:
            signals.append(f"... {len(m.signals) - 4} more of the same kind")
        print(f"| 0x{m.frame_id:03X} | {m.name} | {m.length} | {m.cycle_time} ms | {', '.join(m.senders)} | "
              + "<br>".join(signals) + " |")


def bus_load(path, nominal=1e6, data=5e6):
    """Bus load of the default cycle times, CAN FD with bit-rate switch, 11-bit IDs: 29 bits at
    the nominal rate (SOF, ID, control bits to BRS; ACK, EOF, intermission) and ESI, DLC, the
    data, stuff count and CRC (17 bits up to 16 bytes, else 21) at the data rate; stuff bits
    not counted (they add up to about a fifth)."""
    db = cantools.database.load_file(path)
    total = 0.0
    rows = []
    for m in sorted(db.messages, key=lambda m: m.frame_id):
        if not m.cycle_time:
            continue
        crc = 17 if m.length <= 16 else 21
        t = 29 / nominal + (1 + 4 + 8 * m.length + 4 + crc + 1) / data
        load = t * 1000.0 / m.cycle_time
        total += load
        rows.append((m.name, m.length, m.cycle_time, 1e6 * t, 100 * load))
    print(f"| frame | bytes | cycle | time on the bus | load at {nominal / 1e6:g}/{data / 1e6:g} Mbit/s |")
    print("|---|---|---|---|---|")
    for name, length, cycle, us, pct in rows:
        print(f"| {name} | {length} | {cycle} ms | {us:.1f} us | {pct:.2f} % |")
    print(f"| all | | | | {100 * total:.1f} % (plus stuff bits) |")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    path = args[0] if args else "config/valvetrain_hil.dbc"
    bus_load(path) if "--bus-load" in sys.argv else main(path)
