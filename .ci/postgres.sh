# A throwaway PostgreSQL cluster for the tests, sourced by .ci/run: `pg_start` installs Debian's
# postgresql if no initdb is found, creates a cluster in a temporary folder owned by the postgres
# user (PostgreSQL refuses to run as root), listening on 127.0.0.1 on a free port with its socket
# in that folder, and exports LUGDEM_TEST_POSTGRES_URL and LUGDEM_REQUIRE_POSTGRES=1; `pg_stop`
# stops it and removes the folder. It also exports LUGDEM_TEST_POSTGRES_RESTART, the command
# restarting the cluster, for the test of a database restart.

pg_bin() {
  ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1
}

# Runs a command as the postgres user when we are root, as ourselves otherwise.
pg_as() {
  if [ "$(id -u)" = 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi
}

# The command restarting the cluster in $2 (binaries in $1, port $3).
pg_restart_command() {
  local prefix=""
  if [ "$(id -u)" = 0 ]; then prefix="runuser -u postgres -- "; fi
  echo "${prefix}$1/pg_ctl -D $2/data -l $2/server.log -w -m fast \
-o '-c listen_addresses=127.0.0.1 -p $3 -k $2 -c fsync=off -c max_connections=300' restart >/dev/null"
}

pg_start() {
  local bin port
  bin="$(pg_bin)"
  if [ -z "$bin" ] || [ ! -x "$bin/initdb" ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql >/dev/null
    bin="$(pg_bin)"
  fi
  PG_DIR="$(mktemp -d /tmp/lugdem-pg.XXXXXX)"
  if [ "$(id -u)" = 0 ]; then chown postgres "$PG_DIR"; fi
  port="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
  pg_as "$bin/initdb" -D "$PG_DIR/data" -A trust -U lugdem >"$PG_DIR/initdb.log" 2>&1 \
    || { cat "$PG_DIR/initdb.log"; return 1; }
  pg_as "$bin/pg_ctl" -D "$PG_DIR/data" -l "$PG_DIR/server.log" -w \
    -o "-c listen_addresses=127.0.0.1 -p $port -k $PG_DIR -c fsync=off -c max_connections=300" \
    start >/dev/null || { cat "$PG_DIR/server.log"; return 1; }
  PG_CTL="$bin/pg_ctl"
  export LUGDEM_TEST_POSTGRES_URL="postgres://lugdem@127.0.0.1:$port/postgres"
  export LUGDEM_REQUIRE_POSTGRES=1
  # for tests/db_restart.rs: a fast restart, which drops every connection
  export LUGDEM_TEST_POSTGRES_RESTART="$(pg_restart_command "$bin" "$PG_DIR" "$port")"
  echo "PostgreSQL $("$bin/postgres" --version | awk '{print $3}') on 127.0.0.1:$port ($PG_DIR)"
}

pg_stop() {
  if [ -n "${PG_DIR:-}" ] && [ -d "$PG_DIR/data" ]; then
    pg_as "$PG_CTL" -D "$PG_DIR/data" -m fast stop >/dev/null 2>&1 || true
    rm -rf "$PG_DIR"
  fi
}
