#!/usr/bin/env bash
# Load and fault tests of `cohex serve` on loopback (docs/serve-operations.md), with Debian's
# wrk (body script scripts/serve_load.lua) and nginx-light:
#
#   bench    throughput and p50/p95/p99 at 1, 8 and 64 clients on POST /v1/classify (one pair a
#            request), batching on (--max-batch 32) and off (--max-batch 1), for each model
#   mixed    N requests, every 20th malformed: each good one answered 200 with its reference
#            probabilities, each bad one 400, the same process throughout, RSS within +-10%
#   sigterm  SIGTERM under load: the server drains and exits 0, no accepted request fails
#   sighup   two SIGHUP reloads under load: every request answered 200, two reloads logged
#   nginx    two replicas behind nginx (round robin, retry on the next upstream), one killed
#            (SIGKILL) mid-run: no client request fails
#
#   scripts/serve_load.sh --model DIR [--model DIR ...] [--out DIR] [--seconds S] [--count N]
#   scripts/serve_load.sh --quick --model DIR            # the faults only, small (CI: seconds)
#
# --model: a model folder (repeat for several; bench runs each, the faults use the first).
# --seconds: each bench point's wrk run (10; --quick 1). --count: mixed's requests (10000;
# --quick 400). --only STAGES: a comma list of the stages above. Results: one JSON line per
# stage and point in OUT/results.jsonl (OUT: a new temporary folder unless given), a table on
# stdout; the exit status is 1 when a property fails, 2 when wrk or nginx is missing.
# Environment: COHEX (the binary; build/cohex).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

models=()
out=""
seconds=""
count=""
quick=0
only="bench,mixed,sigterm,sighup,nginx"
while (($#)); do
  case $1 in
    --model) models+=("$(cd "$2" && pwd)"); shift 2 ;;
    --out) out=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --count) count=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --quick) quick=1; shift ;;
    *) echo "serve_load.sh: unknown argument $1 (see the header of $0)" >&2; exit 2 ;;
  esac
