#!/usr/bin/env bash
# A sag campaign as a Slurm job array: array task I of K runs shard I/K of the campaign (the trials with
# index % K == I, with the very seeds and randomised draws of the whole campaign: trial i has seed S + i), in
# OUT/shard-I/; `sag campaign-merge` then joins the K shards into one table. Why a job array: one task per
# shard is one line to submit, Slurm spreads the tasks over the nodes, and a failed shard is resubmitted alone
# (`sbatch --array=I ...`).
#
# Usage (from the repository, so that the default binary build/sag is found):
#   sbatch --array=0-3 --cpus-per-task=2 scripts/slurm/campaign.sbatch OUT SCENARIO --trials N [sag campaign options]
#   # when every task is done (or submit it with --dependency=afterok:<array job id>):
#   build/sag campaign-merge OUT/shard-* --out OUT
# e.g.
#   jid=$(sbatch --parsable --array=0-9 scripts/slurm/campaign.sbatch runs/bottle50 sag-bottle --trials 50 \
#         --randomize camera.depth_noise_scale=0.5:2)
#   sbatch --dependency=afterok:$jid --wrap "build/sag campaign-merge runs/bottle50/shard-* --out runs/bottle50"
#
# The array must be 0..K-1 (K = SLURM_ARRAY_TASK_COUNT shards). Each task runs --jobs $SLURM_CPUS_PER_TASK trials
# at a time (1 unless --cpus-per-task is given; a --jobs among the options wins). --shard and --out are this
# script's. OUT must be on a file system every node sees (the merge reads
# each shard's campaign.json; the trials' run folders stay in OUT/shard-I/trial-XXXX/, with --compare in
# OUT/shard-I/KEY=V/trial-XXXX/).
# Environment: SAG, the sag binary (default: $SLURM_SUBMIT_DIR/build/sag). Exit code: sag campaign's (0 the
# shard's table is written, 2 bad input, 143 stopped by SIGTERM, e.g. scancel: the shard's campaign.json marks
# the stopped trials and campaign-merge refuses it).
# Tested on a real one-node Slurm by tests/slurm_campaign.sh (CTest SlurmCampaign).
#SBATCH --job-name=sag-campaign
#SBATCH --cpus-per-task=1
#SBATCH --output=sag-campaign-%A_%a.out
set -euo pipefail

if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-(K-1) $0 OUT SCENARIO --trials N [sag campaign options]" >&2
  exit 2
fi
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
  echo "campaign.sbatch: not a job array task (SLURM_ARRAY_TASK_ID/COUNT unset): submit with sbatch --array=0-(K-1)" >&2
  exit 2
fi
if [ "$SLURM_ARRAY_TASK_ID" -ge "$SLURM_ARRAY_TASK_COUNT" ]; then
  echo "campaign.sbatch: array task $SLURM_ARRAY_TASK_ID of $SLURM_ARRAY_TASK_COUNT: the array must be 0-$((SLURM_ARRAY_TASK_COUNT - 1))" >&2
  exit 2
fi
out=$1
scenario=$2
shift 2
sag=${SAG:-${SLURM_SUBMIT_DIR:-$PWD}/build/sag}
shard="$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
jobs=(--jobs "${SLURM_CPUS_PER_TASK:-1}")
for a in "$@"; do
  case $a in
    --jobs|--jobs=*) jobs=() ;;
    --shard|--shard=*|--out|--out=*) echo "campaign.sbatch: $a is set by the script (shard $shard, $out/shard-I)" >&2; exit 2 ;;
  esac
done
echo "campaign.sbatch: $(hostname): shard $shard of $scenario -> $out/shard-$SLURM_ARRAY_TASK_ID"
exec "$sag" campaign "$scenario" "$@" "${jobs[@]}" --shard "$shard" --out "$out/shard-$SLURM_ARRAY_TASK_ID"
