#!/bin/bash
# Record DUR s (default 60) of the test traffic publisher at the demo's rates and report the
# logger's CPU use, the bag size and published vs recorded counts.
# Usage: src/cephalopod_logger/test/measure_recorder.sh [OUT_DIR] [DUR]
set -e
cd "$(dirname "$0")/../../.." && source ros2_ws/env.sh
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-91}  # a domain nobody else uses
OUT=${1:-runs/measure_recorder}; DUR=${2:-60}
if [ -e "$OUT" ]; then echo "$OUT exists; name a new directory" >&2; exit 1; fi
mkdir -p "$OUT"
logger -o "$OUT/bag" > "$OUT/rec.log" 2>&1 &
LP=$!
python -m cephalopod_logger.testing --duration "$DUR" > "$OUT/pub.json" 2> "$OUT/pub.err" &
PP=$!
sleep 4
python - "$LP" "$PP" "$DUR" <<'PY'
import psutil, sys, time
rec, pub = psutil.Process(int(sys.argv[1])), psutil.Process(int(sys.argv[2]))
span = float(sys.argv[3]) - 6
c0, p0, t0 = rec.cpu_times(), pub.cpu_times(), time.monotonic()
time.sleep(span)
c1, p1, t1 = rec.cpu_times(), pub.cpu_times(), time.monotonic()
cpu = lambda a, b: 100 * ((b.user + b.system) - (a.user + a.system)) / (t1 - t0)
print(f"over {t1 - t0:.1f} s of steady recording: logger CPU {cpu(c0, c1):.1f} % of one core, "
      f"RSS {rec.memory_info().rss / 1e6:.0f} MB; traffic publisher CPU {cpu(p0, p1):.1f} %")
PY
wait $PP
kill -INT $LP; wait $LP || true
cat "$OUT/pub.json"; tail -1 "$OUT/rec.log"
du -b "$OUT"/bag/*
