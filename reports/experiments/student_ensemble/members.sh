# The ensembles' members, by recipe and seed: M[n0]..M[n3] (main's recipe), M[h0]..M[h3] (the steeper hills; h1 and h2
# are the AVX-512 reruns h1x and h2x). Sourced by loo.sh and pairs.sh.
S=reports/experiments/student_finetune_std; H=reports/experiments/student_finetune_hills
declare -A M
M[n0]=$S/student_seed0/model; M[n1]=$S/student_seed1/model; M[n2]=$S/student_seed2/model; M[n3]=$S/student_seed3/model
M[h0]=$H/student_seed0/model; M[h1]=$H/avx512/student_seed1/model; M[h2]=$H/avx512/student_seed2/model; M[h3]=$H/student_seed3/model
