#!/bin/bash
# usage: run_all.sh BAGNOLD_EXE OUTDIR [SCENEDIR]: every scene of SCENEDIR (default: the current
# directory, after `python3 make_scenes.py`) on 1 and 2 threads, final state in OUTDIR/<scene>.t<T>.h5
exe=$1; out=$2; dir=${3:-.}; mkdir -p $out
for s in $dir/*.toml; do
  b=$(basename $s .toml)
  for t in 1 2; do
    $exe run $s --out $out/$b.t$t.h5 --summary $out/$b.t$t.json --threads $t --quiet || echo "FAIL $b $t"
  done
done
