"""Independent checks of our CAN traffic, shared by the tests of `valvetrain simulate --out
x.candump` and of the VM run on a kernel CAN stack: a candump -l / -L parser, the CRC-8 SAE
J1850 written here from its definition (polynomial 0x1D, initial value 0xFF, final XOR 0xFF),
and the accelerometer decimator's filter from its formula (Hann-windowed sinc)."""
import re

import numpy as np

# candump -l / -L: "(1700000000.000000) vcan0 100##0<hex>" (FD, flags nibble) or "200#<hex>".
LINE = re.compile(r"^\((\d+\.\d+)\) (\S+) ([0-9A-F]{3})(##([0-9A-F])|#)([0-9A-F]*)$")
DATA_IDS = {0x100: 0x01, 0x1F0: 0x02, 0x200: 0x10, 0x201: 0x11, 0x202: 0x12, 0x203: 0x13}


def crc8_j1850(data_id, payload):
    crc = 0xFF
    for byte in [data_id, *payload]:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def parse_candump(text):
    """[(stamp, interface, id, fd, data)] of every line; an unparsable line fails ('#' lines
    are comments: our marks of injected faults, which canplayer and cantools skip too)."""
    frames = []
    for line in text.splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        m = LINE.match(line)
        assert m, f"not a candump -l line: {line!r}"
        frames.append((float(m.group(1)), m.group(2), int(m.group(3), 16), m.group(5) is not None,
                       bytes.fromhex(m.group(6))))
    return frames


def candump_line(stamp, interface, frame_id, data, fd=False):
    sep = "##0" if fd else "#"
    return f"({stamp:.6f}) {interface} {frame_id:03X}{sep}{data.hex().upper()}"


def protected(db, name, counter, data_id, **signals):
    """A frame of `name` with its alive counter and a valid CRC (bytes 1.. then byte 0)."""
    msg = db.get_message_by_name(name)
    data = bytearray(msg.encode({"crc": 0, "alive_counter": counter, **signals}))
    data[0] = crc8_j1850(data_id, data[1:])
    return bytes(data)


def decimator_output(x, factor=2, taps=63, cutoff_fraction=0.9):
    """The accelerometer stream from the model samples x: a Hann-windowed sinc of `taps` taps
    (cut-off cutoff_fraction x the output Nyquist frequency, unit DC gain), zero history, one
    output after every factor-th input."""
    fc = cutoff_fraction * 0.5 / factor
    k = np.arange(taps) - taps // 2
    h = 2 * fc * np.sinc(2 * fc * k) * (0.5 - 0.5 * np.cos(2 * np.pi * np.arange(taps) / (taps - 1)))
    h /= h.sum()
    y = np.convolve(np.asarray(x, dtype=float), h)[: len(x)]
    return y[factor - 1::factor]
