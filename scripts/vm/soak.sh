#!/bin/sh
# The soak's VM part (scripts/soak.py stages it as /scenario/run.sh): `valvetrain run` on vcan0
# for $(cat seconds) s with candump recording the bus and the process's resident memory read
# every second into /out/rss.txt ("seconds kB").
set -u
B=/usr/local/bin
S=$(cat seconds)
$B/candump -L vcan0 >/out/soak.candump &
rec=$!
$B/valvetrain run /etc/engine.yaml --can vcan0 --active In.2 --cutoff-hz 2000 --duration "$S" \
  --max-backlog-ms 100000 --max-consecutive-misses 1000000 >/out/soak.txt 2>&1 &
vt=$!
i=0
while kill -0 $vt 2>/dev/null; do
  echo "$i $(grep VmRSS /proc/$vt/status 2>/dev/null | tr -s ' ' | cut -d' ' -f2)" >>/out/rss.txt
  sleep 1
  i=$((i + 1))
done
wait $vt
echo "run exit $?" >>/out/soak.txt
sleep 0.3
kill $rec
wait $rec 2>/dev/null
