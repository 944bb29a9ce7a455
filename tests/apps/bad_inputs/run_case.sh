#!/usr/bin/env bash
# run_case.sh CASES NAME LCTRACK SOURCE_DIR FIXTURE_DIR SCRATCH_DIR: runs one
# case of the bad-input catalogue (cases.tsv) and fails unless it behaves.
#
# A case line is five TAB-separated fields:
#   name  exit  words  paths  command
# - exit: the exit code expected (0 for the valid controls);
# - words: " | "-separated texts the command's stderr must contain (the file
#   and the field, and what was expected), or "-";
# - paths: space-separated paths that must NOT exist after the command (globs
#   allowed, e.g. {out}/*.tmp.*); "+PATH" must exist instead; "-" for none;
# - command: run by bash, with {lctrack} (the binary), {src} (the source
#   tree), {fx} (the shared fixtures of make_fixtures.py, never written to),
#   {tmp} (a fresh scratch directory of this case) and {out} ({tmp}/out, not
#   created).
# A crash (a signal) or a run longer than 120 s (a hang) fails whatever the
# case says.
set -u
cases=$1 name=$2 lctrack=$3 src=$4 fx=$5 scratch=$6
line=$(awk -F'\t' -v n="$name" '$1 == n && !/^#/ { print; exit }' "$cases")
IFS=$'\t' read -r _ want words paths command <<<"$line"
if [[ -z $line || -z ${command:-} ]]; then echo "$cases: case $name: expected 5 TAB-separated fields" >&2; exit 1; fi
tmp=$scratch/$name
rm -rf "$tmp" && mkdir -p "$tmp"
sub() {
  local t=$1
  t=${t//\{lctrack\}/$lctrack}; t=${t//\{src\}/$src}; t=${t//\{fx\}/$fx}
  t=${t//\{out\}/$tmp/out}; t=${t//\{tmp\}/$tmp}
  printf '%s' "$t"
}
command=$(sub "$command")
timeout 120 bash -c "$command" >"$tmp/stdout" 2>"$tmp/stderr"
got=$?
echo "command: $command"
echo "exit: $got"
echo "stderr:"; cat "$tmp/stderr"
errors=()
if [[ $got -eq 124 ]]; then
  errors+=("still running after 120 s (a hang)")
elif [[ $got -ge 128 ]]; then
  errors+=("crashed (exit $got: signal $((got - 128)))")
elif [[ $got -ne $want ]]; then
  errors+=("exit $got, expected $want")
fi
if [[ $words != "-" ]]; then
  rest=$words
  while [[ -n $rest ]]; do
    w=${rest%% | *}
    [[ $rest == *" | "* ]] && rest=${rest#* | } || rest=
    w=$(sub "$w")
    grep -qF -- "$w" "$tmp/stderr" || errors+=("stderr lacks '$w'")
  done
fi
if [[ $paths != "-" ]]; then
  for p in $(sub "$paths"); do
    if [[ $p == +* ]]; then
      compgen -G "${p#+}" >/dev/null || errors+=("${p#+} does not exist (expected it)")
    elif compgen -G "$p" >/dev/null; then
      errors+=("$(compgen -G "$p" | tr '\n' ' ')exists (expected nothing there after the command)")
    fi
  done
fi
if [[ ${#errors[@]} -gt 0 ]]; then
  printf 'FAIL %s:' "$name"; printf ' %s;' "${errors[@]}"; echo
  exit 1
fi
echo "ok $name"
