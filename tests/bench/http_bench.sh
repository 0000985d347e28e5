#!/usr/bin/env bash
# HTTP throughput of pickcell against nginx on the same machine, in one run:
# wrk on loopback against GET /api/v1/cell (authenticated JSON) and a static
# file from pickcell, and the same static file from nginx. Prints requests/s
# and the ratios; the goal is >= 0.7 of nginx.
#
#   tests/bench/http_bench.sh [seconds] [connections]
#
# Installs wrk and nginx with apt-get when missing. Not part of CI: the numbers
# depend on the machine; run it by hand after a release build.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-10}
connections=${2:-10}
bin=build/release/server/pickcell
[ -x "$bin" ] || scripts/build release

need=()
command -v wrk >/dev/null || need+=(wrk)
command -v nginx >/dev/null || [ -x /usr/sbin/nginx ] || need+=(nginx-light)
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  $SUDO apt-get install -y -q --no-install-recommends "${need[@]}"
fi

work=$(mktemp -d)
cleanup() {
  [ -n "${server_pid:-}" ] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
  [ -f "$work/nginx.pid" ] && kill "$(cat "$work/nginx.pid")" 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT

port=18181
nginx_port=18182
# An API client's credential: a token made with the CLI (the login answer
# holds only the CSRF token; the session's secret works only as the cookie).
token=$("$bin" token create --name http-bench --role viewer --db "$work/bench.db" | tail -n 1)
SPDLOG_LEVEL=${SPDLOG_LEVEL:-info} PICKCELL_ADMIN_PASSWORD=bench-password "$bin" serve --port $port --db "$work/bench.db" \
  --web web/public --speed 1 >"$work/server.out" 2>"$work/server.log" &
server_pid=$!
for _ in $(seq 100); do curl -sf "http://127.0.0.1:$port/api/v1/health" >/dev/null && break; sleep 0.05; done
# wrk counts any answer: make sure these are 200s, not 401s.
curl -sf -H "Authorization: Bearer $token" "http://127.0.0.1:$port/api/v1/cell" >/dev/null ||
  { echo "http_bench: the server refuses the API token" >&2; exit 1; }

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

rate() { wrk -t2 -c"$connections" -d"${seconds}s" "$@" | awk '/Requests\/sec/ {print $2}'; }
echo "wrk -t2 -c$connections -d${seconds}s on loopback, $(nproc) cores; pickcell with 2 I/O threads, nginx with 2 workers"
cell=$(rate -H "Authorization: Bearer $token" "http://127.0.0.1:$port/api/v1/cell")
static=$(rate "http://127.0.0.1:$port/index.html")
nginx=$(rate "http://127.0.0.1:$nginx_port/index.html")
size=$(stat -c %s web/public/index.html)
printf '%-38s %12s req/s\n' "pickcell GET /api/v1/cell (Bearer)" "$cell"
printf '%-38s %12s req/s\n' "pickcell GET /index.html ($size B)" "$static"
printf '%-38s %12s req/s\n' "nginx    GET /index.html ($size B)" "$nginx"
awk -v a="$static" -v b="$nginx" -v c="$cell" 'BEGIN {
  printf "static file: pickcell / nginx = %.2f (goal >= 0.70)\n", a / b;
  printf "GET /cell:   pickcell / nginx static = %.2f\n", c / b }'
