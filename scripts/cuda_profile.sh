#!/usr/bin/env bash
# Nsight Compute profiles of the selective-scan kernels on a GPU machine, run after
# scripts/cuda_device_run.sh has built build-gpu/mdqn there. Each profile catches the first launch
# of one kernel inside `mdqn bench scan --device cuda --quick` and writes its details page
# (speed of light, occupancy, launch statistics, warp stall reasons) to $OUT/ncu_<name>.txt.
# Usage: bash scripts/cuda_profile.sh [name:kernel-regex ...]
#   default: the chunked forward at (16,2048,4096,16), and the sequential forward, the backward and
#   its reduction at the RL shape (64,256,8,32), the bench's first shapes.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${OUT:-$root/out-gpu}"
bin="${MDQN_BIN:-$root/build-gpu/mdqn}"
mkdir -p "$out"
ncu="$(command -v ncu || ls /usr/local/cuda*/bin/ncu /opt/nvidia/nsight-compute/*/ncu 2>/dev/null | head -1)"
if [[ -z "$ncu" ]]; then
  echo "ncu not found on this machine (looked in PATH, /usr/local/cuda*/bin, /opt/nvidia/nsight-compute)"
  ls -d /usr/local/cuda*/bin 2>&1 | head -3
  exit 0
fi
"$ncu" --version | tail -1
[[ -x "$bin" ]] || { echo "no $bin: run scripts/cuda_device_run.sh bench first"; exit 1; }
profiles=("$@")
((${#profiles[@]})) || profiles=("chunked:scan_fwd_chunked" "seqfwd:scan_fwd_kernel" "bwd:scan_bwd_kernel"
                                 "reduce:reduce_partials")
for spec in "${profiles[@]}"; do
  name="${spec%%:*}"; regex="${spec#*:}"
  # The bench's floor rows run first at (1,8,8,32) (--quick: 3 + 3 x 50 calls each of fwd, fwd with
  # its autograd node, and fwd+bwd); skip their launches of the sequential kernels to reach the RL
  # shape's.
  skip=0; [[ "$regex" == scan_fwd_kernel ]] && skip=459; [[ "$regex" == scan_bwd_kernel || "$regex" == reduce_partials ]] && skip=153
  # --kill: the bench stops once its kernel is profiled (the rest of it would run under ncu).
  timeout 120 "$ncu" --set full --kill yes --kernel-name "regex:$regex" --launch-skip "$skip" --launch-count 1 \
    -f -o "$out/ncu_$name" "$bin" bench scan --device cuda --quick >"$out/ncu_${name}_run.log" 2>&1
  echo "ncu $name rc=$?"
  if [[ -f "$out/ncu_$name.ncu-rep" ]]; then
    "$ncu" --import "$out/ncu_$name.ncu-rep" --page details >"$out/ncu_$name.txt" 2>&1
    # Warp stall reasons (cycles per issued instruction), which the details page only summarizes.
    "$ncu" --import "$out/ncu_$name.ncu-rep" --page raw 2>&1 |
      grep -E "smsp__average_warps_issue_stalled_[a-z_]+_per_issue_active.ratio|l1tex__data_pipe_lsu_wavefronts_mem_shared.sum |l1tex__data_bank_conflicts_pipe_lsu_mem_shared.sum |l1tex__throughput.avg.pct|l1tex__t_sectors_pipe_lsu_mem_global_op_ld.sum |l1tex__t_requests_pipe_lsu_mem_global_op_ld.sum |sm__pipe_[a-z_]+_cycles_active.avg.pct_of_peak_sustained_active|sm__inst_executed_pipe_[a-z_]+.avg.pct" \
      >>"$out/ncu_$name.txt"
    # Per SASS instruction: executed count and warp stall samples (the SourceCounters section of
    # --set full), to see which instructions of a loop the warps wait on.
    "$ncu" --import "$out/ncu_$name.ncu-rep" --page source --csv --print-source sass >"$out/ncu_${name}_sass.csv" 2>&1 ||
      echo "ncu $name: no source page"
    grep -E "Duration|Memory Throughput|DRAM Throughput|Compute \(SM\)|Registers Per|Achieved Occupancy|Theoretical Occupancy|Waves Per SM|Block Limit|Issue Slots Busy|Executed Ipc A|One or More|No Eligible|Warp Cycles Per Issued|Stall|stall" "$out/ncu_$name.txt" | head -40
  else
    grep -iE "error|permission|ERR_" "$out/ncu_${name}_run.log" | head -5
  fi
done
