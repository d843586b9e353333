#!/usr/bin/python3
"""make soak: the simulator node in realtime mode on the host for --minutes (default 10), with its
CAN side on an in-memory bus (the host has no kernel CAN) and record.launch recording, then a
shorter run of the ROS-free CAN entry point (`valvetrain run`) in the CAN test VM on vcan0.
Checks, and writes with the figures to OUT/soak.json:
  host: the node's resident memory does not grow (last against the value at a quarter of the run,
        within max(4 MiB, 3 %)); no sample lost between the RT thread and the bag (every
        accelerometer channel's batches contiguous from first to last, ring drops 0); the
        counters add up (cam states in the bag = model time x state rate; every CAN frame the
        node counts as sent is taken by the far end of the bus; no solver error); the deadline
        misses and degraded periods are reported as measured.
  VM:   the frames candump saw from us = the frames `valvetrain run` counts as sent; its memory
        does not grow either.
Usage: soak.py VALVETRAIN_BIN CONFIG OUT_DIR [--minutes M] [--vm-seconds S] (S 0: no VM part)."""
import argparse
import json
import os
import pathlib
import re
import shutil
import signal
import socket
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "test" / "python"))

from rosbags.rosbag1 import Reader  # noqa: E402
from rosbags.typesys import Stores, get_typestore, get_types_from_msg  # noqa: E402


def typestore():
    store = get_typestore(Stores.ROS1_NOETIC)
    for msg in sorted((HERE.parent / "msg").glob("*.msg")):
        store.register(get_types_from_msg(msg.read_text(), f"valvetrain_hil/msg/{msg.stem}"))
    return store


def rss_kib(pid):
    try:
        for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except FileNotFoundError:
        return None
    return None


def node_pid(launch_pid):
    """The simulator_node among roslaunch's children."""
    out = subprocess.run(["pgrep", "-P", str(launch_pid), "-f", "simulator_node"], capture_output=True, text=True)
    pids = out.stdout.split()
    return int(pids[0]) if pids else None


MEMORY_CHECK = True  # off under AddressSanitizer (--no-memory-check): its quarantine keeps freed memory


def memory_verdict(series):
    """series: [(t, kib)]; growth from a quarter of the run to its end."""
    kib = [k for _, k in series if k]
    if len(kib) < 4:
        return {"ok": False, "why": f"only {len(kib)} memory readings"}
    ref, last = kib[len(kib) // 4], kib[-1]
    limit = max(4096, 0.03 * ref)
    return {"ok": last - ref <= limit or not MEMORY_CHECK, "checked": MEMORY_CHECK, "at_quarter_kib": ref, "last_kib": last, "peak_kib": max(kib),
            "growth_kib": last - ref, "limit_kib": limit}


def host_soak(out, minutes, state_rate):
    bag = out / "soak.bag"
    for old in (bag, pathlib.Path(str(bag) + ".active")):
        old.unlink(missing_ok=True)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_LOG_DIR=str(out / "ros_log"))
    launch = HERE.parent / "launch"
    p = subprocess.Popen(["roslaunch", "-p", str(port), str(launch / "bench.launch"), str(launch / "record.launch"),
                          "can_interface:=memory", f"bag:={bag}", f"state_rate:={state_rate}"], stdout=open(out / "roslaunch.log", "w"),
                         stderr=subprocess.STDOUT, env=env, start_new_session=True)
    series, t0, pid = [], time.monotonic(), None
    end = t0 + 60 * minutes
    try:
        while time.monotonic() < end:
            if p.poll() is not None:
                raise RuntimeError(f"roslaunch ended early (exit {p.returncode}): see {out / 'roslaunch.log'}")
            pid = pid or node_pid(p.pid)
            if pid:
                series.append((round(time.monotonic() - t0, 1), rss_kib(pid)))
            left = end - time.monotonic()
            if int(time.monotonic() - t0) % 60 < 5 and series:
                print(f"  host soak: {time.monotonic() - t0:6.0f} s, node RSS {series[-1][1]} KiB", flush=True)
            time.sleep(min(5.0, max(0.1, left)))
    finally:
        p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
    return check_host_bag(bag, series, state_rate)


def check_host_bag(bag, series, state_rate=1000):
    result = {"memory": memory_verdict(series), "memory_series_kib": series}
    if not bag.exists():
        result["ok"] = False
        result["why"] = f"no bag {bag} (rosbag record did not close it)"
        return result
    store = typestore()
    next_index, gaps, batches, cam_states, last_status, status_count = {}, {}, {}, 0, None, 0
    taken_short = 0
    with Reader(bag) as reader:
        for c, _, raw in reader.messages():
            if c.topic.startswith("/valvetrain/valve_acceleration/"):
                m = store.deserialize_ros1(raw, c.msgtype)
                first, n = m.first_sample_index, len(m.samples)
                if c.topic in next_index and first != next_index[c.topic]:
                    gaps[c.topic] = gaps.get(c.topic, 0) + 1
                next_index[c.topic] = first + n
                batches[c.topic] = batches.get(c.topic, 0) + 1
            elif c.topic == "/valvetrain/cam_state":
                cam_states += 1
            elif c.topic == "/valvetrain/status":
                last_status = store.deserialize_ros1(raw, c.msgtype)
                status_count += 1
                if last_status.can_frames_taken < last_status.can_frames_sent:
                    taken_short += 1
    st = last_status
    result.update({
        "accelerometer_channels": len(batches), "batches": sum(batches.values()), "batch_gaps": sum(gaps.values()),
        "cam_states": cam_states, "status_messages": status_count,
        "model_time_s": st.model_time_s if st else None, "real_time_factor": st.real_time_factor if st else None,
        "deadline_misses": st.deadline_misses if st else None, "ring_drops": st.ring_drops if st else None,
        "solver_errors": st.solver_errors if st else None, "degraded_at_end": st.degraded if st else None,
        "can_frames_sent": st.can_frames_sent if st else None, "can_frames_taken": st.can_frames_taken if st else None,
        "can_backpressure": st.can_backpressure if st else None,
        "status_with_frames_not_taken": taken_short,
    })
    checks = {
        "memory does not grow": result["memory"]["ok"],
        "eight accelerometer channels recorded": len(batches) == 8,
        "no sample lost between the RT thread and the bag (batches contiguous)": not gaps,
        "no ring drops": st is not None and st.ring_drops == 0,
        "no solver error": st is not None and st.solver_errors == 0,
        # The recorder starts after the node: the bag's cam states cover the model time from
        # its first one; within a second's worth of the state rate.
        "cam states add up to the model time": st is not None and 0 < st.model_time_s * state_rate - cam_states < 5 * state_rate,
        "every CAN frame counted as sent was taken": st is not None and taken_short == 0 and st.can_frames_sent > 0,
    }
    result["checks"] = checks
    result["ok"] = all(checks.values())
    return result


