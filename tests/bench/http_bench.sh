#!/usr/bin/env bash
# HTTP throughput of pickcell against nginx on the same machine, in one run:
# wrk on loopback against GET /api/v1/cell (authenticated JSON) and a static
# file from pickcell, and the same static file from nginx. Prints requests/s
# and the ratios; the goal is >= 0.7 of nginx.
#
#   tests/bench/http_bench.sh [--baseline OLD_PICKCELL] [--rounds N] [seconds] [connections]
#
# With --baseline, an older pickcell binary runs beside this build (each on its
# own fresh database), and every round measures the two alternately (old, new,
# then new, old: ABBA, so that a drift of the machine's load hits both alike)
# against the same nginx. It prints each round with its new/old ratios, the
# medians, and the change of this build against the baseline: the median of
# the rounds' ratios decides (a fall of more than 5% is flagged, exit 1). Each
# pickcell measurement also gives the server's CPU time per answer (from its
# threads' schedstat), which a loaded machine disturbs less than requests/s;
# on a busy machine, http_instructions.sh counts instructions instead.
#
# GET /cell authenticates with an API token (`pickcell token create`), which
# every version accepts. Installs wrk and nginx with apt-get when missing. Not
# part of CI: the numbers depend on the machine; run it by hand after a
# release build.
set -euo pipefail
cd "$(dirname "$0")/../.."
baseline=
rounds=
while [ $# -gt 0 ]; do
  case "$1" in
    --baseline) baseline=$(realpath "$2"); shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) break ;;
  esac
done
seconds=${1:-10}
connections=${2:-10}
bin=build/release/server/pickcell
[ -x "$bin" ] || scripts/build release
if [ -n "$baseline" ]; then
  [ -x "$baseline" ] || { echo "http_bench: $baseline is not an executable" >&2; exit 2; }
  rounds=${rounds:-3}
else
  rounds=${rounds:-1}
fi

need=()
command -v wrk >/dev/null || need+=(wrk)
command -v nginx >/dev/null || [ -x /usr/sbin/nginx ] || need+=(nginx-light)
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  $SUDO apt-get install -y -q --no-install-recommends "${need[@]}"
fi

work=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null && wait "$pid" 2>/dev/null; done
  [ -f "$work/nginx.pid" ] && kill "$(cat "$work/nginx.pid")" 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT

nginx_port=18182
# start_server NAME BINARY PORT: a server on a fresh database with a viewer
# token for GET /cell in $work/NAME.token.
start_server() {
  local name=$1 binary=$2 port=$3
  "$binary" token create --name bench --role viewer --db "$work/$name.db" | tail -n 1 \
    >"$work/$name.token"
  SPDLOG_LEVEL=${SPDLOG_LEVEL:-info} PICKCELL_ADMIN_PASSWORD=bench-password "$binary" serve \
    --port "$port" --db "$work/$name.db" --web web/public --speed 1 \
    >"$work/$name.out" 2>"$work/$name.log" &
  pids+=($!)
  pid_of[$name]=$!
  for _ in $(seq 100); do
    curl -sf "http://127.0.0.1:$port/api/v1/health" >/dev/null && break
    sleep 0.05
  done
  # A refused token would make wrk time fast 401s.
  if ! curl -sf -o /dev/null -H "Authorization: Bearer $(cat "$work/$name.token")" \
    "http://127.0.0.1:$port/api/v1/cell"; then
    echo "http_bench: $binary does not serve GET /api/v1/cell with the token; its log:" >&2
    cat "$work/$name.log" >&2
    exit 1
  fi
}

declare -A pid_of
names=(new)
declare -A binary=([new]=$bin) port=([new]=18181) label=([new]="this build")
if [ -n "$baseline" ]; then
  names=(old new)
  binary[old]=$baseline
  port[old]=18183
  label[old]="baseline"
fi
for name in "${names[@]}"; do start_server "$name" "${binary[$name]}" "${port[$name]}"; done

cat >"$work/nginx.conf" <<NGINX
worker_processes 2;
pid $work/nginx.pid;
error_log $work/nginx.err;
events { worker_connections 1024; }
http {
  access_log off;
  include /etc/nginx/mime.types;
  server { listen 127.0.0.1:$nginx_port; root $PWD/web/public; etag on; }
}
NGINX
/usr/sbin/nginx -c "$work/nginx.conf"
sleep 0.3

