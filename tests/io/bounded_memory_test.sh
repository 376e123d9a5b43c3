#!/bin/sh
# Bounded memory (issue 14): a hostile input is rejected before any large allocation. Each tool
# runs under `ulimit -v` set to what it needs on a tiny valid input (found here by bisection, so
# the bound follows this machine's shared libraries and thread count) plus twice the input file
# plus a fixed margin. Before the fix these inputs needed ~40x the file (eval_ate: format
# detection split a 20 MB file of `a` lines into ~800 MB of line views) or died of
# std::bad_alloc (a PLY header declaring 10^12 faces): exit 134, SIGABRT.
# Asserts exit code 2 (bad input), the file named on stderr, and no signal.
# usage: bounded_memory_test.sh EVAL_ATE EVAL_COMPLETENESS WORK_DIR
set -u
eval_ate=$1
eval_completeness=$2
work=$3
margin_kb=65536  # 64 MiB on top of the tiny-input bound and 2x the file

rm -rf "$work"
mkdir -p "$work" || exit 1
cd "$work" || exit 1
failures=0

# Smallest `ulimit -v` (KiB, within 4 MiB) under which "$@" exits 0; 0 when even 4 GiB fails.
min_vmem_kb() {
  lo=4096
  hi=4194304
  if ! sh -c "ulimit -v $hi; exec \"\$@\"" sh "$@" >/dev/null 2>&1; then
    echo 0
    return
  fi
  while [ $((hi - lo)) -gt 4096 ]; do
    mid=$(((lo + hi) / 2))
    if sh -c "ulimit -v $mid; exec \"\$@\"" sh "$@" >/dev/null 2>&1; then hi=$mid; else lo=$mid; fi
  done
  echo "$hi"
}

# expect_bad_input NAME LIMIT_KB FILE_NAMED COMMAND...
expect_bad_input() {
  name=$1
  limit=$2
  named=$3
  shift 3
  sh -c "ulimit -v $limit; exec \"\$@\"" sh "$@" >"$name.out" 2>"$name.err"
  rc=$?
  if [ "$rc" -ne 2 ]; then
    echo "FAIL $name: exit code $rc (expected 2; >128 is a signal) under ulimit -v $limit KiB"
    cat "$name.err"
    failures=$((failures + 1))
  elif ! grep -q "$named" "$name.err"; then
    echo "FAIL $name: stderr does not name $named:"
    cat "$name.err"
    failures=$((failures + 1))
  else
    echo "ok   $name: exit 2 under ulimit -v $limit KiB: $(head -c 300 "$name.err")"
  fi
}

size_kb() { echo $((($(wc -c <"$1") + 1023) / 1024)); }

# ---- inputs ----
printf '1.0 0 0 0 0 0 0 1\n2.0 0.1 0 0 0 0 0 1\n3.0 0.2 0 0 0 0 0 1\n' >gt.txt
yes a | head -c 20000000 >a.txt  # ~20 MB of the line `a`
xyz='property float x\nproperty float y\nproperty float z\n'
printf "ply\nformat ascii 1.0\nelement vertex 3\n${xyz}element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n" >tri.ply
# The issue's binary PLY: a face count of 10^12 in a file of a few hundred bytes.
{
  printf "ply\nformat binary_little_endian 1.0\nelement vertex 3\n${xyz}element face 1000000000000\nproperty list uchar int vertex_indices\nend_header\n"
  head -c 49 /dev/zero
} >big_face.ply
# Within the 2^31 - 1 record limit but far beyond the bytes: caught by the size check.
{
  printf "ply\nformat binary_little_endian 1.0\nelement vertex 3\n${xyz}element face 2000000000\nproperty list uchar int vertex_indices\nend_header\n"
  head -c 49 /dev/zero
} >face_2e9.ply
printf "ply\nformat ascii 1.0\nelement vertex 100000000\n${xyz}end_header\n0 0 0\n" >vertex_1e8.ply
printf "ply\nformat ascii 1.0\nelement vertex 4000000000\n${xyz}end_header\n0 0 0\n" >big_vertex.ply
printf "ply\nformat ascii 1.0\nelement vertex 3\n${xyz}element face 9223372036854775807\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n" >big_face_ascii.ply

# ---- the tools' bound on tiny valid inputs ----
ate_base=$(min_vmem_kb "$eval_ate" --gt gt.txt --est gt.txt --out base_ate)
ec_base=$(min_vmem_kb "$eval_completeness" --rec tri.ply --gt tri.ply --out base_ec)
echo "tiny-input bounds: eval_ate $ate_base KiB, eval_completeness $ec_base KiB"
if [ "$ate_base" -eq 0 ] || [ "$ec_base" -eq 0 ]; then
  echo "FAIL: a tool does not run on a tiny valid input even under 4 GiB"
  exit 1
fi

# ---- hostile inputs ----
ate_limit=$((ate_base + 2 * $(size_kb a.txt) + margin_kb))
expect_bad_input ate_detect "$ate_limit" a.txt "$eval_ate" --gt gt.txt --est a.txt --out o_detect
expect_bad_input ate_tum "$ate_limit" a.txt "$eval_ate" --gt gt.txt --est a.txt --est_format tum --out o_tum
expect_bad_input ate_euroc "$ate_limit" a.txt "$eval_ate" --gt gt.txt --est a.txt --est_format euroc --out o_euroc
expect_bad_input ate_kitti "$ate_limit" a.txt "$eval_ate" --gt gt.txt --est a.txt --est_format kitti --out o_kitti
for ply in big_face.ply face_2e9.ply vertex_1e8.ply big_vertex.ply big_face_ascii.ply; do
  ec_limit=$((ec_base + 2 * $(size_kb $ply) + margin_kb))
  expect_bad_input "ec_$ply" "$ec_limit" "$ply" "$eval_completeness" --rec "$ply" --gt tri.ply --out "o_$ply"
done

if [ "$failures" -ne 0 ]; then
  echo "$failures case(s) failed"
  exit 1
fi
echo "all bounded-memory cases passed"