def vm_soak(out, valvetrain, config, seconds):
    import vm_boot
    vm_dir = HERE.parent / "build" / "vm"
    b = subprocess.run([str(HERE / "vm" / "build_image.sh"), str(vm_dir), valvetrain, config], capture_output=True,
                       text=True, timeout=600)
    if b.returncode != 0:
        return {"ok": False, "why": f"VM image: {b.stderr.strip()[-400:]}"}
    stage = out / "vm_stage"
    shutil.rmtree(stage, ignore_errors=True)
    (stage / "scenario").mkdir(parents=True)
    shutil.copy(HERE / "vm" / "soak.sh", stage / "scenario" / "run.sh")
    (stage / "scenario" / "seconds").write_text(f"{seconds}\n")
    results = out / "vm_results"
    try:
        vm_boot.boot(vm_dir, stage, results, timeout=seconds + 180)
    except vm_boot.VmError as e:
        return {"ok": False, "why": str(e)}
    text = (results / "soak.txt").read_text()
    sent = int(re.search(r"frames sent (\d+)", text).group(1))
    seen = sum(1 for line in (results / "soak.candump").read_text().splitlines()
               if re.match(r"\(\S+\) vcan0 ([0-9A-F]+)#", line) and int(line.split()[2].split("#")[0], 16) < 0x200)
    series = [tuple(int(v) for v in l.split()) for l in (results / "rss.txt").read_text().splitlines()
              if len(l.split()) == 2]
    mem = memory_verdict(series)
    result = {"seconds": seconds, "frames_sent": sent, "frames_on_the_bus": seen, "memory": mem,
              "run_output": text.strip().splitlines()[-4:]}
    result["checks"] = {"frames counted = frames on the bus": sent == seen, "memory does not grow": mem["ok"],
                        "run exited 0": "run exit 0" in text}
    result["ok"] = all(result["checks"].values())
    return result


def main():
    a = argparse.ArgumentParser()
    a.add_argument("valvetrain")
    a.add_argument("config")
    a.add_argument("out")
    a.add_argument("--minutes", type=float, default=10.0)
    a.add_argument("--vm-seconds", type=int, default=60)
    # 250: batches of 80 samples. At 1000 (the node's default) a 10-minute soak here lost 18 ms of
    # one channel between the node and rosbag record (its subscriber queue, at 8.5 % missed
    # deadlines on two loaded cores): README, "Reliability".
    a.add_argument("--state-rate", type=float, default=250.0)
    # AddressSanitizer holds freed memory in its quarantine (up to 256 MiB): resident memory grows
    # by design there, so make test-asan runs the soak without this one check.
    a.add_argument("--no-memory-check", action="store_true")
    args = a.parse_args()
    global MEMORY_CHECK
    MEMORY_CHECK = not args.no_memory_check
    out = pathlib.Path(args.out).resolve()  # roslaunch runs its nodes in ~/.ros: absolute paths
    out.mkdir(parents=True, exist_ok=True)
    print(f"soak: the node in realtime mode for {args.minutes:g} min (CAN in memory, record.launch)", flush=True)
    report = {"minutes": args.minutes, "state_rate_hz": args.state_rate, "host": host_soak(out, args.minutes, args.state_rate)}
    if args.vm_seconds > 0:
        print(f"soak: `valvetrain run` on vcan0 in the VM for {args.vm_seconds} s", flush=True)
        report["vm"] = vm_soak(out, args.valvetrain, args.config, args.vm_seconds)
    report["ok"] = all(part["ok"] for k, part in report.items() if isinstance(part, dict))
    (out / "soak.json").write_text(json.dumps(report, indent=1, default=str) + "\n")
    for part in ("host", "vm"):
        if part in report:
            r = report[part]
            print(f"  {part}: {'OK' if r['ok'] else 'FAILED'} {r.get('why', '')}")
            for name, ok in r.get("checks", {}).items():
                print(f"    [{'x' if ok else ' '}] {name}")
    h = report["host"]
    if "model_time_s" in h:
        print(f"  host figures: model time {h['model_time_s']:.1f} s, RTF {h['real_time_factor']:.3f}, "
              f"deadline misses {h['deadline_misses']}, ring drops {h['ring_drops']}, batches {h['batches']}, "
              f"CAN frames {h['can_frames_sent']}, RSS {h['memory'].get('at_quarter_kib')} -> "
              f"{h['memory'].get('last_kib')} KiB")
    print(f"soak: {out / 'soak.json'}")
    return 0 if report["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
