#!/bin/sh
# The CAN scenarios, run in one boot of the test VM (scripts/vm/init runs this as
# /scenario/run.sh; test/python/test_can_vm.py stages it, makes the bench frames and checks
# everything written to /out). iproute2 and can-utils by full path: busybox has applets of
# the same names.
set -u
B=/usr/local/bin
VT="$B/valvetrain run /etc/engine.yaml --can vcan0 --active In.2 --cutoff-hz $(cat cutoff_hz)"
recording() { $B/candump -L vcan0 >"/out/$1" & }
say() { echo "== $*"; echo "VM-STEP $*" >/dev/console; }
stop_recording() { sleep 0.3; kill "$1"; wait "$1" 2>/dev/null; }

say "1 traffic: candump of the bus, CSV (1 kHz: the emulated CPU writes no more) and log of the same run"
recording traffic.candump; rec=$!
$VT --duration 3 --csv /out/traffic.csv --csv-every 20 --log /out/traffic_ours.candump >/out/traffic.txt 2>&1
stop_recording $rec

say "2 bench speed: canplayer plays the bench drive's frames, then stops"
recording bench.candump; rec=$!
# The emulated CPU runs the model slower than real time: a relaxed overload policy, so that
# the CAN side alone decides the torque's valid flag here.
$VT --duration 6 --cam-rpm 500 --bench-timeout-ms 100 --fallback ramp --max-backlog-ms 100000 \
  --max-consecutive-misses 1000000 >/out/bench.txt 2>&1 &
vt=$!
sleep 2
$B/canplayer -I bench_speed.log
wait $vt
stop_recording $rec

say "3 back-pressure: a token bucket passing less than we send (cam state at 50 Hz always fits)"
$B/tc qdisc add dev vcan0 root tbf rate 60kbit burst 4kb limit 8kb
recording backpressure.candump; rec=$!
$VT --duration 2 --cam-state-hz 50 >/out/backpressure.txt 2>&1
stop_recording $rec
$B/tc qdisc del dev vcan0 root

say "4 interface down and up, then removed and re-added, mid-run"
$VT --duration 9 >/out/downup.txt 2>&1 &
vt=$!
sleep 2.5
$B/ip link set vcan0 down; sleep 1; $B/ip link set vcan0 up
recording after_up.candump; rec=$!; sleep 1; stop_recording $rec
$B/ip link del vcan0; sleep 1
$B/ip link add dev vcan0 type vcan && $B/ip link set vcan0 mtu 72 && $B/ip link set vcan0 up
recording after_readd.candump; rec=$!; sleep 1; stop_recording $rec
wait $vt
say "5 the classic CAN profile"
recording classic.candump; rec=$!
$VT --can-profile classic --duration 2 >/out/classic.txt 2>&1
stop_recording $rec
say "6 integration example: a scenario (speed ramp, three injected faults) against the stand-in bench controller"
recording integration.candump; rec=$!
$B/valvetrain bench-stub --can vcan0 --duration 30 >/out/stub.txt 2>&1 &
stub=$!
sleep 0.5
$VT --scenario ramp_with_faults.yaml --log /out/integration_ours.candump --fault-log /out/integration.faults \
  --max-backlog-ms 100000 --max-consecutive-misses 1000000 >/out/integration.txt 2>&1
sleep 0.5
kill $stub; wait $stub 2>/dev/null
stop_recording $rec

say "7 canplayer replays our own log, fault marks (comment lines) and all"
recording replay.candump; rec=$!
sleep 0.5  # candump bound before the first frame
$B/canplayer -I /out/integration_ours.candump >/out/replay.txt 2>&1
echo "canplayer rc $?" >>/out/replay.txt
stop_recording $rec
say "done"