# Requests/s and the request count; "error" when any answer was not 2xx/3xx
# (it would not be this route's rate).
rate_and_count() {
  wrk -t2 -c"$connections" -d"${seconds}s" "$@" |
    awk '/Non-2xx/ {bad = 1} / requests in / {n = $1} /Requests\/sec/ {r = $2}
         END {print bad ? "error 0" : r " " n}'
}
rate() { rate_and_count "$@" | cut -d' ' -f1; }
# CPU time, in ns, that a process's threads have run (schedstat: per thread, ns).
cpu_ns() { cat /proc/"$1"/task/*/schedstat 2>/dev/null | awk '{t += $1} END {printf "%.0f", t}'; }
# measure NAME URL [wrk args...]: "req/s cpu_us_per_request" of server NAME.
# The CPU the server spends per answer hardly depends on how busy the rest of
# the machine is, so it compares builds fairly where req/s is noisy.
measure() {
  local name=$1
  shift
  local before after out
  before=$(cpu_ns "${pid_of[$name]}")
  out=$(rate_and_count "$@")
  after=$(cpu_ns "${pid_of[$name]}")
  awk -v o="$out" -v b="$before" -v a="$after" 'BEGIN {
    split(o, f, " "); printf "%s %.2f\n", f[1], (f[2] > 0 ? (a - b) / 1e3 / f[2] : 0) }'
}
median() { printf '%s\n' "$@" | sort -g | awk '{v[NR] = $1} END {
  print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
size=$(stat -c %s web/public/index.html)
echo "wrk -t2 -c$connections -d${seconds}s on loopback, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg);" \
  "pickcell with 2 I/O threads, nginx with 2 workers; $rounds round(s)"
if [ -n "$baseline" ]; then echo "baseline: $baseline; this build: $bin"; fi

declare -A cells statics cell_cpus static_cpus
nginxs=()
cell_ratios=()
static_ratios=()
for round in $(seq "$rounds"); do
  order=("${names[@]}")
  if [ $((round % 2)) -eq 0 ] && [ ${#names[@]} -eq 2 ]; then order=(new old); fi
  line="round $round:"
  for name in "${order[@]}"; do
    p=${port[$name]}
    read -r c cc < <(measure "$name" -H "Authorization: Bearer $(cat "$work/$name.token")" \
      "http://127.0.0.1:$p/api/v1/cell")
    read -r s sc < <(measure "$name" "http://127.0.0.1:$p/index.html")
    cells[$name]="${cells[$name]:-} $c"
    statics[$name]="${statics[$name]:-} $s"
    cell_cpus[$name]="${cell_cpus[$name]:-} $cc"
    static_cpus[$name]="${static_cpus[$name]:-} $sc"
    line+=" $name cell $c ($cc us), static $s ($sc us);"
  done
  n=$(rate "http://127.0.0.1:$nginx_port/index.html")
  nginxs+=("$n")
  if [ ${#names[@]} -eq 2 ]; then
    # The pair of one round ran back to back: its ratio is the least disturbed
    # by load that changes from round to round.
    read -r rc rs < <(awk -v a="${cells[new]##* }" -v b="${cells[old]##* }" \
      -v c="${statics[new]##* }" -v d="${statics[old]##* }" 'BEGIN { print a / b, c / d }')
    cell_ratios+=("$rc")
    static_ratios+=("$rs")
    line+=" new/old cell $rc, static $rs;"
  fi
  echo "$line nginx static $n"
done

nginx=$(median "${nginxs[@]}")
[ "$rounds" -gt 1 ] && echo "medians of $rounds rounds:"
for name in "${names[@]}"; do
  # shellcheck disable=SC2086  # the lists are space-separated numbers
  cell=$(median ${cells[$name]})
  # shellcheck disable=SC2086
  static=$(median ${statics[$name]})
  eval "cell_$name=$cell static_$name=$static"
  printf '%-48s %12s req/s\n' "pickcell GET /api/v1/cell (token), ${label[$name]}" "$cell"
  printf '%-48s %12s req/s\n' "pickcell GET /index.html ($size B), ${label[$name]}" "$static"
  # shellcheck disable=SC2086
  eval "cell_cpu_$name=$(median ${cell_cpus[$name]}) static_cpu_$name=$(median ${static_cpus[$name]})"
  printf '%-48s %12s us CPU/request\n' "  GET /api/v1/cell, ${label[$name]}" "$(eval echo "\$cell_cpu_$name")"
  printf '%-48s %12s us CPU/request\n' "  GET /index.html, ${label[$name]}" "$(eval echo "\$static_cpu_$name")"
done
printf '%-48s %12s req/s\n' "nginx    GET /index.html ($size B)" "$nginx"
# shellcheck disable=SC2154  # cell_new, static_new (and _old) are set by eval above
awk -v a="$static_new" -v b="$nginx" -v c="$cell_new" 'BEGIN {
  printf "static file: pickcell / nginx = %.2f (goal >= 0.70)\n", a / b;
  printf "GET /cell:   pickcell / nginx static = %.2f\n", c / b }'
if [ -n "$baseline" ]; then
  # shellcheck disable=SC2154
  awk -v co="$cell_old" -v cn="$cell_new" -v so="$static_old" -v sn="$static_new" 'BEGIN {
    printf "this build / baseline, ratio of the medians: GET /cell %+.1f%%, static file %+.1f%%\n",
      100 * (cn / co - 1), 100 * (sn / so - 1) }'
  # shellcheck disable=SC2154
  awk -v co="$cell_cpu_old" -v cn="$cell_cpu_new" -v so="$static_cpu_old" -v sn="$static_cpu_new" 'BEGIN {
    printf "this build / baseline, server CPU per request (medians): GET /cell %+.1f%%, static file %+.1f%%\n",
      100 * (cn / co - 1), 100 * (sn / so - 1) }'
  awk -v rc="$(median "${cell_ratios[@]}")" -v rs="$(median "${static_ratios[@]}")" 'BEGIN {
    dc = 100 * (rc - 1); ds = 100 * (rs - 1);
    printf "this build / baseline, median of the rounds: GET /cell %+.1f%%, static file %+.1f%% (limit: -5%%)\n", dc, ds;
    if (dc < -5 || ds < -5) { print "FELL BY MORE THAN 5%"; exit 1 } }'
fi
