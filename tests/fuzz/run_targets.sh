# Sourced by the fuzz scripts: runs each built libFuzzer target OUT/<target>_fuzz on its corpus
# OUT/corpus_<target> for SECONDS, prints libFuzzer's final stats line per target, and sets
# fuzz_status to 1 when a target crashed (its artifacts and log stay in OUT).
#   run_fuzz_targets OUT SECONDS TARGET...
run_fuzz_targets() {
  local out=$1 seconds=$2 target log
  shift 2
  fuzz_status=0
  for target in "$@"; do
    log="$out/${target}_fuzz.log"
    if ! "$out/${target}_fuzz" "$out/corpus_$target" -max_total_time="$seconds" -max_len=200000 -rss_limit_mb=2048 \
         -artifact_prefix="$out/${target}_" > "$log" 2>&1; then
      echo "$target: CRASH, see $log"; fuzz_status=1
    fi
    echo "$target: $(grep -E '^(#[0-9]+|Done)' "$log" | tail -1)"
  done
}
