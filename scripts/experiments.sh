#!/usr/bin/env bash
# Reruns the measurements behind docs/results.md: datasets from the twin, then `evaluate`.
# Usage: scripts/experiments.sh [OUT_DIR]   (default target/experiments; about 15 minutes, most of it the neural network and section V)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/experiments}
mkdir -p "$out"
cargo build --release -q
M=target/release/motordiag

run() { # name, dataset flags..., -- evaluate flags...
    local name=$1; shift
    local ds=() ev=()
    while [ $# -gt 0 ] && [ "$1" != "--" ]; do ds+=("$1"); shift; done
    shift
    ev=("$@")
    echo "== $name: dataset ${ds[*]}; evaluate ${ev[*]}"
    $M dataset -o "$out/$name" -q "${ds[@]}"
    $M evaluate "$out/$name/manifest.csv" -q "${ev[@]}" > "$out/$name.txt"
}

# A. The paper's setting: r_f fixed at 0.2 ohm, 0.1 % noise.
run A-paper --fault-resistances-ohm 0.2 --noise-pct 0.1 --seeds 5 -- \
    --features ami,physics --splits cv,supply
# A-nn. The paper's four classifiers of Table 1 (the wide neural network included) on A's logs.
echo "== A-nn: evaluate A-paper with svm,nn,knn,lda"
$M evaluate "$out/A-paper/manifest.csv" -q --features ami,physics --splits cv,supply \
    --classifiers svm,nn,knn,lda > "$out/A-nn.txt"
# B. 0.5 % noise, r_f pooled over 0.2, 1, 5 ohm (the built-in model's grid).
run B-pooled --seeds 3 -- --features ami,physics --splits cv,supply,rf
# C. The detection target: 0.5 % noise, r_f <= 2 ohm, unseen supply frequencies.
run C-detect --fault-resistances-ohm 0.2,1,2 --seeds 5 -- --features physics,all --splits supply
# D. mu classes at fixed r_f = 0.2 ohm, 0.5 % noise, unseen supply frequencies.
run D-fixed-rf --fault-resistances-ohm 0.2 --seeds 8 -- --features ami,physics,all --splits supply
# N. Held-out noise level.
run N-noise --fault-resistances-ohm 0.2 --noise-pct 0.1,0.5,1 --seeds 3 -- \
    --features ami,physics,all --splits cv,noise
# U. Supply unbalance (angle spread over the circle) in training and test.
run U-unbalance --unbalance-pct 0,0.5,1,2 --fault-resistances-ohm 0.2 --seeds 3 -- \
    --features physics,all --classifiers svm,tree --splits cv,supply
# E. Trained on a balanced supply (B), tested on unbalanced supplies.
echo "== E-unbalance-test: train on B, test on unbalance 0/0.5/1/2 %"
$M dataset -o "$out/E-test" -q --unbalance-pct 0,0.5,1,2 --fault-resistances-ohm 0.2 \
    --seeds 2 --seed-offset 1000
$M evaluate "$out/B-pooled/manifest.csv" --test "$out/E-test/manifest.csv" -q \
    --features physics,all --classifiers svm > "$out/E-unbalance-test.txt"
# V. Phase voltages beside the currents: supply unbalance 0-2 %, faults on any phase (docs/results.md V;
# the full figures there use --seeds 2 and r_f 0.2,2 ohm, about 20 minutes of evaluate).
run V-voltages --with-voltages --supply-hz 30,35,40,45,50 --fault-fractions 0,0.005,0.05 \
    --fault-resistances-ohm 0.2 --fault-phases a,b,c --unbalance-pct 0,0.5,1,2 --seeds 1 \
    --duration-s 10 -- --features physics,voltage --classifiers svm --splits cv
echo "results in $out/*.txt"
