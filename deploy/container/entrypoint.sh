#!/bin/sh
# The container's entry point (deploy/container/Dockerfile; docs/deploy.md "The image"):
#   entrypoint.sh master [ARG...]   slabfarm master, configured from the environment below
#   entrypoint.sh worker [ARG...]   slabfarm worker, likewise
#   entrypoint.sh ANYTHING...       slabfarm ANYTHING... (render, submit, status, --version, ...)
# ARGs after the role are appended to the command line as given.
#
# master: SLABFARM_BIND (default tcp://0.0.0.0:7450), SLABFARM_SPOOL (/var/lib/slabfarm/spool,
#   the volume), SLABFARM_OUTPUT_ROOT (colon-separated folders; default the master's own,
#   SPOOL/outputs), SLABFARM_KEY + SLABFARM_AUTHORIZED (mounted key files: --key/--authorized),
#   SLABFARM_INSECURE=1 (--insecure: no keys on a non-loopback bind, or a token-less HTTP),
#   SLABFARM_HTTP (ADDR:PORT of the monitor and /metrics), SLABFARM_HTTP_TOKEN (its bearer
#   token file), SLABFARM_SHADER_PATH (read by slabfarm itself), SLABFARM_MASTER_ARGS (more
#   options, split at spaces).
# worker: SLABFARM_MASTER (required: tcp://HOST:PORT), SLABFARM_KEY + SLABFARM_MASTER_KEY
#   (mounted: this worker's .key and the master's .pub), SLABFARM_WORKER_ID (default
#   slabfarm's HOSTNAME-PID), SLABFARM_THREADS, SLABFARM_CACHE (/var/cache/slabfarm/bundles),
#   SLABFARM_WORKER_ARGS (more options, split at spaces).
# SLABFARM_DRY_RUN=1 prints the command, one argument per line, instead of running it (the
# test's view, tests/farm/test_container.py). SLABFARM_BIN names the binary (/usr/bin/slabfarm).
# A key file that is named but missing fails here, in one line naming the variable and file:
# a mount that did not happen must not turn into a keyless daemon.
set -eu
set -f  # the *_ARGS words are split at spaces, never globbed

bin=${SLABFARM_BIN:-/usr/bin/slabfarm}

fail() {
  echo "slabfarm-entrypoint: error: $*" >&2
  exit 2
}

# need_file VAR: the file VAR names exists and is readable.
need_file() {
  eval "path=\${$1}"
  [ -r "$path" ] || fail "$1=$path: no such readable file (is the secret mounted?)"
}

role=${1:-}
[ $# -gt 0 ] && shift
extra=$#  # the caller's own arguments, moved behind the generated ones below

case $role in
  master)
    set -- "$@" master --bind "${SLABFARM_BIND:-tcp://0.0.0.0:7450}" --spool "${SLABFARM_SPOOL:-/var/lib/slabfarm/spool}"
    if [ -n "${SLABFARM_OUTPUT_ROOT:-}" ]; then
      old_ifs=$IFS; IFS=:
      for root in $SLABFARM_OUTPUT_ROOT; do
        [ -n "$root" ] && set -- "$@" --output-root "$root"
      done
      IFS=$old_ifs
    fi
    if [ -n "${SLABFARM_KEY:-}" ] || [ -n "${SLABFARM_AUTHORIZED:-}" ]; then
      [ -n "${SLABFARM_KEY:-}" ] || fail "SLABFARM_AUTHORIZED is set but SLABFARM_KEY is not (the master needs both)"
      [ -n "${SLABFARM_AUTHORIZED:-}" ] || fail "SLABFARM_KEY is set but SLABFARM_AUTHORIZED is not (the master needs both)"
      need_file SLABFARM_KEY
      need_file SLABFARM_AUTHORIZED
      set -- "$@" --key "$SLABFARM_KEY" --authorized "$SLABFARM_AUTHORIZED"
    fi
    if [ -n "${SLABFARM_HTTP:-}" ]; then
      set -- "$@" --http "$SLABFARM_HTTP"
      if [ -n "${SLABFARM_HTTP_TOKEN:-}" ]; then
        need_file SLABFARM_HTTP_TOKEN
        set -- "$@" --http-token "$SLABFARM_HTTP_TOKEN"
      fi
    fi
    [ "${SLABFARM_INSECURE:-0}" = 1 ] && set -- "$@" --insecure
    # shellcheck disable=SC2086
    [ -n "${SLABFARM_MASTER_ARGS:-}" ] && set -- "$@" $SLABFARM_MASTER_ARGS
    ;;
  worker)
    [ -n "${SLABFARM_MASTER:-}" ] || fail "SLABFARM_MASTER is not set (the master's endpoint, tcp://HOST:PORT)"
    set -- "$@" worker --master "$SLABFARM_MASTER" --cache "${SLABFARM_CACHE:-/var/cache/slabfarm/bundles}"
    if [ -n "${SLABFARM_KEY:-}" ] || [ -n "${SLABFARM_MASTER_KEY:-}" ]; then
      [ -n "${SLABFARM_KEY:-}" ] || fail "SLABFARM_MASTER_KEY is set but SLABFARM_KEY is not (the worker needs both)"
      [ -n "${SLABFARM_MASTER_KEY:-}" ] || fail "SLABFARM_KEY is set but SLABFARM_MASTER_KEY is not (the worker needs both)"
      need_file SLABFARM_KEY
      need_file SLABFARM_MASTER_KEY
      set -- "$@" --key "$SLABFARM_KEY" --master-key "$SLABFARM_MASTER_KEY"
    fi
    [ -n "${SLABFARM_WORKER_ID:-}" ] && set -- "$@" --id "$SLABFARM_WORKER_ID"
    [ -n "${SLABFARM_THREADS:-}" ] && set -- "$@" --threads "$SLABFARM_THREADS"
    # shellcheck disable=SC2086
    [ -n "${SLABFARM_WORKER_ARGS:-}" ] && set -- "$@" $SLABFARM_WORKER_ARGS
    ;;
  "")
    fail "a role is required: master, worker, or a slabfarm subcommand (e.g. --version)"
    ;;
  *)
    set -- "$@" "$role"
    ;;
esac

# Rotate the caller's arguments from the front to the end.
while [ "$extra" -gt 0 ]; do
  set -- "$@" "$1"
  shift
  extra=$((extra - 1))
done

if [ "${SLABFARM_DRY_RUN:-0}" = 1 ]; then
  printf '%s\n' "$bin" "$@"
  exit 0
fi
exec "$bin" "$@"