done
if ((${#models[@]} == 0)); then
  echo "serve_load.sh: give --model DIR (a model folder, e.g. a quickstart's best/)" >&2
  exit 2
fi
if ((quick)); then
  seconds=${seconds:-1}
  count=${count:-400}
  [[ $only == bench,mixed,sigterm,sighup,nginx ]] && only="mixed,sigterm,sighup,nginx"
fi
seconds=${seconds:-10}
count=${count:-10000}
cohex=${COHEX:-$root/build/cohex}
for tool in wrk nginx python3 curl; do
  command -v "$tool" >/dev/null || [[ -x /usr/sbin/$tool ]] || {
    echo "serve_load.sh: $tool not found (Debian: apt-get install wrk nginx-light python3 curl)" >&2
    exit 2
  }
done
nginx_bin=$(command -v nginx || echo /usr/sbin/nginx)
[[ -x $cohex ]] || { echo "serve_load.sh: no cohex binary at $cohex (set COHEX)" >&2; exit 2; }
[[ -n $out ]] || out=$(mktemp -d "${TMPDIR:-/tmp}/cohex-serve-load-XXXXXX")
mkdir -p "$out"
out=$(cd "$out" && pwd)
results=$out/results.jsonl
: >"$results"
failed=0
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

want() { [[ ,$only, == *,$1,* ]]; }

# launch NAME MODEL FLAGS...: starts `cohex serve` on a free port in the background; sets
# server_pid. await NAME PID: waits for its "listening on" line; sets server_port.
launch() {
  local name=$1 model=$2
  shift 2
  "$cohex" serve --model "$model" --port 0 "$@" >"$out/$name.stdout" 2>"$out/$name.stderr" &
  server_pid=$!
  pids+=("$server_pid")
}
await() {
  local name=$1 pid=$2 i
  for ((i = 0; i < 1200; ++i)); do
    if grep -q "listening on" "$out/$name.stdout" 2>/dev/null; then
      server_port=$(sed -n 's/.*listening on http:\/\/[^:]*:\([0-9]*\).*/\1/p' "$out/$name.stdout")
      return 0
    fi
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.05
  done
  echo "serve_load.sh: $name did not start:" >&2
  cat "$out/$name.stderr" >&2
  exit 1
}
start_server() {
  launch "$@"
  await "$1" "$server_pid"
}

# The good bodies (body k holds k pairs) and their reference probabilities from PORT.
write_bodies() {
  local port=$1 n=$2
  python3 - "$out" "$n" <<'PY'
import json, sys
out, n = sys.argv[1], int(sys.argv[2])
pairs = [{"premise": "The robot moved to the pot. The robot picked up the pot number %d." % i,
          "hypothesis": "The robot failed to pick up the pot because an egg %s was on it." % ("x" * i)}
         for i in range(n)]
with open(out + "/good.txt", "w") as f:
    for k in range(1, n + 1):
        f.write(json.dumps({"pairs": pairs[:k]}) + "\n")
PY
  local body k=0
  while IFS= read -r body; do
    k=$((k + 1))
    curl -sf -H 'Content-Type: application/json' --data-binary "$body" \
      "http://127.0.0.1:$port/v1/classify" >"$out/answer-$k.json"
  done <"$out/good.txt"
  python3 - "$out" "$k" >"$out/expected.txt" <<'PY'
import json, sys
out, n = sys.argv[1], int(sys.argv[2])
for k in range(1, n + 1):
    r = json.load(open("%s/answer-%d.json" % (out, k)))["results"]
    print(" ".join(repr(p) for x in r for p in x["probs"].values()))
PY
}

# run_wrk NAME CONNECTIONS SECONDS BAD_EVERY QUOTA PORT [PATH]: wrk's JSON line in OUT/NAME.json.
run_wrk() {
  local name=$1 c=$2 s=$3 bad=$4 quota=$5 port=$6 path=${7:-/v1/classify}
  local t=$((c < 2 ? 1 : 2))
  rm -f "$out/$name.done-"*
  wrk -t "$t" -c "$c" -d "${s}s" --timeout 30s -s "$root/scripts/serve_load.lua" \
    "http://127.0.0.1:$port$path" -- "$out/good.txt" "$out/expected.txt" "$bad" "$quota" \
    "$out/$name.done-" >"$out/$name.wrk" 2>&1 &
  local wrk_pid=$!
  if ((quota > 0)); then  # wrk waits for -d even when every thread has stopped
    while kill -0 "$wrk_pid" 2>/dev/null; do
      (($(find "$out" -name "$name.done-*" | wc -l) >= t)) && kill -INT "$wrk_pid" 2>/dev/null
      sleep 0.1
    done
  fi
  wait "$wrk_pid" || true
  grep '^{' "$out/$name.wrk" | tail -1 >"$out/$name.json"
  [[ -s $out/$name.json ]] || { echo "serve_load.sh: wrk gave no result:" >&2; cat "$out/$name.wrk" >&2; exit 1; }
}

# record STAGE PROPERTY_OK EXTRA_JSON WRK_JSON: appends the stage's line (wrk's fields merged
# in). PROPERTY_OK: 1 or 0, or "answered": passed when every good request was answered with its
# probabilities, every bad one 400, with no socket error (judged from WRK_JSON). A stage that saw
# another failure passes 0.
record() {
  local stage=$1 ok=$2 extra=$3 wrk_json=$4
  python3 - "$stage" "$ok" "$extra" "$wrk_json" >>"$results" <<'PY'
import json, sys
stage, ok, extra, wrk_json = sys.argv[1:5]
line = {"stage": stage}
line.update(json.loads(extra))
if wrk_json:
    line.update(json.load(open(wrk_json)))
if ok == "answered":
    errors = (line["connect_errors"] + line["read_errors"] + line["write_errors"] +
              line["timeouts"])
    ok = "1" if (line["wrong"] == 0 and line["other"] == 0 and errors == 0
                 and line["answered"] > 0) else "0"
line["pass"] = ok == "1"
print(json.dumps(line))
PY
  if [[ $(tail -1 "$results") != *'"pass": true'* ]]; then
    echo "serve_load.sh: $stage FAILED: $(tail -1 "$results")" >&2
    failed=1
  fi
}

rss_kb() { awk '/VmRSS/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }

model=${models[0]}

if want bench; then
  for m in "${models[@]}"; do
    for batching in on off; do
      flags=(--max-batch 32 --max-wait-ms 2)
      [[ $batching == off ]] && flags=(--max-batch 1)
      start_server "bench-$batching" "$m" "${flags[@]}"
      write_bodies "$server_port" 1  # this model's reference, one pair a request
      run_wrk warmup 8 1 0 0 "$server_port"
      for c in 1 8 64; do
        name="bench-$(basename "$m")-$batching-c$c"
        run_wrk "$name" "$c" "$seconds" 0 0 "$server_port"
        record bench answered "{\"model\": \"$m\", \"batching\": \"$batching\", \"clients\": $c}" \
          "$out/$name.json"
      done
      kill "$server_pid"
      wait "$server_pid" || true
    done
    # `cohex bench`'s batched inference of the same shapes: 32 pairs of the bench pair's tokens.
    head -1 "$out/good.txt" | python3 -c 'import json,sys; print(json.dumps(json.load(sys.stdin)["pairs"][0]))' \
      >"$out/pair.jsonl"
    len=$("$cohex" -q tokenize --model "$m" --data "$out/pair.jsonl" |
      python3 -c 'import json,sys; print(len(json.loads(sys.stdin.readline())["input_ids"]))')
    batch_s=$("$cohex" -q bench --config "$m/config.json" --batch 32 --seq "$len" --mode infer \
      --steps 5 --json 2>/dev/null | sed -n 's/.*"infer_batch_s":\([0-9.e-]*\).*/\1/p')
    python3 - "$m" "$len" "$batch_s" >>"$results" <<'PY'
import json, sys
m, n, s = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
print(json.dumps({"stage": "cohex-bench", "pass": True, "model": m, "batch": 32, "seq": n,
                  "infer_batch_s": s, "pairs_per_s": 32 / s}))
PY
  done
fi

# exit_status PID S: waits for the server PID (a child of this shell) to exit, killing it after S
# seconds; sets rc to its exit status (137 when it had to be killed).
exit_status() {
  local pid=$1 s=$2
  (sleep "$s" && kill -9 "$pid" 2>/dev/null) &
  local watchdog=$!
  rc=0
  wait "$pid" || rc=$?
  kill "$watchdog" 2>/dev/null || true
}
# metric TEXT STATUS: the server's count of /v1/classify answers with STATUS.
metric() {
  echo "$1" | sed -n "s/^cohex_http_requests_total{endpoint=\"\/v1\/classify\",status=\"$2\"} //p" |
    head -1 | grep . || echo 0
}
# pause S: sleeps S seconds, S an arithmetic expression (e.g. "2 / 3").
pause() { sleep "$(awk "BEGIN { print $1 }")"; }

# The faults share two servers, started side by side: a runs mixed, sighup, then (as one of the
# replicas) nginx, and last sigterm; b is the replica that nginx loses.
faults=0
for s in mixed sigterm sighup nginx; do want "$s" && faults=1; done
if ((faults)); then
  load_seconds=$((quick ? 2 : 6))
  launch a "$model" --drain-s 10
  pid_a=$server_pid
  if want nginx; then
    launch b "$model"
    pid_b=$server_pid
    await b "$pid_b"
    port_b=$server_port
  fi
  await a "$pid_a"
  port_a=$server_port
  write_bodies "$port_a" 4
fi

if want mixed; then
  run_wrk mixed-warmup 16 1 20 $((quick ? 50 : 1500)) "$port_a"
  rss0=$(rss_kb "$pid_a")
  (while kill -0 "$pid_a" 2>/dev/null; do rss_kb "$pid_a"; sleep 0.2; done) >"$out/mixed.rss" &
  sampler=$!
  before=$(curl -sf "http://127.0.0.1:$port_a/metrics")
  run_wrk mixed 16 $((quick ? 120 : 600)) 20 $((count / 2)) "$port_a"
  kill "$sampler" 2>/dev/null || true
  alive=$(kill -0 "$pid_a" 2>/dev/null && echo 1 || echo 0)
  sleep 0.5  # what wrk left in flight is answered, and counted, by now
  after=$(curl -sf "http://127.0.0.1:$port_a/metrics" || true)
  # The server's own counts over the run (it also answered what wrk left in flight at the end).
  server_200=$(($(metric "$after" 200) - $(metric "$before" 200)))
  server_400=$(($(metric "$after" 400) - $(metric "$before" 400)))
  rss_min=$(sort -n "$out/mixed.rss" | head -1)
  rss_max=$(sort -n "$out/mixed.rss" | tail -1)
  ok=$(python3 - "$out/mixed.json" "$alive" "$rss0" "$rss_min" "$rss_max" "$server_200" \
    "$server_400" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
alive, rss0, lo, hi, s200, s400 = (int(x or 0) for x in sys.argv[2:8])
errors = r["connect_errors"] + r["read_errors"] + r["write_errors"] + r["timeouts"]
good = (r["wrong"] == 0 and r["other"] == 0 and errors == 0 and alive == 1
        and r["ok"] + r["bad_400"] == r["answered"] and r["bad_400"] > 0
        and r["ok"] <= s200 <= r["sent_good"] and r["bad_400"] <= s400 <= r["sent_bad"]
        and lo >= 0.9 * rss0 and hi <= 1.1 * rss0)
print(1 if good else 0)
PY
)
  record mixed "$ok" "{\"alive\": $alive, \"rss_start_kb\": $rss0, \"rss_min_kb\": $rss_min, \"rss_max_kb\": $rss_max, \"server_200\": $server_200, \"server_400\": $server_400}" "$out/mixed.json"
fi

if want sighup; then
  reloads0=$(grep -c "reloaded" "$out/a.stderr" || true)
  run_wrk sighup 16 "$load_seconds" 0 0 "$port_a" &
  load=$!
  pause "$load_seconds / 3"
  kill -HUP "$pid_a"
  pause "$load_seconds / 3"
  kill -HUP "$pid_a"
  wait "$load" || true
  for ((i = 0; i < 400; ++i)); do  # the second reload may still be loading
    reloads=$(($(grep -c "reloaded" "$out/a.stderr" || true) - reloads0))
    ((reloads >= 2)) && break
    sleep 0.05
  done
  ok=answered
  ((reloads == 2)) || ok=0
  record sighup "$ok" "{\"reloads\": $reloads}" "$out/sighup.json"
fi

if want nginx; then
  nginx_port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  ndir=$out/nginx
  rm -rf "$ndir"
  mkdir -p "$ndir"
  upstreams="server 127.0.0.1:$port_a max_fails=3 fail_timeout=10s;"
  upstreams+=" server 127.0.0.1:$port_b max_fails=3 fail_timeout=10s;"
  sed -e "s|@DIR@|$ndir|g" -e "s|@PORT@|$nginx_port|g" -e "s|@UPSTREAMS@|$upstreams|" \
    "$root/scripts/serve_nginx.conf.in" >"$ndir/nginx.conf"
  "$nginx_bin" -p "$ndir" -c "$ndir/nginx.conf" -e "$ndir/error.log" &
  nginx_pid=$!
  pids+=("$nginx_pid")
  for ((i = 0; i < 200; ++i)); do
    curl -sf "http://127.0.0.1:$nginx_port/healthz" >/dev/null 2>&1 && break
    sleep 0.05
  done
  run_wrk nginx 16 $((load_seconds + 1)) 0 0 "$nginx_port" &
  load=$!
  # Killed once it has answered its share of the load's first requests.
  for ((i = 0; i < 200; ++i)); do
    b_answered=$(metric "$(curl -sf "http://127.0.0.1:$port_b/metrics" || true)" 200)
    ((b_answered >= 20)) && break
    sleep 0.05
  done
  kill -9 "$pid_b"
  wait "$load" || true
  ok=answered
  kill -0 "$pid_b" 2>/dev/null && ok=0  # the replica really died
  retried=$(grep -c "upstream" "$ndir/error.log" || true)
  record nginx "$ok" "{\"replicas\": 2, \"killed\": 1, \"nginx_upstream_errors\": $retried, \"killed_after\": $b_answered}" \
    "$out/nginx.json"
  kill -QUIT "$nginx_pid" 2>/dev/null || true
  wait "$nginx_pid" || true
fi

if want sigterm; then
  run_wrk sigterm 16 "$load_seconds" 0 0 "$port_a" &
  load=$!
  pause "$load_seconds / 2"
  kill -TERM "$pid_a"
  exit_status "$pid_a" 15
  wait "$load" || true
  # After the stop the client's next requests find their connection closed (not accepted);
  # what was accepted was answered before the exit, each a 200 with its probabilities.
  ok=$(python3 - "$out/sigterm.json" "$rc" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(1 if int(sys.argv[2]) == 0 and r["wrong"] == 0 and r["other"] == 0 and r["timeouts"] == 0
      and r["ok"] > 0 else 0)
PY
)
  record sigterm "$ok" "{\"exit_status\": $rc}" "$out/sigterm.json"
elif ((faults)); then
  kill "$pid_a"
  wait "$pid_a" || true
fi

python3 - "$results" <<'PY'
import json, sys
print("| stage | model | batching | clients | requests | pairs/s | p50 ms | p95 ms | p99 ms | result |")
print("|---|---|---|---|---|---|---|---|---|---|")
bench = []
for line in open(sys.argv[1]):
    r = json.loads(line)
    if r["stage"] == "cohex-bench":
        bench.append(r)
        continue
    model = r.get("model", "").rstrip("/").split("/")[-1]
    print("| %s | %s | %s | %s | %d | %.0f | %.1f | %.1f | %.1f | %s |" % (
        r["stage"], model, r.get("batching", ""), r.get("clients", ""), r["answered"], r["rps"],
        r["p50_us"] / 1e3, r["p95_us"] / 1e3, r["p99_us"] / 1e3, "ok" if r["pass"] else "FAILED"))
for r in bench:
    print("\ncohex bench, %s: batch 32 x %d tokens, %.4f s a batch, %.0f pairs/s" % (
        r["model"].rstrip("/").split("/")[-1], r["seq"], r["infer_batch_s"], r["pairs_per_s"]))
PY
echo "serve_load.sh: results in $results" >&2
exit $failed
