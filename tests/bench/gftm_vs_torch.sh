#!/usr/bin/env bash
# GFTM pre-training step, native (the step `train`'s phase I runs) vs PyTorch, same sizes, one
# thread each (as a training rank), run side by side:
#   tests/bench/gftm_vs_torch.sh [--batch B] [--hidden D] [--steps N] [--rounds R]
# The two run alternately, --rounds times (default 2); the best samples/s of each side counts, so
# a noisy neighbour hurts both alike. Prints every run's figures, then
# speedup_vs_torch=<best native samples/s ÷ best torch samples/s> last.
set -euo pipefail
cd "$(dirname "$0")/../.."
batch=1000 hidden=256 steps=5 rounds=2
while [ $# -gt 0 ]; do
  case "$1" in
    --batch) batch=$2; shift 2 ;;
    --hidden) hidden=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
bin=${UNIPLANNER_BIN:-build/uniplanner}

run_native() {
  "$bin" bench gftm --batch "$batch" --hidden "$hidden" --steps "$steps"
}

run_torch() {
  OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /usr/bin/python3 - "$batch" "$hidden" "$steps" <<'PY'
import sys, time
import torch
batch, hidden, steps = (int(v) for v in sys.argv[1:4])
torch.set_num_threads(1)
torch.manual_seed(0)

class Gftm(torch.nn.Module):  # ref/uniplanner.md §3, as core/model/gftm.h
    def __init__(self, d):
        super().__init__()
        self.lstm = torch.nn.LSTM(5, d, batch_first=True)
        self.gru = torch.nn.GRU(5, d, batch_first=True)
        self.fusion = torch.nn.Linear(2 * d, d)
        self.head = torch.nn.Sequential(torch.nn.Linear(d, 2 * d), torch.nn.ReLU(), torch.nn.Linear(2 * d, 240))
    def forward(self, history):
        lstm = self.lstm(history)[0].max(dim=1).values
        gru = self.gru(history)[0].max(dim=1).values
        prior = torch.relu(self.fusion(torch.cat([lstm, gru], dim=-1)))
        return self.head(prior).reshape(-1, 80, 3)

model = Gftm(hidden)
optimiser = torch.optim.AdamW(model.parameters(), lr=2e-3)
huber = torch.nn.SmoothL1Loss()
history = torch.randn(batch, 20, 5)
future = torch.randn(batch, 80, 3) * 2
def step():
    optimiser.zero_grad()
    predicted = model(history)
    loss = huber(predicted[..., :2], future[..., :2]) + huber(predicted[..., 2], future[..., 2])
    loss.backward()
    optimiser.step()
    return loss.item()
step()  # warm-up, as the native run
start = time.perf_counter()
for _ in range(steps):
    step()
seconds = (time.perf_counter() - start) / steps
B, T, I, H, O = batch, 20, 5, hidden, 240  # the same GEMM count as core/model/gftm_pretraining.cpp
branch = lambda G: 2 * B * T * G * H * (I + H) + 2 * B * T * G * H * (2 * H + I)
flops = branch(4) + branch(3) + 3 * 2 * B * (2 * H * H + H * 2 * H + 2 * H * O)
print(f"seconds_per_step={seconds:.6f}")
print(f"gflops={flops * 1e-9 / seconds:.2f}")
print(f"samples_per_s={batch / seconds:.1f}")
PY
}

value() { echo "$1" | sed -n "s/^$2=//p" | tail -1; }
best() { python3 -c "import sys; print(max(float(v) for v in sys.argv[1:]))" "$@"; }
native_sps=() torch_sps=() native_gflops=() torch_gflops=()
echo "torch $(/usr/bin/python3 -c 'import torch; print(torch.__version__)'), batch=$batch hidden=$hidden steps=$steps threads=1 rounds=$rounds"
for round in $(seq "$rounds"); do
  echo "== round $round: native ($bin bench gftm)"
  out=$(run_native); echo "$out"
  native_sps+=("$(value "$out" samples_per_s)"); native_gflops+=("$(value "$out" gflops)")
  echo "== round $round: torch"
  out=$(run_torch); echo "$out"
  torch_sps+=("$(value "$out" samples_per_s)"); torch_gflops+=("$(value "$out" gflops)")
done
echo "native_gflops=$(best "${native_gflops[@]}") torch_gflops=$(best "${torch_gflops[@]}")"
echo "native_samples_per_s=$(best "${native_sps[@]}") torch_samples_per_s=$(best "${torch_sps[@]}")"
echo "speedup_vs_torch=$(python3 -c "print(f'{$(best "${native_sps[@]}") / $(best "${torch_sps[@]}"):.2f}')")"
