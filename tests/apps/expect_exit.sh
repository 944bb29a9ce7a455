#!/usr/bin/env bash
# expect_exit.sh CODE CMD [ARGS...]: runs CMD and fails unless it exits with CODE.
want=$1; shift
"$@"; got=$?
if [[ $got -ne $want ]]; then echo "expected exit $want, got $got: $*" >&2; exit 1; fi
