#!/bin/sh
# Frame time of `textura bench render` on the issue-3 floor scene against Mesa's llvmpipe
# (OSMesa, LP_NUM_THREADS=2) rendering the same state, measured in one run, interleaved
# (this machine is shared: alternating the two keeps slow spells from favouring either).
#
# The GL side is the scene itself, written by `textura export-gl` at each size.
#
#   sudo apt-get install libosmesa6-dev
#   sh bench/render_vs_llvmpipe.sh [rounds]     # prints the medians over the rounds and the ratio
set -e
rounds=${1:-5}
textura=${TEXTURA:-target/release/textura}
median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
for n in 512 1024 2048; do
    floor=/tmp/rvl_floor_$n
    "$textura" export-gl scenes/bench_floor.toml --set output.width=$n --set output.height=$n \
        -o "$floor.c" > /dev/null
    cc -O2 "$floor.c" -o "$floor" -lOSMesa -lGL
    : > /tmp/rvl_t; : > /tmp/rvl_m
    for r in $(seq "$rounds"); do
        "$textura" bench render scenes/bench_floor.toml --frames 20 --threads 2 \
            --set output.width=$n --set output.height=$n | tail -1 | awk '{print $1}' >> /tmp/rvl_t
        LP_NUM_THREADS=2 "$floor" 20 | grep 'ms/frame' | awk '{print $1}' >> /tmp/rvl_m
    done
    t=$(median < /tmp/rvl_t); m=$(median < /tmp/rvl_m)
    echo "$n x $n: textura $t ms/frame, llvmpipe $m ms/frame, textura/llvmpipe $(echo "$t $m" | awk '{printf "%.2f", $1/$2}')"
done
