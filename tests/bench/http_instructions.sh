#!/usr/bin/env bash
# The server's instructions per answer, counted by valgrind's callgrind: GET
# /index.html and GET /api/v1/cell (token), N keep-alive requests each, this
# build and, with --baseline, an older binary. An instruction count does not
# depend on how busy the machine is, so it compares two builds where the
# requests/s of http_bench.sh drown in the noise of a loaded machine. It is a
# proxy for throughput (cache misses and system calls are not in it).
#
#   tests/bench/http_instructions.sh [--baseline OLD_PICKCELL] [--requests N]
#
# Prints one line per build and route, and the change against the baseline;
# a rise of more than 5% on a route is flagged (exit 1). Installs valgrind with
# apt-get when missing. Not part of CI: it takes a minute or two.
set -euo pipefail
cd "$(dirname "$0")/../.."
baseline=
requests=1000
while [ $# -gt 0 ]; do
  case "$1" in
    --baseline) baseline=$(realpath "$2"); shift 2 ;;
    --requests) requests=$2; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "http_instructions: unknown argument $1" >&2; exit 2 ;;
  esac
done
bin=build/release/server/pickcell
[ -x "$bin" ] || scripts/build release
if ! command -v valgrind >/dev/null; then
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  $SUDO apt-get install -y -q --no-install-recommends valgrind
fi

work=$(mktemp -d)
server=
cleanup() {
  [ -n "$server" ] && kill "$server" 2>/dev/null && wait "$server" 2>/dev/null
  if [ -n "${KEEP_DUMPS:-}" ]; then echo "dumps in $work" >&2; else rm -rf "$work"; fi
}
trap cleanup EXIT

# get PORT PATH COUNT [TOKEN]: COUNT requests on one keep-alive connection.
get() {
  python3 - "$@" <<'PY'
import http.client, sys
port, path, count = int(sys.argv[1]), sys.argv[2], int(sys.argv[3])
headers = {"Authorization": "Bearer " + sys.argv[4]} if len(sys.argv) > 4 else {}
conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
for _ in range(count):
    conn.request("GET", path, headers=headers)
    answer = conn.getresponse()
    answer.read()
    if answer.status != 200:
        sys.exit(f"http_instructions: {path} answered {answer.status}")
PY
}

# instructions NAME BINARY PORT: prints "static IR" and "cell IR" per request.
instructions() {
  local name=$1 binary=$2 port=$3 token
  token=$("$binary" token create --name bench --role viewer --db "$work/$name.db" | tail -n 1)
  PICKCELL_ADMIN_PASSWORD=bench-password valgrind --tool=callgrind --compress-strings=no \
    --callgrind-out-file="$work/$name.%p.out" "$binary" serve --port "$port" \
    --db "$work/$name.db" --web web/public --speed 1 >"$work/$name.out" 2>"$work/$name.log" &
  server=$!
  for _ in $(seq 300); do
    curl -sf "http://127.0.0.1:$port/api/v1/health" >/dev/null && break
    sleep 0.2
  done
  get "$port" /index.html 50
  get "$port" /api/v1/cell 50 "$token"
  local route path
  for route in static cell; do
    if [ "$route" = static ]; then path=/index.html; else path=/api/v1/cell; fi
    callgrind_control -z "$server" >/dev/null 2>&1
    get "$port" "$path" "$requests" "$token"
    callgrind_control -d "$route" "$server" >/dev/null 2>&1
    local dump
    dump=$(grep -l "^desc: Trigger: dump $route" "$work/$name".*.out.* | tail -n 1)
    awk -v n="$requests" -v r="$route" '/^summary:/ {printf "%s %.0f\n", r, $2 / n}' "$dump"
  done
  kill "$server"
  wait "$server" 2>/dev/null || true
  server=
}

declare -A ir
names=(new)
[ -n "$baseline" ] && names=(old new)
for name in "${names[@]}"; do
  if [ "$name" = old ]; then b=$baseline; p=18385; else b=$bin; p=18386; fi
  while read -r route value; do ir[$name.$route]=$value; done < <(instructions "$name" "$b" "$p")
  label=$([ "$name" = old ] && echo "baseline" || echo "this build")
  printf '%-12s GET /index.html %9s instructions/answer, GET /api/v1/cell %9s\n' \
    "$label" "${ir[$name.static]}" "${ir[$name.cell]}"
done
if [ -n "$baseline" ]; then
  awk -v so="${ir[old.static]}" -v sn="${ir[new.static]}" -v co="${ir[old.cell]}" \
    -v cn="${ir[new.cell]}" 'BEGIN {
    ds = 100 * (sn / so - 1); dc = 100 * (cn / co - 1);
    printf "this build / baseline: static file %+.1f%%, GET /cell %+.1f%% instructions (limit: +5%%)\n", ds, dc;
    if (ds > 5 || dc > 5) { print "ROSE BY MORE THAN 5%"; exit 1 } }'
fi
