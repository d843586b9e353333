#!/usr/bin/env python3
"""Writes the CAN receive fuzzer's seed corpus (test/fuzz/corpus/can_receive) in its input
format (fuzz_can_receive.cpp): valid bench-speed sequences, the same with a bad CRC, a skipped
counter, a wrong length, an invalid flag, bench commands, error frames and a silence longer
than the watchdog. Frames are built with cantools from config/valvetrain_hil.dbc.
Usage: make_can_corpus.py DBC OUT_DIR (with the project's .venv python)"""
import pathlib
import sys

import cantools

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))
from can_check import protected  # noqa: E402

db = cantools.database.load_file(sys.argv[1])
out = pathlib.Path(sys.argv[2])
out.mkdir(parents=True, exist_ok=True)
SPEED, COMMAND = 0x200, 0x201


def record(frame_id, data, fd=True, error=False, dt_100us=10):
    return bytes([frame_id >> 8, frame_id & 0xFF, int(fd) | int(error) << 1, len(data)]) + bytes(data) + bytes([dt_100us])


def speed(counter, rpm, valid=1):
    return protected(db, "bench_speed", counter & 15, 0x10, speed_valid=valid, motor_speed=rpm)


seeds = {
    "speed_ramp": b"".join(record(SPEED, speed(i, 1000 + 50 * i)) for i in range(20)),
    "bad_crc": b"".join(record(SPEED, bytes([speed(i, 1400)[0] ^ 1]) + speed(i, 1400)[1:]) for i in range(5)),
    "skipped_counter": b"".join(record(SPEED, speed(2 * i, 1400)) for i in range(6)),
    "wrong_length": record(SPEED, speed(0, 1400)) + record(SPEED, speed(1, 1400)[:5]) + record(SPEED, speed(2, 1400) + bytes(4)),
    "invalid_flag": b"".join(record(SPEED, speed(i, 1400, valid=0)) for i in range(4)),
    "classic_frames": b"".join(record(SPEED, speed(i, 900), fd=False) for i in range(6)),
    "commands": b"".join(record(COMMAND, protected(db, "bench_command", i, 0x11, command=c)) for i, c in enumerate([1, 2, 3, 1])),
    "error_frames": record(0x040, bytes(8), fd=False, error=True) + record(0x004, bytes([0, 0x20, 0, 0, 0, 0, 0, 0]), fd=False, error=True)
    + record(0x100, bytes(8), fd=False, error=True),
    "watchdog": b"".join(record(SPEED, speed(i, 1200)) for i in range(5)) + record(0x123, bytes(8), dt_100us=255)
    + b"".join(record(SPEED, speed(5 + i, 1300)) for i in range(3)),
}
for name, data in seeds.items():
    (out / name).write_bytes(data)
