#!/usr/bin/env bash
# Fuzzes the scene and sample parsers with libFuzzer (Debian's clang) for a bounded time:
#   bash scripts/fuzz.sh [SECONDS]        (default 60; builds into build-fuzz/)
# Seeds: the models, the test data and the malformed corpus (tests/data/bad/). Findings (crash-*,
# leak-*, timeout-*) land in build-fuzz/findings/; fix them and add them to tests/data/bad/.
# Not part of the normal build or of CTest; installs clang with apt-get if it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
if ! command -v clang++ >/dev/null; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends clang
fi
bash scripts/install-deps.sh >/dev/null
out=build-fuzz
mkdir -p "$out/obj" "$out/corpus" "$out/findings"
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer-no-link,address,undefined -Iinclude -I/usr/include/eigen3
       -I/usr/include/suitesparse -DNDEBUG)
objects=()
for src in $(ls src/*/*.cpp | grep -v '^src/app/'); do
  obj="$out/obj/$(echo "$src" | tr / _).o"
  if [ ! -f "$obj" ] || [ "$src" -nt "$obj" ]; then
    echo "fuzz.sh: compiling $src"
    clang++ "${flags[@]}" -c "$src" -o "$obj" &
    while [ "$(jobs -r | wc -l)" -ge "${WETGRAIN_JOBS:-2}" ]; do sleep 0.2; done
  fi
  objects+=("$obj")
done
wait
clang++ "${flags[@]}" -fsanitize=fuzzer tests/fuzz/fuzz_parsers.cpp "${objects[@]}" -o "$out/fuzz_parsers" \
  -lsundials_cvode -lsundials_nvecserial -lsundials_sunmatrixsparse -lsundials_sunlinsolklu -lklu \
  -lboost_program_options
# Seeds: byte 0 chooses the parser (even: scene, odd: sample).
for f in models/*.ini bench/*.ini bench/scenes/*.ini tests/data/*.ini tests/data/bad/scenes/*.ini; do
  { printf '\x00'; cat "$f"; } > "$out/corpus/scene_$(echo "$f" | tr / _)"
done
for f in tests/data/*.sample bench/scenes/*.sample tests/data/bad/samples/*.sample; do
  { printf '\x01'; cat "$f"; } > "$out/corpus/sample_$(echo "$f" | tr / _)"
done
cd "$out"
ASAN_OPTIONS=detect_leaks=1 ./fuzz_parsers -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 \
  -timeout=5 -artifact_prefix=findings/ -print_final_stats=1 corpus
echo "fuzz.sh: no finding in $seconds s (corpus: $(ls corpus | wc -l) inputs in $out/corpus)"
